// The TCP uncertainty a calibration design will give, before any image is taken: the
// Cramer-Rao bound of calib/cramer_rao_bound.h (Fisher information of the pixel measurements
// of the target centre in both cameras, with the robot's pose noise folded in) at the planned
// poses, the nominal TCP and the sensor pose the plan assumes. The maximum-likelihood solver
// attains it to first order, so it is what `tcpcal plan` prints for comparing designs.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct DesignSigmaOptions {
  // Noise of a detected target centre, per image coordinate, px (> 0).
  double sigma_px = 0.1;
  // Robot pose repeatability per base axis: position (mm) and rotation (deg), >= 0.
  double robot_sigma_mm = 0.02;
  double robot_sigma_deg = 0.0;
  // True: sensor_from_base is known from an earlier calibration and only the TCP is
  // estimated (a recalibration); false: both are estimated, as in a first calibration.
  bool sensor_from_base_known = false;
  void Check() const;
};

struct DesignSigma {
  Eigen::Matrix3d tcp_covariance_mm2 = Eigen::Matrix3d::Zero();
  Eigen::Vector3d tcp_sigma_mm = Eigen::Vector3d::Zero();  // sqrt of the diagonal, flange axes
  double tcp_95_radius_mm = 0.0;  // radius of the ball holding 95 % of the TCP error
};

// kDegenerate when the design leaves a parameter unobservable (e.g. too few poses, tilts
// about one line), kOutOfRange when a pose puts the TCP behind a camera. CHECKs options.
StatusOr<DesignSigma> PredictDesignSigma(const StereoRig& rig,
                                         const std::vector<Rigid3>& base_from_flange,
                                         const Rigid3& sensor_from_base,
                                         const Eigen::Vector3d& tcp_in_flange_mm,
                                         const DesignSigmaOptions& options);

}  // namespace tcpcal
