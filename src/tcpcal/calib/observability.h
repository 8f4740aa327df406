// Can a set of robot poses determine the TCP? Answers from the information matrix of the model
// p_i = R0 (R_i Pe + T_i) + T0 (docs/solvers.md, "Observability"), always with the fix.
//
// The figure used is the geometric dilution of precision (DOP, as in GPS): the standard
// deviation of Pe along each eigen-direction of its marginal covariance when every measured
// point has 1 mm isotropic noise, after marginalising sensor_from_base (unless it is known).
// It depends only on the design (poses and TCP length), not on the noise level: multiply by the
// point noise to get millimetres. The paper's 6+6 design at 165 mm has DOP [1.35, 1.35, 0.95].
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct ObservabilityOptions {
  // A TCP direction whose DOP exceeds this is weak: the result stands, with a warning.
  double weak_dop = 5.0;
  // Above this it is unobservable: kDegenerate (a 1 mm-class tilt design gives ~1e3).
  double unobservable_dop = 1e3;
  // sensor_from_base rotation is weak when the TCP positions in the base frame spread this
  // little across their second axis relative to the first (nearly collinear motion).
  double weak_spread_ratio = 0.05;
  // Two poses closer than this (mm, and rad of rotation) count as the same.
  double same_pose_tolerance_mm = 1e-6;
  double same_rotation_tolerance_rad = 1e-6;
  void Check() const;
};

struct ObservabilityReport {
  Eigen::Vector3d tcp_dop = Eigen::Vector3d::Zero();             // descending (worst first)
  Eigen::Matrix3d tcp_directions = Eigen::Matrix3d::Identity();  // unit columns, flange frame
  std::vector<std::string> warnings;  // weak directions, each naming the fix
};

// Checks that need no estimate: at least `min_poses` poses, all finite, not all the same pose
// (static data), and, unless sensor_from_base is known, enough distinct orientations with
// non-parallel rotation axes to separate Pe from T0. kDegenerate naming the fix otherwise.
Status CheckTcpDesign(const std::vector<Rigid3>& base_from_flange, int min_poses,
                      bool sensor_from_base_known, const ObservabilityOptions& options = {});

// The full analysis at an estimate (the Jacobian depends on Pe and R0): kDegenerate when a
// direction of Pe or of sensor_from_base's rotation is unobservable; warnings when weak.
StatusOr<ObservabilityReport> AnalyzeObservability(const std::vector<Rigid3>& base_from_flange,
                                                   const Rigid3& sensor_from_base,
                                                   const Eigen::Vector3d& tcp_in_flange,
                                                   bool sensor_from_base_known,
                                                   const ObservabilityOptions& options = {});

// "add a tilt about the tool's X axis" (the flange axis most perpendicular to the poorly
// determined TCP direction v, in the flange frame), with the diagnosis of why, e.g. "all
// orientation changes are about one axis (flange [0.00, 1.00, 0.00])".
std::string FixForTcpDirection(const std::vector<Rigid3>& base_from_flange,
                               const Eigen::Vector3d& v_in_flange);

// "add a move along base Y": the base axis most perpendicular to the line direction d.
std::string FixForCollinearMotion(const Eigen::Vector3d& d_in_base);

// "[0.00, 1.00, 0.00]"
std::string FormatVector(const Eigen::Vector3d& v, int precision = 2);

}  // namespace tcpcal
