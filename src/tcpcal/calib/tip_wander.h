// The tip's wander: how far the physical tip moves while the controller reorients the tool
// about the TCP it was told. It needs no model of the cell or of the robot: it is what the
// controller does with that TCP, measured (a verification run, `tcpcal verify`), or simulated
// from the ground truth (the functional-accuracy benchmark).
//
// For the tip's positions p_i in one fixed frame (the sensor's), the deviations are
//   d_i = p_i - c,   c = mean_i p_i   (the point the tip stays on, as the poses show it),
// the wander is RMS_i |d_i| and max_i |d_i|, and along the tool axis a_i of pose i (unit, in the
// same frame; a disk's measured normal) it is a_i . d_i. PASS when max_i |d_i| <= tolerance:
// every pose keeps the tip within the tolerance of where the tip is on average.
//
// The RMS about the mean is sqrt((n - 1) / n) of the RMS about the true point for independent
// scatter; simulated and measured wander use the same definition, so they compare directly.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

// One pose's tip position.
struct TipPosition {
  std::string id;
  Eigen::Vector3d p_in_sensor = Eigen::Vector3d::Zero();  // mm
  // The tool axis in the same frame, unit; nullopt when not measured (a sphere, raw points).
  std::optional<Eigen::Vector3d> tool_axis_in_sensor;
};

struct TipWanderOptions {
  // Largest deviation of the tip from its mean position that passes, mm.
  double tolerance_mm = 0.1;
  void Check() const;  // CHECKs a finite tolerance >= 0
};

struct TipWanderPose {
  std::string id;
  Eigen::Vector3d deviation_in_sensor_mm = Eigen::Vector3d::Zero();  // d_i
  double deviation_mm = 0.0;                                         // |d_i|
  std::optional<double> along_tool_axis_mm;                          // a_i . d_i
};

struct TipWander {
  Eigen::Vector3d mean_in_sensor_mm = Eigen::Vector3d::Zero();  // c
  std::vector<TipWanderPose> poses;                             // in the input's order
  double rms_mm = 0.0;
  double max_mm = 0.0;
  std::string max_pose;  // the id of the pose with the largest deviation
  // Along the tool axis, over the poses that have one; nullopt when none has.
  std::optional<double> along_axis_rms_mm;
  std::optional<double> along_axis_max_mm;  // largest |a_i . d_i|
  double tolerance_mm = 0.0;
  bool passed = false;
  // One sentence: "the tip stayed within 0.0412 mm of its mean position over 8 poses (RMS
  // 0.0250 mm): within the tolerance 0.1000 mm" or "... moved 0.2311 mm from its mean position
  // at pose v07 (RMS 0.1402 mm over 8 poses): beyond the tolerance 0.1000 mm".
  std::string verdict;
};

// The tip wander a calibration predicts when its residuals exceed the noise model: the RMS over
// the poses of the 3-D fit residual |p_i - sensor_from_base * base_from_flange_i * tcp| (mm).
// A robot whose kinematic model is off leaves, after the fit has absorbed what the TCP and the
// sensor pose can, a systematic residual of about the size of the wander the calibrated TCP
// shows when the controller reorients about it: measured in the simulator (bench/
// functional_accuracy, BENCHMARKS.md "Functional accuracy"), residual / wander RMS has medians
// 0.87-1.02 and lies within a factor 1.5 in 97-100 % of 100 robots per kinematic-error setting
// of 0.1 mm / 0.01 deg to 1 mm / 0.1 deg. Measurement noise adds to it (with exact kinematics
// the residual is the noise, ~3 x the wander): meaningful only when the misfit test fails.
// CHECKs a non-empty set of points.
double PredictTipWanderMm(const std::vector<PointSample>& points, const Rigid3& sensor_from_base,
                          const Eigen::Vector3d& tcp_in_flange);

// kDegenerate "... need at least 3 poses" for fewer than 3 positions; kInvalidArgument naming
// the pose for a non-finite position or axis. CHECKs options.Check().
StatusOr<TipWander> MeasureTipWander(const std::vector<TipPosition>& positions,
                                     const TipWanderOptions& options = {});

}  // namespace tcpcal
