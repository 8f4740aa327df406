// The tool axis from one disk's normal (the single-disk case, no extra hardware). The
// disk's supporting plane, resolved by stereo (vision/circle_pose.h), gives its normal n_i in the
// sensor frame at every pose; with sensor_from_base known (the TCP calibration's), each pose
// gives the normal in the flange, a_i = R_i^T R0^T n_i, and the tool axis is their mean
// direction. This is the tool axis only if the disk is mounted square to it: a disk glued on at
// an angle gives the disk's normal, not the tool's axis (the output says so).
//
// Sigma: the scatter of the a_i about their mean (the standard error of the mean, 2 dof across
// the axis), plus R0's uncertainty propagated: R0 -> R0 Exp(dtheta) turns a_i by
// R_i^T [R0^T n_i]x dtheta, which the mean over poses averages only partly.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct NormalSample {
  std::string id;
  Rigid3 base_from_flange;                                      // as reported
  Eigen::Vector3d normal_in_sensor = Eigen::Vector3d::UnitZ();  // unit
};

struct NormalAxisEstimate {
  Eigen::Vector3d axis_in_flange = Eigen::Vector3d::UnitZ();  // unit, the mean direction
  double sigma_deg = 0.0;        // RMS angular sigma of the direction (scatter + cell)
  double scatter_rms_deg = 0.0;  // per-pose angle from the mean, RMS
  double angle_to_flange_z_deg = 0.0;
  int poses = 0;
};

// kInvalidArgument for non-unit normals; kDegenerate for fewer than 3 poses (no scatter to
// judge the noise by). dtheta_covariance: 3x3 of sensor_from_base's rotation (rad^2, right
// perturbation), the top-left block of the TCP calibration's covariance.
StatusOr<NormalAxisEstimate> EstimateAxisFromNormals(const std::vector<NormalSample>& samples,
                                                     const Rigid3& sensor_from_base,
                                                     const Eigen::Matrix3d& dtheta_covariance);

}  // namespace tcpcal
