// Synthetic TCP calibration scenes for tests and benchmarks (the simulator layer proper lives
// in sim/, above calib; this is the minimal generator calib's own tests need): a pose design,
// ground truth (gt_) for the TCP and sensor_from_base, exact measurements, then seeded Gaussian
// noise on the pixels, the points and the robot poses the controller reports.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/rigid3.h"

namespace tcpcal {

struct TcpDesign {
  std::vector<Rigid3> base_from_flange;        // the commanded (true) poses
  std::vector<std::optional<PoseKind>> kinds;  // same length
};

struct PaperDesignOptions {
  // The reference flange pose in the base frame (the robot holding the tool in front of the
  // sensor); its translation in mm.
  Rigid3 reference_base_from_flange = Rigid3::FromRotationVector(
      Eigen::Vector3d(0.3, 2.6, -0.4), Eigen::Vector3d(950.0, 150.0, 700.0));
  // The TCP the design assumes (the tilts pivot about it): the tool's nominal length, mm.
  Eigen::Vector3d nominal_tcp_in_flange = Eigen::Vector3d(0.0, 0.0, 160.0);
  double translation_step_mm = 15.0;  // the +-X, +-Y, +-Z moves (base axes)
  double tilt_deg = 25.0;             // the tilts' angle
  int num_translations = 6;           // 0..6: +X, -X, +Y, -Y, +Z, -Z in this order
  int num_tilts = 6;                  // tilt axes at azimuths k * 360 / num_tilts in flange XY
  void Check() const;
};

// The paper's design (section 3.1): translations of the reference pose along +-base X, Y, Z,
// then tilts about axes perpendicular to the tool axis (flange Z), pivoting about the nominal
// TCP so that the target stays in view.
TcpDesign PaperDesign(const PaperDesignOptions& options = {});

struct SyntheticSceneOptions {
  Eigen::Vector3d gt_tcp_in_flange = Eigen::Vector3d(0.35, -0.25, 165.2);  // mm
  // Where the TCP of the design's first pose is in the sensor frame (mm): 165 mm in front of
  // the left camera of paper-2015, where both optical axes meet.
  Eigen::Vector3d tcp_in_sensor_at_first_pose = Eigen::Vector3d(0.0, 0.0, 165.0);
  // Extra rotation of the sensor about its own axes (rad), so that sensor_from_base is generic.
  Eigen::Vector3d sensor_tilt_rvec = Eigen::Vector3d(0.08, -0.12, 0.2);
  // The added noise (sigma_px, point_sigma_mm, robot_sigma_mm/deg); zeros allowed.
  NoiseModel noise;
  uint64_t seed = 1;
  void Check() const;
};

struct SyntheticScene {
  Eigen::Vector3d gt_tcp_in_flange = Eigen::Vector3d::Zero();
  Rigid3 gt_sensor_from_base;
  std::vector<Rigid3> gt_base_from_flange;  // the true poses
  std::vector<Eigen::Vector3d> gt_p_in_sensor;
  // The noisy data: reported poses (robot noise) with measured pixels / points.
  std::vector<PixelSample> pixels;  // empty when no rig was given
  std::vector<PointSample> points;
};

// The gt_sensor_from_base that puts the first pose's TCP at options.tcp_in_sensor_at_first_pose
// with the tool axis pointing back at the sensor (flange Z along -sensor Z, then the tilt).
Rigid3 SyntheticSensorFromBase(const TcpDesign& design, const SyntheticSceneOptions& options);

// Generates the scene. With a rig, pixels are exact projections plus N(0, sigma_px^2) noise
// (CHECKs that every point is in front of both cameras). Points get N(0, point_sigma_mm^2).
// Reported poses follow NoiseModel's convention: R_true = Exp(d_rot) R_reported and
// T_true = T_reported + d_t with d_rot, d_t ~ N(0, robot_sigma^2) per base axis.
SyntheticScene SimulateTcpScene(const TcpDesign& design, const SyntheticSceneOptions& options,
                                const StereoRig* rig);

}  // namespace tcpcal
