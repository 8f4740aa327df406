// Planning a calibration for a real cell (`tcpcal plan`): from a start flange pose at which
// the user sees the target near both image centres, the paper's trajectory (sim/trajectory.h:
// N pure translations, M tilts about the nominal TCP spread around the tool axis), each pose
// checked to keep the target inside both images and facing both cameras and, with a robot
// model, reachable by IK within the joint limits. Plan once, reuse the program at every
// recalibration (Liu et al. 2015, sec. 3.1).
//
// The sensor's pose in the base is unknown before calibrating, so the visibility checks assume
// what the user arranged at the start pose (docs/cli.md, "tcpcal plan"): the nominal TCP lies
// where the two optical axes pass closest (StereoGeometry::closest_approach) and the tool axis
// points toward the cameras along the bisector of the optical axes, with the sensor upright
// (image up = base up_in_base). That is sim/cell.h's construction (SensorFromBaseFacing); the
// image margin absorbs how far the real start differs from it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/robot/serial_chain.h"
#include "tcpcal/sim/trajectory.h"
#include "tcpcal/tool/tool_target.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct CalibrationPlanOptions {
  // Counts, translation step, tilt angle, the nominal tool (about whose TCP the tilts turn)
  // and the visibility margins: sim/trajectory.h. num_orientations must be 0 or >= 3: tilts
  // about two opposite axes (M = 2) turn about one line, which leaves the TCP's component
  // along it unobservable.
  TrajectoryOptions trajectory;
  // The target on the tool, in the tool frame (default: a 6 mm disk at the TCP facing +z).
  ToolTarget marker;
  // The robot's nominal chain for reachability (IK within joint limits, seeded at the start
  // pose's joints so every pose keeps the start's arm configuration); nullptr: no check.
  const SerialChain* robot = nullptr;
  // The base's up direction, which the sensor's image-up (-y) is assumed aligned with.
  Eigen::Vector3d up_in_base = Eigen::Vector3d::UnitZ();
  // A verification trajectory instead (`tcpcal plan --verify`): MakeVerificationPoses about
  // trajectory.nominal_flange_from_tool (the TCP under test), ids verification_id_prefix
  // followed by the pose number; trajectory's counts and tilt are then unused.
  std::optional<VerificationTrajectoryOptions> verification;
  char verification_id_prefix = 'v';

  // CHECKs trajectory.Check(), marker.Check(), num_orientations != 1, 2, a non-zero up, and
  // verification->Check() with a letter as its prefix.
  void Check() const;
};

struct CalibrationPlan {
  Rigid3 start_base_from_flange;
  // IK of the start pose when a robot was given (serial joints, serial_chain.h).
  std::optional<Joints> start_q_serial;
  // The sensor pose the visibility checks assumed (see the header comment), and the nominal
  // TCP in the sensor frame at the start (the optical axes' closest approach).
  Rigid3 assumed_sensor_from_base;
  Eigen::Vector3d tcp_in_sensor_at_start = Eigen::Vector3d::Zero();
  // The poses in order t01..tNN, o01..oMM; q_serial filled when a robot was given.
  std::vector<TrajectoryPose> poses;
  // Per pose, the nominal TCP's projection in the left and right image (px), at the assumed
  // sensor pose: how close to the edges the plan goes.
  std::vector<Eigen::Vector2d> uv_left, uv_right;
};

// The plan for `rig` from start_base_from_flange. Fails with kOutOfRange naming the pose and
// why when a pose is unreachable or outside the joint limits ("pose t05: unreachable: ...",
// "pose o02: joint limits: ...", also "start pose: ..."), when the target leaves an image or
// turns away from a camera (CheckTargetVisible's messages), or when the start pose itself does
// not see the target; kDegenerate when the rig's optical axes have no closest approach in
// front of both cameras or the tool axis is parallel to up_in_base. CHECKs options.Check().
StatusOr<CalibrationPlan> PlanCalibration(const StereoRig& rig,
                                          const Rigid3& start_base_from_flange,
                                          const CalibrationPlanOptions& options);

}  // namespace tcpcal
