#include "tcpcal/sim/cell.h"

#include <cmath>
#include <sstream>

#include "tcpcal/camera/stereo_geometry.h"
#include "tcpcal/robot/irb2400.h"

namespace tcpcal {
namespace {

// Below this |a x b| two unit directions count as parallel for the roll construction.
constexpr double kParallelTolerance = 1e-6;

// Orthonormal frame [first, second, first x second] from a direction and a hint for the
// second axis (Gram-Schmidt). nullopt when they are parallel.
std::optional<Eigen::Matrix3d> FrameFromTwoDirections(const Eigen::Vector3d& first,
                                                      const Eigen::Vector3d& second_hint) {
  const Eigen::Vector3d a = first.normalized();
  const Eigen::Vector3d b_raw = second_hint - second_hint.dot(a) * a;
  if (b_raw.norm() < kParallelTolerance * second_hint.norm()) return std::nullopt;
  const Eigen::Vector3d b = b_raw.normalized();
  Eigen::Matrix3d frame;
  frame << a, b, a.cross(b);
  return frame;
}

}  // namespace

void CellOptions::Check() const {
  TCPCAL_CHECK(start_q_controller.allFinite());
  TCPCAL_CHECK(gt_flange_from_tool.translation.allFinite());
  TCPCAL_CHECK(std::abs(gt_flange_from_tool.rotation.norm() - 1.0) < 1e-9);
  TCPCAL_CHECK_MSG(!markers.empty(), "a cell needs at least one marker on the tool");
  for (size_t i = 0; i < markers.size(); ++i) {
    markers[i].Check();
    for (size_t j = 0; j < i; ++j) {
      TCPCAL_CHECK_MSG(markers[j].id != markers[i].id, "two markers have the id " << markers[i].id);
    }
  }
  TCPCAL_CHECK(up_in_base.allFinite() && up_in_base.norm() > 0.0);
}

Rigid3 Cell::SensorFromTool(const Rigid3& base_from_flange) const {
  return gt_sensor_from_base * base_from_flange * gt_flange_from_tool;
}

Rigid3 Cell::RightFromTool(const Rigid3& base_from_flange) const {
  return rig.right_from_left * SensorFromTool(base_from_flange);
}

Eigen::Vector3d Cell::TcpInSensor(const Rigid3& base_from_flange) const {
  return SensorFromTool(base_from_flange).translation;
}

StatusOr<Rigid3> SensorFromBaseFacing(const Rigid3& base_from_tool,
                                      const Eigen::Vector3d& p_in_sensor,
                                      const Eigen::Vector3d& z_toward_in_sensor,
                                      const Eigen::Vector3d& up_in_base) {
  const Eigen::Vector3d z_tool_in_base = base_from_tool.rotation * Eigen::Vector3d::UnitZ();
  // The same two directions seen from both frames: the tool axis, and "up" (base +z, sensor
  // -y). Mapping one frame built from them onto the other gives the rotation.
  const auto in_base = FrameFromTwoDirections(z_tool_in_base, up_in_base);
  if (!in_base) {
    return Degenerate("the tool axis is parallel to the base's up direction: no camera roll");
  }
  const auto in_sensor = FrameFromTwoDirections(z_toward_in_sensor, -Eigen::Vector3d::UnitY());
  if (!in_sensor) {
    return Degenerate("the viewing direction is parallel to the sensor's y axis: no camera roll");
  }
  const Eigen::Matrix3d sensor_from_base_rotation = *in_sensor * in_base->transpose();
  const Eigen::Quaterniond q(sensor_from_base_rotation);
  return Rigid3(q.normalized(), p_in_sensor - q.normalized() * base_from_tool.translation);
}

StatusOr<Cell> MakeCell(const CellOptions& options) {
  options.Check();
  StatusOr<StereoRig> rig = StereoRigPreset(options.rig_preset);
  if (!rig.ok()) return rig.status();
  SerialChain robot = Irb2400();
  const Joints start_q_serial = robot.SerialFromControllerJoints(options.start_q_controller);
  if (Status limits = robot.CheckLimits(start_q_serial); !limits.ok()) {
    return OutOfRange("start joints: " + limits.message());
  }
  const StereoGeometry geometry = DescribeStereoRig(*rig);
  if (!geometry.closest_approach) {
    return Degenerate("rig '" + options.rig_preset +
                      "': the optical axes have no closest approach in front of both cameras");
  }
  const Eigen::Vector3d z_left = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d z_right_in_sensor =
      rig->right_from_left.rotation.inverse() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d toward_cameras = -(z_left + z_right_in_sensor).normalized();

  const Rigid3 start_base_from_flange = robot.BaseFromFlange(start_q_serial);
  StatusOr<Rigid3> sensor_from_base = SensorFromBaseFacing(
      start_base_from_flange * options.gt_flange_from_tool,
      geometry.closest_approach->midpoint_in_sensor, toward_cameras, options.up_in_base);
  if (!sensor_from_base.ok()) return sensor_from_base.status();

  return Cell{.rig = std::move(rig).value(),
              .nominal_robot = std::move(robot),
              .start_q_controller = options.start_q_controller,
              .start_q_serial = start_q_serial,
              .start_base_from_flange = start_base_from_flange,
              .gt_flange_from_tool = options.gt_flange_from_tool,
              .gt_sensor_from_base = *sensor_from_base,
              .markers = options.markers};
}

}  // namespace tcpcal
