// The contact ("4-point", pivot) TCP method the paper compares with (section 3.2): the robot
// touches one fixed point P_fixed with the TCP from several orientations, so for every touch-up
// pose R_i Pe + T_i = P_fixed. Solved by the algebraic one-step least squares
//   [R_i  -I] [Pe; P_fixed] = -T_i
// (Yaniv, "Which pivot calibration?", SPIE 9415, 2015: more precise than sphere fitting), with
// RANSAC outlier rejection (seeded, minimal samples of 3 poses) and an orientation-spread check.
// The covariance is s^2 (A^T A)^-1 with s^2 the residual variance: the touch-up error is not
// known in advance, and a low RMS is no proof of accuracy (the poses may share a bias).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "tcpcal/calib/observability.h"
#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct TouchUpPose {
  std::string id;
  Rigid3 base_from_flange;  // as reported when the TCP touched the fixed point, mm
};

struct PivotCalibrationOptions {
  int min_poses = 4;  // the "4-point" method: 4 touch-ups at least
  bool use_ransac = true;
  // A pose is an inlier when |R_i Pe + T_i - P_fixed| <= this (mm). Manual touch-ups are good
  // to a few tenths of a millimetre; a mis-touch is millimetres.
  double inlier_threshold_mm = 2.0;
  int ransac_iterations = 300;  // 0.7^3 per sample at 30 % outliers: 300 fail with p ~ 1e-54
  uint64_t seed = 42;           // RANSAC's random generator: results are reproducible
  // Warn when the largest angle between two used touch-up orientations is below this (deg):
  // the TCP is then poorly determined.
  double min_orientation_spread_deg = 30.0;
  ObservabilityOptions observability;  // unobservable_dop refuses (DOP of the tilts alone)
  void Check() const;
};

struct PivotCalibration {
  Eigen::Vector3d tcp_in_flange = Eigen::Vector3d::Zero();        // Pe, mm
  Eigen::Vector3d fixed_point_in_base = Eigen::Vector3d::Zero();  // P_fixed, mm
  Eigen::Matrix3d tcp_covariance_mm2 = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d fixed_point_covariance_mm2 = Eigen::Matrix3d::Zero();
  Eigen::Vector3d tcp_sigma_mm = Eigen::Vector3d::Zero();
  double tcp_95_radius_mm = 0.0;  // GaussianBallRadius of tcp_covariance_mm2
  double rms_mm = 0.0;            // RMS of |residual| over the inliers
  double max_mm = 0.0;            // largest inlier |residual|
  double orientation_spread_deg = 0.0;
  std::vector<PoseResidual> residuals;  // every pose; rms = |residual| / sqrt(3)
  std::vector<std::string> poses_used, rejected_poses, warnings;
};

// kDegenerate naming the fix for too few poses, static poses, or orientations with a common
// axis; kInvalidArgument for non-finite poses.
StatusOr<PivotCalibration> CalibratePivot(const std::vector<TouchUpPose>& poses,
                                          const PivotCalibrationOptions& options = {});

}  // namespace tcpcal
