// The simulator as a library: options -> Simulate() -> a dataset with its ground truth
// (COLMAP's scene/synthetic.h pattern). The dataset writer (dataset_writer.h) and
// `tcpcal simulate` put it on disk; tests of later layers call Simulate() directly, usually
// with render_images = false.
//
// For every pose of the trajectory (trajectory.h), in order:
//   1. joints: IK on the NOMINAL chain for the commanded flange pose (PlanTrajectory);
//   2. the simulated controller moves there (robot_error.h): it reports the nominal FK of its
//      joints (base_from_flange, what poses.csv holds), while the flange really is at the
//      TRUE chain's FK times this move's repeatability noise (gt_base_from_flange);
//   3. the exact projections of the true TCP (the tool origin) through both cameras
//      (gt_uv_left, gt_uv_right: noise-free, what observations.csv holds);
//   4. optionally the left and right images of every marker, rendered from the TRUE pose
//      (renderer.h), with defocus and read noise, alone (a clean scene) or in a cluttered
//      cell (options.scene, cluttered_scene.h), whose record of what it drew is kept per pose.
// Random streams, all from `seed`: the robot's kinematic errors and then the per-move noise
// come from SimulatedController(seed); the images from one std::mt19937_64 seeded with
// std::seed_seq{low 32 bits of seed, high 32 bits, 1}, used left then right for each pose
// in order; a cluttered scene (cluttered_scene.h) lays itself out and draws its per-pose
// glints and cables from streams 2 and 3 of the same seed, so the clean images never change.
// Same options, same dataset, bit for bit.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/robot/robot_error.h"
#include "tcpcal/sim/cell.h"
#include "tcpcal/sim/cluttered_scene.h"
#include "tcpcal/sim/renderer.h"
#include "tcpcal/sim/scene.h"
#include "tcpcal/sim/trajectory.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

// The renderer's defaults for simulated datasets: 2 DN read noise and 0.7 px defocus, which
// give a disk centroid scatter of a few hundredths of a pixel, as measured on real
// retro-reflective targets (docs/formats.md).
RenderOptions DefaultSimulationRenderOptions();

struct SimulationOptions {
  // Seeds everything random (see the file comment).
  std::uint64_t seed = 1;
  CellOptions cell;
  TrajectoryOptions trajectory;
  // When false the true chain is the nominal one (only repeatability noise remains).
  bool kinematic_errors = false;
  // Sizes of the kinematic errors when kinematic_errors is true.
  KinematicErrorOptions kinematic_error_sizes;
  // Per-move repeatability noise (default sigma 0.02 mm and 0.002 deg per axis).
  RepeatabilityOptions repeatability;
  // Render the images. Tests that only need poses and projections turn this off (fast).
  bool render_images = true;
  // Image formation (levels, super-sampling, blur sigma, read noise, shot noise).
  RenderOptions render = DefaultSimulationRenderOptions();
  // What else the cameras see (scene.h): clean (the default) renders the markers alone.
  SceneOptions scene;
  // A "bump" (a collision after the reference calibration): the true tool becomes
  //   gt_flange_from_tool = Rigid3(R_ref * Rx(bump_rotation_x_rad), t_ref + bump_translation_mm)
  // where (R_ref, t_ref) = cell.gt_flange_from_tool: the TCP moves by bump_translation_mm in
  // the flange frame and the tool frame turns about its own x axis. The cell, and so
  // gt_sensor_from_base, is built from the UNBUMPED tool, so a reference dataset and a bumped
  // one made from the same options share the sensor and base, as after a real collision.
  Eigen::Vector3d bump_translation_mm = Eigen::Vector3d::Zero();
  double bump_rotation_x_rad = 0.0;
  // A verification dataset instead of a calibration: the poses are MakeVerificationPoses
  // (trajectory.h) about trajectory.nominal_flange_from_tool, the TCP the controller is told
  // (trajectory's counts and tilt are then unused, its visibility margins still apply). The
  // tip's true spread over them is the wander the verification should measure.
  std::optional<VerificationTrajectoryOptions> verification;

  // CHECKs every nested Check().
  void Check() const;
};

// The exact projections of one target's true centre (noise-free, as gt_uv_left/right for the
// TCP): what a multi-target detector should find after the perspective-bias correction.
struct SimulatedTargetProjection {
  std::string id;                                                 // ToolTarget::id
  Eigen::Vector3d gt_center_in_sensor = Eigen::Vector3d::Zero();  // mm
  Eigen::Vector3d gt_normal_in_sensor = Eigen::Vector3d::Zero();  // unit; disks only (else 0)
  Eigen::Vector2d gt_uv_left = Eigen::Vector2d::Zero();           // px
  Eigen::Vector2d gt_uv_right = Eigen::Vector2d::Zero();          // px
};

struct SimulatedPose {
  std::string id;  // "t01", ..., "o06"
  PoseKind kind = PoseKind::kTranslation;
  Joints q_serial = Joints::Zero();      // IK on the nominal chain, rad
  Joints q_controller = Joints::Zero();  // what the controller was commanded and shows, rad
  // What the controller reports: nominal FK of q_controller (tool0 in wobj0).
  Rigid3 base_from_flange;
  // Where the flange really was: true chain FK * repeatability noise.
  Rigid3 gt_base_from_flange;
  // The true TCP in the sensor (left camera) frame, mm, and its exact projections, px.
  Eigen::Vector3d gt_tcp_in_sensor = Eigen::Vector3d::Zero();
  Eigen::Vector2d gt_uv_left = Eigen::Vector2d::Zero();
  Eigen::Vector2d gt_uv_right = Eigen::Vector2d::Zero();
  // Every marker's true centre and its projections, in cell.markers' order.
  std::vector<SimulatedTargetProjection> gt_targets;
  // CV_8UC1 images; empty when SimulationOptions::render_images is false.
  cv::Mat left_image;
  cv::Mat right_image;
  // A cluttered scene's record of what each camera saw besides the targets (distractors,
  // glints, the cable's occlusion) and whether the cable crossed the target; empty for a clean
  // scene or without images.
  SceneView scene_left;
  SceneView scene_right;
  bool scene_cable = false;
};

struct SimulatedDataset {
  SimulationOptions options;
  // cell.gt_flange_from_tool is the tool as simulated (bumped, if a bump is set);
  // options.cell.gt_flange_from_tool is the one before the bump.
  Cell cell;
  // The robot's true errors (all zero when kinematic_errors is false).
  KinematicErrors gt_kinematic_errors;
  std::vector<SimulatedPose> poses;
};

// options.cell.gt_flange_from_tool with the bump applied (identity bump: unchanged).
Rigid3 BumpedFlangeFromTool(const SimulationOptions& options);

// The TCP target's centres as a detector measures them, for solver tests and benchmarks without
// images: per pose the exact projections plus N(0, sigma_px^2) per coordinate (NormalDraw from
// rng: left u, v, then right u, v, pose by pose), with that covariance, the reported flange pose
// and the kind. CHECKs sigma_px >= 0.
std::vector<PixelSample> MeasuredCentres(const SimulatedDataset& dataset, double sigma_px,
                                         std::mt19937_64& rng);

// Builds the cell, plans the trajectory and simulates every pose (file comment). Fails, with
// the pose and the reason, when the cell cannot be built (unknown rig preset, start joints out
// of limits) or a pose is unreachable or leaves an image (PlanTrajectory), or when the true TCP
// or a marker's centre does not project (it lies behind a camera). CHECKs options.Check().
StatusOr<SimulatedDataset> Simulate(const SimulationOptions& options);

}  // namespace tcpcal
