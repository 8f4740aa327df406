// The data a TCP calibration consumes: for each robot pose the controller's base_from_flange
// and a measurement of the target centre (= the TCP) in the sensor frame, either as a 3-D point
// (a laser tracker, a triangulated stereo point) or as the centre's pixels in both cameras.
// The model (paper eq. 3, docs/solvers.md):
//   p_in_sensor_i = sensor_from_base * base_from_flange_i * tcp_in_flange
//                 = R0 * (R_i * Pe + T_i) + T0.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/tool/pose_kind.h"

namespace tcpcal {

// One robot pose with the target centre measured as a 3-D point in the sensor frame.
struct PointSample {
  std::string id;           // matches the rows of the input files
  Rigid3 base_from_flange;  // as reported by the controller (mm)
  // What the pose was planned as. The paper's method needs the pure translations of one
  // orientation; nullopt lets it find them (the largest group sharing one orientation).
  std::optional<PoseKind> kind;
  Eigen::Vector3d p_in_sensor = Eigen::Vector3d::Zero();  // measured target centre, mm
  // Covariance of p_in_sensor (mm^2); nullopt: NoiseModel::point_sigma_mm isotropic.
  std::optional<Eigen::Matrix3d> covariance_mm2;
};

// One robot pose with the target centre measured in both images (OpenCV pixel convention).
struct PixelSample {
  std::string id;
  Rigid3 base_from_flange;
  std::optional<PoseKind> kind;                        // as PointSample::kind
  Eigen::Vector2d uv_left = Eigen::Vector2d::Zero();   // px
  Eigen::Vector2d uv_right = Eigen::Vector2d::Zero();  // px
  // Covariance of (u_left, v_left, u_right, v_right) in px^2, e.g. from the centre detector;
  // nullopt: NoiseModel::sigma_px isotropic.
  std::optional<Eigen::Matrix4d> covariance_px2;
};

// The robot repeatability every command assumes unless told otherwise (calibrate, check, serve,
// plan; 1 sigma per base axis): a fair model of an industrial arm of the IRB 2400's class, whose
// datasheet ISO 9283 pose repeatability of 0.06-0.07 mm is about 3.6 sigma per axis.
inline constexpr double kDefaultRobotSigmaMm = 0.02;
inline constexpr double kDefaultRobotSigmaDeg = 0.002;

// Everything the noise model needs to know that the samples do not carry themselves.
struct NoiseModel {
  // Pixel noise of a target centre, per coordinate (px), for samples without a covariance.
  double sigma_px = 0.1;
  // Noise of a measured 3-D point, per axis (mm), for point samples without a covariance.
  double point_sigma_mm = 0.01;
  // Robot pose noise, per base axis: translation (mm) and rotation (deg, of a rotation vector
  // applied in the base frame): R_true = Exp(d_rot) R_reported, T_true = T_reported + d_t.
  double robot_sigma_mm = 0.0;
  double robot_sigma_deg = 0.0;
  void Check() const;
};

// The rotations of a set of samples, for functions that look only at the design.
std::vector<Rigid3> BaseFromFlanges(const std::vector<PointSample>& samples);
std::vector<Rigid3> BaseFromFlanges(const std::vector<PixelSample>& samples);

}  // namespace tcpcal
