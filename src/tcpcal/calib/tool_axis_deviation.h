// The after-collision check of the tool's orientation: has the tool axis turned
// from the stored one?
//
// The current tool frame is a tool-frame estimate with the cell held fixed (EstimateToolFrame
// with known_sensor_from_base and its covariance, from 1-3 check poses); the stored one is the
// cell file's flange_from_tool with its 6x6 covariance. The turn between them, as a rotation
// in the stored tool frame, is phi = Log(R_stored^T R_current); the axis a (tool z, or the
// targets' line) turns by the part of phi across it, phi_perp (2 dof), by the angle |phi_perp|.
// Its covariance is the sum of the two estimates' (their rotation blocks): both share the
// stored cell's error, so the sum over-states the noise slightly (the test is conservative).
//
// Decision (as tcp_deviation.h): FAIL when the angle is both larger than tolerance_deg and
// significant, p = P(chi2(2) >= phi_perp^T Cov^-1 phi_perp) < significance.
#pragma once

#include <Eigen/Core>
#include <string>

#include "tcpcal/calib/cramer_rao_bound.h"
#include "tcpcal/geometry/rigid3.h"

namespace tcpcal {

struct ToolAxisDeviationOptions {
  double tolerance_deg = 0.1;  // largest harmless turn of the tool axis
  double significance = 0.01;
  void Check() const;  // CHECKs tolerance >= 0, 0 < significance < 1
};

struct ToolAxisDeviation {
  Eigen::Vector3d axis_in_tool = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d reference_axis_in_flange = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d current_axis_in_flange = Eigen::Vector3d::UnitZ();
  double angle_deg = 0.0;                  // between the two axes
  double sigma_along_deviation_deg = 0.0;  // sigma of the angle along its own direction
  double detectable_deg = 0.0;             // 95 % radius of the 2-D noise: smaller is noise
  double mahalanobis = 0.0;
  double p_value = 1.0;  // chi-square(2) upper tail
  bool passed = true;
  std::string verdict;
  std::string warning;  // non-empty when the check cannot resolve the tolerance
};

// current/reference: flange_from_tool and its 6x6 covariance (phi rad in the tool frame, T mm,
// as ToolFrameEstimate::flange_from_tool_covariance). CHECKs a unit axis and a positive-definite
// combined covariance across the axis.
ToolAxisDeviation CompareToolAxis(const Rigid3& current, const Matrix6d& current_covariance,
                                  const Rigid3& reference, const Matrix6d& reference_covariance,
                                  const Eigen::Vector3d& axis_in_tool,
                                  const ToolAxisDeviationOptions& options);

}  // namespace tcpcal
