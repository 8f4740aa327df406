#include "tcpcal/calib/recalibration.h"

#include <cmath>

#include "tcpcal/calib/measurement_jacobian.h"
#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/util/gaussian_statistics.h"

namespace tcpcal {

StatusOr<TcpEstimate> RecalibrateTcp(const StereoRig& rig, const std::vector<PixelSample>& pixels,
                                     const KnownCell& cell, const NoiseModel& noise,
                                     MaximumLikelihoodOptions options) {
  options.known_sensor_from_base = cell.sensor_from_base;
  options.known_sensor_from_base_covariance = cell.covariance;
  return EstimateTcpMaximumLikelihood(rig, pixels, noise, options);
}

StatusOr<TcpEstimate> RecalibrateTcp(const std::vector<PointSample>& points, const KnownCell& cell,
                                     const NoiseModel& noise, MaximumLikelihoodOptions options) {
  options.known_sensor_from_base = cell.sensor_from_base;
  options.known_sensor_from_base_covariance = cell.covariance;
  return EstimateTcpMaximumLikelihood(points, noise, options);
}

StatusOr<TcpCheck> CheckTcp(const PointSample& sample, const TcpEstimate& estimate,
                            const NoiseModel& noise) {
  noise.Check();
  if (!sample.p_in_sensor.allFinite() || !sample.base_from_flange.translation.allFinite() ||
      !sample.base_from_flange.rotation.coeffs().allFinite())
    return InvalidArgument("pose " + sample.id + ": not finite");
  const CellAndTcp at{estimate.sensor_from_base, estimate.tcp_in_flange};
  MeasurementJacobians<3> j;
  PointMeasurementJacobians(sample.base_from_flange, at, &j);
  TcpCheck check;
  check.id = sample.id;
  check.measured_in_sensor = sample.p_in_sensor;
  check.predicted_in_sensor = j.prediction;
  check.deviation_in_sensor = sample.p_in_sensor - j.prediction;
  check.deviation_mm = check.deviation_in_sensor.norm();
  check.deviation_covariance_mm2 =
      PointSampleCovariance(sample, estimate.sensor_from_base, estimate.tcp_in_flange, noise) +
      j.d_params * estimate.covariance * j.d_params.transpose();
  const Eigen::Matrix3d& cov = check.deviation_covariance_mm2;
  check.sigma_mm = cov.diagonal().cwiseMax(0.0).cwiseSqrt();
  if (check.deviation_mm > 0.0) {
    const Eigen::Vector3d u = check.deviation_in_sensor / check.deviation_mm;
    check.sigma_along_deviation_mm = std::sqrt(u.dot(cov * u));
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(cov);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive())
    return Degenerate("pose " + sample.id + ": the deviation's covariance is singular");
  const double m2 = check.deviation_in_sensor.dot(ldlt.solve(check.deviation_in_sensor));
  check.mahalanobis = std::sqrt(std::max(m2, 0.0));
  check.p_value = 1.0 - ChiSquareCdf(std::max(m2, 0.0), 3);
  return check;
}

StatusOr<TcpCheck> CheckTcp(const StereoRig& rig, const PixelSample& sample,
                            const TcpEstimate& estimate, const NoiseModel& noise) {
  const StatusOr<std::vector<PointSample>> points = TriangulatePixelSamples(rig, {sample}, noise);
  if (!points.ok()) return points.status();
  return CheckTcp(points->front(), estimate, noise);
}

}  // namespace tcpcal
