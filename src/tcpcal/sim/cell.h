// The simulated calibration cell of Liu et al. 2015 (sec. 3.1, Fig. 4): an ABB IRB 2400 whose
// flange carries a tool with a target on its tip, in front of a converging stereo sensor. This
// is the ground truth every simulated dataset is made from.
//
// Default geometry (MakeCell, all derived, nothing hand-tuned):
//   - the robot starts at controller joints [0, 10, 0, 0, 45, 0] deg: upper arm leaning 10 deg
//     forward, forearm level, wrist bent 45 deg down, far from every joint limit and from the
//     wrist singularity (q5 = 0) even after 25 deg tilts. Nominal FK puts tool0 at
//     [1037.53, 0, 1384.19] mm in the base, ABB quaternion [0.382683, 0, 0.923880, 0]
//     (Ry(135 deg)): the flange z axis points forward and 45 deg down.
//   - the tool is gt_flange_from_tool, by default run 1 of the paper's Table 1:
//     translation [0.1245, 0.2543, 165.5307] mm, identity rotation.
//   - the sensor stands in front of the robot. gt_sensor_from_base is chosen so that, at the
//     start pose (nominal FK of the start joints, gt tool), (a) the true TCP lies at the point
//     where the two optical axes pass closest (165.6 mm in front of the left camera for
//     paper-2015, stereo_geometry.h), (b) the tool z axis points toward the cameras along the
//     bisector of the two optical axes, -(z_left + z_right) / |z_left + z_right|, so a disk on
//     the tip faces both cameras equally (18.4 deg off each for paper-2015), and (c) the
//     sensor is upright: its -y axis (image up) is as close as (b) allows to the base's +z.
//     SensorFromBaseFacing() below does the construction.
//   - the target: one disk of 6 mm diameter centred on the TCP, normal along the tool z axis
//     (or a sphere, or several markers: CellOptions::markers, marker.h).
//
// The robot's own errors (its true chain, repeatability) live in robot_error.h's
// SimulatedController, which the simulation (simulation.h) builds from its seed.
#pragma once

#include <string>
#include <vector>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/robot/serial_chain.h"
#include "tcpcal/tool/tool_target.h"
#include "tcpcal/util/status.h"
#include "tcpcal/util/units.h"

namespace tcpcal {

// The paper's Table 1, run 1: the TCP its stereo method found, used as the simulated truth.
inline const Eigen::Vector3d kPaperTcpInFlangeMm(0.1245, 0.2543, 165.5307);

struct CellOptions {
  // Stereo rig preset (StereoRigPreset names).
  std::string rig_preset = "paper-2015";
  // Controller joints at the start pose, rad (default [0, 10, 0, 0, 45, 0] deg).
  Joints start_q_controller = (Joints() << 0.0, 10.0, 0.0, 0.0, 45.0, 0.0).finished() * kDegToRad;
  // The true tool: flange_from_tool, translation = the TCP in the flange frame, mm.
  Rigid3 gt_flange_from_tool = Rigid3::Translation(kPaperTcpInFlangeMm);
  // Targets on the tool, in the tool frame. Default: one 6 mm disk at the TCP facing along z.
  // The first is the TCP target (the one the single-target solvers use); ToolPresetTargets and
  // ThreeDiskToolTargets (tool/tool_target.h) give the named tools of `tcpcal simulate --tool`.
  std::vector<ToolTarget> markers = {ToolTarget{}};
  // The base's up direction, which the sensor's image-up (-y) is aligned with.
  Eigen::Vector3d up_in_base = Eigen::Vector3d::UnitZ();

  // CHECKs finite values, a valid tool rotation, at least one marker (each ToolTarget::Check, ids
  // unique), and a non-zero up vector.
  void Check() const;
};

struct Cell {
  StereoRig rig;
  // The nominal IRB 2400 (irb2400.h): the chain the controller computes with.
  SerialChain nominal_robot;
  Joints start_q_controller = Joints::Zero();
  Joints start_q_serial = Joints::Zero();
  // Nominal FK of the start joints: the pose the trajectory is built about.
  Rigid3 start_base_from_flange;
  Rigid3 gt_flange_from_tool;
  Rigid3 gt_sensor_from_base;
  std::vector<ToolTarget> markers;

  // gt_sensor_from_base * base_from_flange * gt_flange_from_tool (left camera = sensor).
  Rigid3 SensorFromTool(const Rigid3& base_from_flange) const;
  // right_from_left * SensorFromTool(base_from_flange).
  Rigid3 RightFromTool(const Rigid3& base_from_flange) const;
  // The true TCP (tool origin) in the sensor frame for a flange pose, mm.
  Eigen::Vector3d TcpInSensor(const Rigid3& base_from_flange) const;
};

// Builds the default-geometry cell described above. kNotFound for an unknown rig preset;
// kOutOfRange when the start joints are outside the robot's limits; kDegenerate when the rig's
// optical axes have no closest approach in front of both cameras or the tool axis is vertical
// (no roll is defined by up_in_base). CHECKs options.Check().
StatusOr<Cell> MakeCell(const CellOptions& options);

// The sensor_from_base that puts a tool frame with origin at p_in_sensor and its z axis along
// z_toward_in_sensor (unit), rolled so that the sensor's -y axis is as close as possible to
// up_in_base: rotation R with R * z_tool_in_base = z_toward_in_sensor and R * up_in_base in the
// half-plane spanned by z_toward_in_sensor and -y_sensor, then t = p_in_sensor - R * p_tcp_in_base.
// kDegenerate when z_tool is parallel to up_in_base or z_toward_in_sensor is parallel to y.
StatusOr<Rigid3> SensorFromBaseFacing(const Rigid3& base_from_tool,
                                      const Eigen::Vector3d& p_in_sensor,
                                      const Eigen::Vector3d& z_toward_in_sensor,
                                      const Eigen::Vector3d& up_in_base);

}  // namespace tcpcal
