// The simulator's options as a user gives them: mm, degrees, DN and counts, checked and turned
// into SimulationOptions (simulation.h, mm and radians). One implementation for the flags of
// `tcpcal simulate` and the keyword arguments of tcpcal.simulate: every bad value is an
// InputError naming its field as the caller calls it (the CLI's flag, Python's argument), so
// the library's CHECKs never fire on user input.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "tcpcal/sim/cell.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/util/field_name.h"

namespace tcpcal {

struct SimulationRequest {
  std::uint64_t seed = 1;
  std::string preset = "paper-2015";  // the stereo rig (camera/stereo_rig.h presets)
  double image_noise_dn = 2.0;        // Gaussian read noise sigma, DN, >= 0
  double blur_px = 0.7;               // Gaussian defocus sigma, px, >= 0
  bool shot_noise = false;            // Poisson shot noise (40 e-/DN)
  double robot_noise_mm = 0.02;       // repeatability: flange position sigma per axis, >= 0
  double robot_noise_deg = 0.002;     // repeatability: flange rotation sigma per axis, >= 0
  bool kinematic_errors = false;      // the true chain differs from the nominal one
  double kinematic_error_mm = 0.1;    // sigma of each DH length error, >= 0
  double kinematic_error_deg = 0.01;  // sigma of each DH twist and joint zero error, >= 0
  int translations = 6;               // pure translations, >= 0
  double step_mm = 15.0;              // translation step, > 0
  int orientations = 6;               // tilts, >= 0 (translations + orientations > 0)
  double tilt_deg = 25.0;             // tilt angle, in (0, 90)
  // The TCP the robot believes (the tilts' centre) and the true TCP, flange frame, mm, finite.
  Eigen::Vector3d nominal_tcp_mm = Eigen::Vector3d(0.0, 0.0, 165.0);
  Eigen::Vector3d tcp_mm = kPaperTcpInFlangeMm;
  // A collision after the reference calibration (SimulationOptions::bump_*): the TCP moved by
  // bump_mm in the flange frame (finite), the tool turned about its own x by bump_deg, in
  // (-180, 180).
  Eigen::Vector3d bump_mm = Eigen::Vector3d::Zero();
  double bump_deg = 0.0;
  // The tool's targets: a preset of tool/tool_target.h ("disk", "sphere", "three-disks").
  std::string tool = "disk";
  // Rotation of the true tool frame in the flange: RX, RY, RZ about the fixed flange axes x,
  // then y, then z (R = Rz Ry Rx), each in [-180, 180] deg.
  Eigen::Vector3d tool_rotation_deg = Eigen::Vector3d::Zero();
  // With tool "disk" only: the target, "disk" or "sphere", and its diameter (mm, >= 0; 0: 6 mm
  // for a disk, 10 mm for a sphere).
  std::string marker = "disk";
  double marker_diameter_mm = 0.0;
  double margin_px = 20.0;       // target outline this far inside both images, >= 0
  double max_facing_deg = 60.0;  // largest disk normal to camera angle, in (0, 90]
  // A verification dataset (SimulationOptions::verification): verify_poses reorientations (>= 3)
  // within verify_max_deg (in (0, 90)) about nominal_tcp_mm, instead of the calibration poses.
  bool verify = false;
  int verify_poses = 8;
  double verify_max_deg = 30.0;
};

// The library options (render, scene and the rest at their defaults). Throws InputError
// "NAME: WHAT, got VALUE" (NAME = name(field), util/field_name.h) for a value out of its range
// above, an unknown tool or marker, and a marker or marker diameter with a tool other than "disk".
SimulationOptions ToSimulationOptions(const SimulationRequest& request, const FieldName& name);

}  // namespace tcpcal
