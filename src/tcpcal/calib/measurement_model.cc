#include "tcpcal/calib/measurement_model.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <numbers>

#include "tcpcal/camera/triangulation.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/units.h"

namespace tcpcal {

StereoRigParams::StereoRigParams(const StereoRig& rig)
    : left(rig.left.GetParams()), right(rig.right.GetParams()) {
  const Eigen::Quaterniond& q = rig.right_from_left.rotation;
  q_right_from_left_wxyz = {q.w(), q.x(), q.y(), q.z()};
  for (int k = 0; k < 3; ++k) t_right_from_left[k] = rig.right_from_left.translation(k);
}

Eigen::Matrix<double, 3, 6> TcpInBaseRobotJacobian(const Rigid3& base_from_flange,
                                                   const Eigen::Vector3d& tcp_in_flange) {
  Eigen::Matrix<double, 3, 6> j;
  // Exp(d) a ~= a + d x a = a - [a]x d.
  j.leftCols<3>() = -Hat(base_from_flange.rotation * tcp_in_flange);
  j.rightCols<3>().setIdentity();
  return j;
}

Eigen::Matrix<double, 6, 6> RobotPoseCovariance(const NoiseModel& noise) {
  const double sigma_rad = noise.robot_sigma_deg * kDegToRad;
  Eigen::Matrix<double, 6, 1> d;
  d << Eigen::Vector3d::Constant(sigma_rad * sigma_rad),
      Eigen::Vector3d::Constant(noise.robot_sigma_mm * noise.robot_sigma_mm);
  return d.asDiagonal();
}

namespace {

Eigen::Matrix3d RobotCovarianceInSensor(const Rigid3& base_from_flange,
                                        const Rigid3& sensor_from_base,
                                        const Eigen::Vector3d& tcp_in_flange,
                                        const NoiseModel& noise) {
  const Eigen::Matrix<double, 3, 6> j =
      sensor_from_base.RotationMatrix() * TcpInBaseRobotJacobian(base_from_flange, tcp_in_flange);
  return j * RobotPoseCovariance(noise) * j.transpose();
}

}  // namespace

Eigen::Matrix3d PointSampleCovariance(const PointSample& sample, const Rigid3& sensor_from_base,
                                      const Eigen::Vector3d& tcp_in_flange,
                                      const NoiseModel& noise) {
  const Eigen::Matrix3d own = sample.covariance_mm2.value_or(
      Eigen::Matrix3d::Identity() * noise.point_sigma_mm * noise.point_sigma_mm);
  return own +
         RobotCovarianceInSensor(sample.base_from_flange, sensor_from_base, tcp_in_flange, noise);
}

std::optional<Eigen::Matrix4d> PixelSampleCovariance(const StereoRig& rig,
                                                     const PixelSample& sample,
                                                     const Rigid3& sensor_from_base,
                                                     const Eigen::Vector3d& tcp_in_flange,
                                                     const NoiseModel& noise) {
  const Eigen::Vector3d p = sensor_from_base * (sample.base_from_flange * tcp_in_flange);
  Eigen::Matrix<double, 2, 3> dl, dr;
  const auto uv_left = rig.left.Project(p, &dl);
  const auto uv_right = rig.right.Project(rig.right_from_left * p, &dr);
  if (!uv_left || !uv_right) return std::nullopt;
  Eigen::Matrix<double, 4, 3> duv_dp;
  duv_dp.topRows<2>() = dl;
  duv_dp.bottomRows<2>() = dr * rig.right_from_left.RotationMatrix();
  const Eigen::Matrix4d own =
      sample.covariance_px2.value_or(Eigen::Matrix4d::Identity() * noise.sigma_px * noise.sigma_px);
  return Eigen::Matrix4d(own + duv_dp *
                                   RobotCovarianceInSensor(sample.base_from_flange,
                                                           sensor_from_base, tcp_in_flange, noise) *
                                   duv_dp.transpose());
}

StatusOr<std::vector<PointSample>> TriangulatePixelSamples(const StereoRig& rig,
                                                           const std::vector<PixelSample>& pixels,
                                                           const NoiseModel& noise) {
  std::vector<PointSample> points;
  points.reserve(pixels.size());
  TriangulationOptions options;
  options.sigma_px = noise.sigma_px;
  for (const PixelSample& s : pixels) {
    const StatusOr<Triangulation> t = TriangulateOptimal(rig, s.uv_left, s.uv_right, options);
    if (!t.ok()) return Status(t.status().code(), "pose " + s.id + ": " + t.status().message());
    PointSample p;
    p.id = s.id;
    p.base_from_flange = s.base_from_flange;
    p.kind = s.kind;
    p.p_in_sensor = t->p_in_sensor;
    if (s.covariance_px2.has_value()) {
      Eigen::Matrix<double, 4, 3> j;
      TCPCAL_CHECK(
          StereoReprojectionResiduals(rig, t->p_in_sensor, s.uv_left, s.uv_right, &j).has_value());
      const Eigen::Matrix3d info = j.transpose() * s.covariance_px2->inverse() * j;
      p.covariance_mm2 = info.inverse();
    } else {
      p.covariance_mm2 = t->covariance_mm2;
    }
    points.push_back(p);
  }
  return points;
}

template <int N>
std::optional<Eigen::Matrix<double, N, N>> WhiteningMatrix(
    const Eigen::Matrix<double, N, N>& covariance) {
  const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(covariance);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Matrix<double, N, N> l = llt.matrixL();
  return Eigen::Matrix<double, N, N>(
      l.template triangularView<Eigen::Lower>().solve(Eigen::Matrix<double, N, N>::Identity()));
}

template std::optional<Eigen::Matrix3d> WhiteningMatrix<3>(const Eigen::Matrix3d&);
template std::optional<Eigen::Matrix4d> WhiteningMatrix<4>(const Eigen::Matrix4d&);

}  // namespace tcpcal
