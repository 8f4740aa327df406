#include "tcpcal/calib/tcp_deviation.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <cstdio>

#include "tcpcal/calib/measurement_jacobian.h"
#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/gaussian_statistics.h"

namespace tcpcal {
namespace {

std::string Mm(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4f mm", x);
  return buf;
}

}  // namespace

void TcpDeviationOptions::Check() const {
  TCPCAL_CHECK(std::isfinite(tolerance_mm) && tolerance_mm >= 0.0);
  TCPCAL_CHECK(significance > 0.0 && significance < 1.0);
}

namespace {

TcpDeviation Decide(const Eigen::Vector3d& current_tcp_mm, const Eigen::Vector3d& reference_tcp_mm,
                    const Eigen::Matrix3d& covariance_mm2, const TcpDeviationOptions& options) {
  options.Check();
  TcpDeviation r;
  r.current_tcp_mm = current_tcp_mm;
  r.reference_tcp_mm = reference_tcp_mm;
  r.deviation_mm = current_tcp_mm - reference_tcp_mm;
  r.covariance_mm2 = covariance_mm2;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(r.covariance_mm2);
  TCPCAL_CHECK(ldlt.info() == Eigen::Success && ldlt.isPositive());
  r.sigma_mm = r.covariance_mm2.diagonal().cwiseMax(0.0).cwiseSqrt();
  r.deviation_norm_mm = r.deviation_mm.norm();
  if (r.deviation_norm_mm > 0.0) {
    const Eigen::Vector3d u = r.deviation_mm / r.deviation_norm_mm;
    r.sigma_along_deviation_mm = std::sqrt(u.dot(r.covariance_mm2 * u));
  }
  const double m2 = std::max(r.deviation_mm.dot(ldlt.solve(r.deviation_mm)), 0.0);
  r.mahalanobis = std::sqrt(m2);
  r.p_value = 1.0 - ChiSquareCdf(m2, 3);
  r.detectable_mm = GaussianBallRadius(r.covariance_mm2, 0.95);
  const bool beyond = r.deviation_norm_mm > options.tolerance_mm;
  const bool significant = r.p_value < options.significance;
  r.passed = !(beyond && significant);
  char p[32];
  std::snprintf(p, sizeof(p), "%.2g", r.p_value);
  if (!r.passed) {
    r.verdict = "the TCP moved " + Mm(r.deviation_norm_mm) + " (sigma " +
                Mm(r.sigma_along_deviation_mm) + "), beyond the tolerance " +
                Mm(options.tolerance_mm) + " and beyond noise (p = " + p + ")";
  } else if (!beyond) {
    r.verdict = "deviation " + Mm(r.deviation_norm_mm) + " within the tolerance " +
                Mm(options.tolerance_mm);
  } else {
    r.verdict = "deviation " + Mm(r.deviation_norm_mm) + " exceeds the tolerance " +
                Mm(options.tolerance_mm) + " but not the noise (p = " + p + ")";
  }
  if (r.detectable_mm > options.tolerance_mm) {
    r.warning = "the check cannot resolve the tolerance: deviations up to " + Mm(r.detectable_mm) +
                " (95 %) are noise; add poses or tilt them more";
  }
  return r;
}

}  // namespace

TcpDeviation CompareTcp(const Eigen::Vector3d& current_tcp_mm,
                        const Eigen::Matrix3d& current_covariance_mm2,
                        const Eigen::Vector3d& reference_tcp_mm,
                        const Eigen::Matrix3d& reference_covariance_mm2,
                        const TcpDeviationOptions& options) {
  return Decide(current_tcp_mm, reference_tcp_mm, current_covariance_mm2 + reference_covariance_mm2,
                options);
}

TcpDeviation CombineTcpChecks(const std::vector<TcpCheck>& checks,
                              const std::vector<Rigid3>& base_from_flange,
                              const TcpEstimate& reference, const TcpDeviationOptions& options) {
  TCPCAL_CHECK(!checks.empty() && checks.size() == base_from_flange.size());
  const int n = static_cast<int>(checks.size());
  const CellAndTcp at{reference.sensor_from_base, reference.tcp_in_flange};
  Eigen::VectorXd d(3 * n);
  Eigen::MatrixXd h(3 * n, 3), j(3 * n, 9);
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  for (int i = 0; i < n; ++i) {
    MeasurementJacobians<3> ji;
    PointMeasurementJacobians(base_from_flange[i], at, &ji);
    d.segment<3>(3 * i) = checks[i].deviation_in_sensor;
    j.middleRows<3>(3 * i) = ji.d_params;
    h.middleRows<3>(3 * i) = ji.d_params.middleCols<3>(kTcpIndex);
    // CheckTcp's covariance is measurement + robot + J_i P J_i^T: keep the first two here, the
    // parameters' part is added for all poses together below.
    c.block<3, 3>(3 * i, 3 * i) = checks[i].deviation_covariance_mm2 -
                                  ji.d_params * reference.covariance * ji.d_params.transpose();
  }
  c += j * reference.covariance * j.transpose();
  const Eigen::LDLT<Eigen::MatrixXd> c_ldlt(c);
  TCPCAL_CHECK(c_ldlt.info() == Eigen::Success);
  const Eigen::Matrix3d information = h.transpose() * c_ldlt.solve(h);
  const Eigen::Matrix3d covariance = information.inverse();
  const Eigen::Vector3d change = covariance * (h.transpose() * c_ldlt.solve(d));
  return Decide(reference.tcp_in_flange + change, reference.tcp_in_flange,
                0.5 * (covariance + covariance.transpose()), options);
}

Eigen::Matrix<double, 6, 3> RecalibrationCellTcpCovariance(const std::vector<PointSample>& points,
                                                           const Rigid3& sensor_from_base,
                                                           const Eigen::Vector3d& tcp_in_flange,
                                                           const Matrix6d& cell_covariance,
                                                           const NoiseModel& noise) {
  TCPCAL_CHECK(!points.empty());
  const CellAndTcp at{sensor_from_base, tcp_in_flange};
  Eigen::Matrix3d hwh = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 6> hwg = Eigen::Matrix<double, 3, 6>::Zero();
  for (const PointSample& sample : points) {
    MeasurementJacobians<3> j;
    PointMeasurementJacobians(sample.base_from_flange, at, &j);
    const Eigen::Matrix3d w =
        PointSampleCovariance(sample, sensor_from_base, tcp_in_flange, noise).inverse();
    const Eigen::Matrix3d h = j.d_params.middleCols<3>(kTcpIndex);
    hwh += h.transpose() * w * h;
    hwg += h.transpose() * w * j.d_params.leftCols<6>();
  }
  const Eigen::Matrix<double, 3, 6> a = -hwh.inverse() * hwg;
  return cell_covariance * a.transpose();
}

}  // namespace tcpcal
