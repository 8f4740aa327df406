// The paper's calibration trajectory (Liu et al. 2015, sec. 3.1: "six translations, six
// orientation changes") as commanded flange poses, and the checks that make it usable in a
// cell: every pose reachable by inverse kinematics on the robot's NOMINAL chain (what the
// controller can execute) and the target seen by both cameras.
//
// Poses are built about a start flange pose F0 = base_from_flange at the cell's start joints:
//   translation k (k = 0..N-1): base_from_flange = Translation(s_k * e_k) * F0, where e_k
//     cycles through +X, -X, +Y, -Y, +Z, -Z of the BASE frame and s_k = step * (1 + k / 6)
//     (integer division: a second round of six goes twice as far). The rotation is F0's,
//     bit for bit: these are the pure translations eq. 4-5 of the paper needs.
//   orientation j (j = 0..M-1): a tilt by `tilt_rad` about the axis
//     a_j = cos(phi_j) x_tool + sin(phi_j) y_tool, phi_j = 2 pi j / M, which is perpendicular
//     to the tool axis z_tool, through the NOMINAL TCP (the flange_from_tool the robot
//     believes, not the truth):
//       base_from_tool_j = F0 * nominal_flange_from_tool * Rot(a_j, tilt)
//       base_from_flange_j = base_from_tool_j * nominal_flange_from_tool^-1,
//     so the nominal TCP stays put in the base frame while the true one moves by
//     |true TCP - nominal TCP| * 2 sin(tilt / 2) at most: the signal eq. 8 of the paper solves.
// Ids: translations "t01".."tNN", orientations "o01".."oMM" (two digits, more when needed).
//
// A verification trajectory (MakeVerificationPoses) reorients the tool about the TCP under test
// and nothing else: told that TCP, the controller should keep the physical tip on one point, and
// the tip's spread over the poses is what a user of that TCP sees (calib/tip_wander.h).
#pragma once

#include <string>
#include <vector>

#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/robot/serial_chain.h"
#include "tcpcal/tool/pose_kind.h"
#include "tcpcal/util/status.h"
#include "tcpcal/util/units.h"

namespace tcpcal {

struct Cell;

struct TrajectoryOptions {
  // Number of pure translations (the paper: 6).
  int num_translations = 6;
  // Length of the first six translations, mm (the paper's protocol: 15 mm).
  double translation_step_mm = 15.0;
  // Number of tilts (the paper: 6), about axes evenly spread around the tool axis.
  int num_orientations = 6;
  // Tilt angle of every orientation change, rad (default 25 deg).
  double tilt_rad = 25.0 * kDegToRad;
  // The TCP the robot believes (its tool data), about which the tilts turn. Default: the
  // drawing value of the paper's attachment A, 165 mm along the flange z axis.
  Rigid3 nominal_flange_from_tool = Rigid3::Translation(Eigen::Vector3d(0.0, 0.0, 165.0));

  // Visibility: every point of the target's projected outline must lie this far inside both
  // images, px.
  double image_margin_px = 20.0;
  // Visibility: a disk's normal must point within this angle of the direction to each camera
  // centre, rad (spheres face every camera).
  double max_facing_angle_rad = 60.0 * kDegToRad;
  // Points sampled on each target's outline for the image check.
  int outline_samples = 36;

  // CHECKs counts >= 0, at least one pose, step > 0, 0 < tilt < pi/2 ... (see .cc).
  void Check() const;
};

struct TrajectoryPose {
  std::string id;  // "t01", "o03", ...
  PoseKind kind = PoseKind::kTranslation;
  // The commanded flange pose, which is also what the controller reports: nominal FK of
  // q_serial (to IK tolerance).
  Rigid3 base_from_flange;
  // Serial joint angles from IK on the nominal chain (serial_chain.h explains serial vs
  // controller joints). Zero until PlanTrajectory fills it.
  Joints q_serial = Joints::Zero();
};

// The commanded poses about start_base_from_flange, in order t01..tNN, o01..oMM. Pure
// geometry: no reachability or visibility check.
std::vector<TrajectoryPose> MakeTrajectoryPoses(const Rigid3& start_base_from_flange,
                                                const TrajectoryOptions& options);

struct VerificationTrajectoryOptions {
  // Reorientations per work point (default 8).
  int num_poses = 8;
  // The largest tilt of the tool axis from its direction at the start, rad (default 30 deg).
  double max_tilt_rad = 30.0 * kDegToRad;
  // CHECKs num_poses >= 3 and 0 < max_tilt_rad < pi/2.
  void Check() const;
};

// The verification poses about start_base_from_flange, ids "<prefix>01".."<prefix>NN", kind
// orientation. Pose j of N turns the tool about its TCP (the translation of flange_from_tool,
// the TCP the controller is told) by
//   theta_j = max_tilt * sqrt((j + 1/2) / N)   about   cos(psi_j) x_tool + sin(psi_j) y_tool,
//   psi_j = j * 137.508 deg (the golden angle),
// so the tool axis visits a Fibonacci spiral over the cap of half-angle max_tilt: equal area of
// the cap per pose, every pose at its own tilt and azimuth, unlike the calibration's tilts (all
// of one angle, at azimuths 360 / M apart). The TCP stays put in the base frame:
//   base_from_flange_j = start * flange_from_tool * Rot(axis_j, theta_j) * flange_from_tool^-1.
// Pure geometry: no reachability or visibility check. CHECKs options.Check().
std::vector<TrajectoryPose> MakeVerificationPoses(const Rigid3& start_base_from_flange,
                                                  const Rigid3& flange_from_tool,
                                                  const VerificationTrajectoryOptions& options,
                                                  char id_prefix = 'v');

// OK when the cell's target, with the flange at base_from_flange (and the cell's gt tool and
// gt sensor_from_base), is in front of both cameras, its outline at least image_margin_px
// inside both images, and every disk faces both cameras within max_facing_angle_rad.
// Otherwise kOutOfRange naming the pose and why, e.g. "pose o02: target leaves the image of
// the left camera (u = 1271.3 px, limit [20, 1259] px)" or "pose o04: disk faces away from
// the right camera by 71.2 deg (max 60.0 deg)".
Status CheckTargetVisible(const Cell& cell, const std::string& pose_id,
                          const Rigid3& base_from_flange, const TrajectoryOptions& options);

// MakeTrajectoryPoses about the cell's start pose, then for every pose: IK on the nominal
// chain (seeded at the start joints, limits honoured) and CheckTargetVisible. The first
// failure is returned, naming the pose: "pose t05: unreachable: ..." / "pose o02: joint
// limits: ..." / the visibility messages above.
StatusOr<std::vector<TrajectoryPose>> PlanTrajectory(const Cell& cell,
                                                     const TrajectoryOptions& options);

// The same checks (IK seeded at the cell's start joints, then CheckTargetVisible with the
// margins of `options`) for poses made elsewhere (MakeVerificationPoses); fills q_serial.
StatusOr<std::vector<TrajectoryPose>> PlanPoses(const Cell& cell, std::vector<TrajectoryPose> poses,
                                                const TrajectoryOptions& options);

}  // namespace tcpcal
