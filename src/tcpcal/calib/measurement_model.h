// The measurement model shared by every TCP solver (paper eq. 3 and section 2):
//   p_in_sensor_i = R0 * (Exp(d_rot_i) * R_i * Pe + T_i + d_t_i) + T0
//   uv_i = (Project_left(p_in_sensor_i), Project_right(right_from_left * p_in_sensor_i))
// with (R_i, T_i) the reported base_from_flange, (d_rot_i, d_t_i) the robot's pose error
// (zero in the prediction, NoiseModel's sigmas in the covariance). Templated for Ceres
// automatic differentiation; the covariances are the first-order propagation used to weight
// residuals (docs/solvers.md, "Noise model").
#pragma once

#include <ceres/rotation.h>

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/camera.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

// The TCP in the sensor frame. q_wxyz: unit quaternion of sensor_from_base's rotation (w
// first, Ceres' convention), t: its translation (mm), tcp: Pe (mm), robot: (d_rot rad, d_t mm)
// or nullptr for none.
template <typename T>
void PredictTcpInSensor(const Rigid3& reported_base_from_flange, const T* q_wxyz, const T* t,
                        const T* tcp, const T* robot, T* p_in_sensor) {
  const Eigen::Matrix3d r = reported_base_from_flange.RotationMatrix();
  T tcp_rotated[3];
  for (int row = 0; row < 3; ++row)
    tcp_rotated[row] = r(row, 0) * tcp[0] + r(row, 1) * tcp[1] + r(row, 2) * tcp[2];
  T q_in_base[3];
  if (robot != nullptr) {
    ceres::AngleAxisRotatePoint(robot, tcp_rotated, q_in_base);
    for (int k = 0; k < 3; ++k) q_in_base[k] += robot[3 + k];
  } else {
    for (int k = 0; k < 3; ++k) q_in_base[k] = tcp_rotated[k];
  }
  for (int k = 0; k < 3; ++k) q_in_base[k] += T(reported_base_from_flange.translation(k));
  ceres::UnitQuaternionRotatePoint(q_wxyz, q_in_base, p_in_sensor);
  for (int k = 0; k < 3; ++k) p_in_sensor[k] += t[k];
}

// A rig's numbers in the form the templated projection wants.
struct StereoRigParams {
  Camera::Params left, right;
  std::array<double, 4> q_right_from_left_wxyz{};
  std::array<double, 3> t_right_from_left{};
  explicit StereoRigParams(const StereoRig& rig);
};

// Both pixels of a point in the sensor frame: uv = (u_l, v_l, u_r, v_r). Returns false when the
// point is not in front of both cameras (z <= 0), leaving uv untouched.
template <typename T>
bool ProjectStereo(const StereoRigParams& rig, const T* p_in_sensor, T* uv) {
  if (!(p_in_sensor[2] > T(0))) return false;
  T q[4], t[3], p_right[3], left_params[Camera::kNumParams], right_params[Camera::kNumParams];
  for (int k = 0; k < 4; ++k) q[k] = T(rig.q_right_from_left_wxyz[k]);
  for (int k = 0; k < 3; ++k) t[k] = T(rig.t_right_from_left[k]);
  ceres::UnitQuaternionRotatePoint(q, p_in_sensor, p_right);
  for (int k = 0; k < 3; ++k) p_right[k] += t[k];
  if (!(p_right[2] > T(0))) return false;
  for (int k = 0; k < Camera::kNumParams; ++k) {
    left_params[k] = T(rig.left(k));
    right_params[k] = T(rig.right(k));
  }
  ProjectPinholeBrown(left_params, p_in_sensor, uv);
  ProjectPinholeBrown(right_params, p_right, uv + 2);
  return true;
}

// d(TCP in base)/d(d_rot, d_t) at zero robot error: [-[R_i Pe]x, I] (3x6).
Eigen::Matrix<double, 3, 6> TcpInBaseRobotJacobian(const Rigid3& base_from_flange,
                                                   const Eigen::Vector3d& tcp_in_flange);

// The 6x6 robot pose covariance of NoiseModel (d_rot rad^2, d_t mm^2), diagonal.
Eigen::Matrix<double, 6, 6> RobotPoseCovariance(const NoiseModel& noise);

// Total covariance of a point sample's residual (mm^2): its own covariance (or
// point_sigma_mm^2 I) plus the robot error propagated into the sensor frame at the estimate.
Eigen::Matrix3d PointSampleCovariance(const PointSample& sample, const Rigid3& sensor_from_base,
                                      const Eigen::Vector3d& tcp_in_flange,
                                      const NoiseModel& noise);

// Total covariance of a pixel sample's residual (px^2, order u_l v_l u_r v_r): its own (or
// sigma_px^2 I) plus J_uv_p * (robot part in the sensor frame) * J_uv_p^T at the estimate.
// nullopt when the predicted point is not in front of both cameras.
std::optional<Eigen::Matrix4d> PixelSampleCovariance(const StereoRig& rig,
                                                     const PixelSample& sample,
                                                     const Rigid3& sensor_from_base,
                                                     const Eigen::Vector3d& tcp_in_flange,
                                                     const NoiseModel& noise);

// The pixel samples triangulated (TriangulateOptimal) into point samples whose covariance is
// the first-order triangulation covariance (J^T Sigma_px^-1 J)^-1 of each sample's own pixel
// covariance. kDegenerate / kOutOfRange / kNotConverged naming the pose id.
StatusOr<std::vector<PointSample>> TriangulatePixelSamples(const StereoRig& rig,
                                                           const std::vector<PixelSample>& pixels,
                                                           const NoiseModel& noise);

// Lower-triangular W with W^T W = covariance^-1 (W = L^-1, covariance = L L^T): multiplying a
// residual by W whitens it. nullopt when covariance is not positive definite.
template <int N>
std::optional<Eigen::Matrix<double, N, N>> WhiteningMatrix(
    const Eigen::Matrix<double, N, N>& covariance);

}  // namespace tcpcal
