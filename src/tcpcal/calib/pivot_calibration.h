// The contact ("4-point", pivot) TCP method the paper compares with (section 3.2): the robot
// touches one fixed point P_fixed with the TCP from several orientations, so for every touch-up
// pose R_i Pe + T_i = P_fixed. Solved by the algebraic one-step least squares
//   [R_i  -I] [Pe; P_fixed] = -T_i
// (Yaniv, "Which pivot calibration?", SPIE 9415, 2015: more precise than sphere fitting), with
// RANSAC outlier rejection (seeded, minimal samples of 3 poses) and an orientation-spread check.
// The inlier threshold comes from the data unless given: a least-median-of-squares fit over the
// same minimal samples, refit on its better half, gives residuals whose per-axis robust scale
// sigma = 1.4826 MAD (Rousseeuw & Leroy, "Robust Regression and Outlier Detection", 1987) is
// the touch-ups' noise whatever the outliers (up to half the poses); the threshold is
// kPivotAutoThresholdFactor sigma, at least kPivotAutoThresholdFloor_mm.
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

// The automatic threshold on a touch-up's 3-D residual, in robust per-axis sigmas: for a
// Gaussian inlier |r|^2 / sigma^2 is chi-square(3), whose 99.9 % quantile is 16.27 = 4.03^2, so
// one inlier in a thousand is rejected.
inline constexpr double kPivotAutoThresholdFactor = 4.0;
// ... and at least this (mm): below the repeatability of industrial robots (ISO 9283, 0.02 to
// 0.1 mm), so exact or rounded data do not reject touch-ups for their last printed decimal.
inline constexpr double kPivotAutoThresholdFloor_mm = 0.05;

struct PivotCalibrationOptions {
  int min_poses = 4;  // the "4-point" method: 4 touch-ups at least
  bool use_ransac = true;
  // A pose is an inlier when |R_i Pe + T_i - P_fixed| <= this (mm). 0 (the default): from the
  // data, kPivotAutoThresholdFactor robust sigmas of the residuals (above). A fixed value suits
  // data whose noise is known: manual touch-ups are good to a few tenths of a millimetre, a
  // mis-touch is millimetres, but tracked pointers are noisier (1-3 mm).
  double inlier_threshold_mm = 0.0;
  // Warn when more than this fraction of the poses is rejected: then the threshold is below the
  // noise, or the fixed point moved during the run, and the rejections bias the result.
  double warn_rejected_fraction = 0.2;
  // How many of the worst rejections the summary warning names.
  int rejected_listed = 5;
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
  // The threshold used (mm), whether it came from the data, and the robust per-axis sigma of
  // the first fit's residuals it came from (0 when the threshold was given or RANSAC was off).
  double inlier_threshold_mm = 0.0;
  bool inlier_threshold_automatic = false;
  double robust_sigma_mm = 0.0;
  std::vector<PoseResidual> residuals;  // every pose; rms = |residual| / sqrt(3)
  // rejected_poses is the full list (ids, in pose order); warnings holds one summary of them
  // (count, ranges of 1-based pose indices, the worst few), never a line per pose.
  std::vector<std::string> poses_used, rejected_poses, warnings;
};

// "12-15, 40, 77-80" for the sorted 1-based `indices`; at most `max_ranges` ranges, then
// ", ... (N more)".
std::string FormatIndexRanges(const std::vector<int>& indices, int max_ranges);

// kDegenerate naming the fix for too few poses, static poses, or orientations with a common
// axis; kInvalidArgument for non-finite poses.
StatusOr<PivotCalibration> CalibratePivot(const std::vector<TouchUpPose>& poses,
                                          const PivotCalibrationOptions& options = {});

}  // namespace tcpcal
