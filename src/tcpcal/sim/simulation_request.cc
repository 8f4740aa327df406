#include "tcpcal/sim/simulation_request.h"

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "tcpcal/tool/tool_target.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

void RequireFiniteVector(const Eigen::Vector3d& v, const FieldName& name,
                         const std::string& field) {
  for (int i = 0; i < 3; ++i)
    RequireField(std::isfinite(v[i]), name, field, "must be finite", v[i]);
}

bool AtLeast(double x, double lo) { return std::isfinite(x) && x >= lo; }

// Every range of the request, in the order the CLI has always checked its flags.
void CheckRequest(const SimulationRequest& r, const FieldName& name) {
  RequireField(AtLeast(r.image_noise_dn, 0), name, "image_noise_dn", "must be >= 0 DN",
               r.image_noise_dn);
  RequireField(AtLeast(r.blur_px, 0), name, "blur_px", "must be >= 0 px", r.blur_px);
  RequireField(AtLeast(r.robot_noise_mm, 0), name, "robot_noise_mm", "must be >= 0 mm",
               r.robot_noise_mm);
  RequireField(AtLeast(r.robot_noise_deg, 0), name, "robot_noise_deg", "must be >= 0 deg",
               r.robot_noise_deg);
  RequireField(AtLeast(r.kinematic_error_mm, 0), name, "kinematic_error_mm", "must be >= 0 mm",
               r.kinematic_error_mm);
  RequireField(AtLeast(r.kinematic_error_deg, 0), name, "kinematic_error_deg", "must be >= 0 deg",
               r.kinematic_error_deg);
  RequireField(r.translations >= 0, name, "translations", "must be >= 0", r.translations);
  RequireField(r.orientations >= 0, name, "orientations", "must be >= 0", r.orientations);
  RequireField(r.translations + r.orientations > 0, name, "translations/orientations",
               "need at least one pose in total", 0);
  RequireField(std::isfinite(r.step_mm) && r.step_mm > 0, name, "step_mm", "must be > 0 mm",
               r.step_mm);
  RequireField(std::isfinite(r.tilt_deg) && r.tilt_deg > 0 && r.tilt_deg < 90, name, "tilt_deg",
               "must be in (0, 90) deg", r.tilt_deg);
  RequireField(AtLeast(r.margin_px, 0), name, "margin_px", "must be >= 0 px", r.margin_px);
  RequireField(std::isfinite(r.max_facing_deg) && r.max_facing_deg > 0 && r.max_facing_deg <= 90,
               name, "max_facing_deg", "must be in (0, 90] deg", r.max_facing_deg);
  RequireFiniteVector(r.nominal_tcp_mm, name, "nominal_tcp_mm");
  RequireFiniteVector(r.tcp_mm, name, "tcp_mm");
  RequireFiniteVector(r.bump_mm, name, "bump_mm");
  RequireField(std::isfinite(r.bump_deg) && std::abs(r.bump_deg) < 180, name, "bump_deg",
               "must be in (-180, 180) deg", r.bump_deg);
  RequireField(r.verify_poses >= 3, name, "verify_poses", "must be >= 3", r.verify_poses);
  RequireField(std::isfinite(r.verify_max_deg) && r.verify_max_deg > 0 && r.verify_max_deg < 90,
               name, "verify_max_deg", "must be in (0, 90) deg", r.verify_max_deg);
  RequireFiniteVector(r.tool_rotation_deg, name, "tool_rotation_deg");
  for (int i = 0; i < 3; ++i) {
    RequireField(std::abs(r.tool_rotation_deg[i]) <= 180, name, "tool_rotation_deg",
                 "each angle must be in [-180, 180] deg", r.tool_rotation_deg[i]);
  }
}

// The tool's targets: the preset, with the disk tool's target as the request makes it.
std::vector<ToolTarget> RequestTargets(const SimulationRequest& r, const FieldName& name) {
  std::vector<ToolTarget> markers = ToolPresetTargets(r.tool);
  if (markers.empty())
    throw InputError(name("tool") + ": expected one of " + ToolPresetNames() + ", got '" + r.tool +
                     "'");
  const std::string own_targets = ": only with " + name("tool") + " disk (the default); " +
                                  name("tool") + " " + r.tool + " brings its own targets";
  if (r.tool != "disk" && r.marker != "disk") throw InputError(name("marker") + own_targets);
  if (r.tool != "disk" && r.marker_diameter_mm != 0.0)
    throw InputError(name("marker_diameter_mm") + own_targets);
  RequireField(AtLeast(r.marker_diameter_mm, 0), name, "marker_diameter_mm", "must be > 0 mm",
               r.marker_diameter_mm);
  if (r.tool != "disk") return markers;
  ToolTarget& marker = markers.at(0);
  if (r.marker == "disk") {
    marker.type = TargetType::kDisk;
    marker.diameter_mm = r.marker_diameter_mm > 0 ? r.marker_diameter_mm : 6.0;
  } else if (r.marker == "sphere") {
    marker.type = TargetType::kSphere;
    marker.diameter_mm = r.marker_diameter_mm > 0 ? r.marker_diameter_mm : 10.0;
  } else {
    throw InputError(name("marker") + ": expected disk or sphere, got '" + r.marker + "'");
  }
  return markers;
}

}  // namespace

SimulationOptions ToSimulationOptions(const SimulationRequest& r, const FieldName& name) {
  CheckRequest(r, name);
  SimulationOptions s;
  s.seed = r.seed;
  s.cell.rig_preset = r.preset;
  // About the fixed flange axes x, then y, then z: R = Rz(RZ) Ry(RY) Rx(RX).
  const Eigen::Quaterniond tool_rotation =
      Eigen::AngleAxisd(r.tool_rotation_deg[2] * kDegToRad, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(r.tool_rotation_deg[1] * kDegToRad, Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(r.tool_rotation_deg[0] * kDegToRad, Eigen::Vector3d::UnitX());
  s.cell.gt_flange_from_tool = Rigid3(tool_rotation.normalized(), r.tcp_mm);
  s.bump_translation_mm = r.bump_mm;
  s.bump_rotation_x_rad = r.bump_deg * kDegToRad;
  s.cell.markers = RequestTargets(r, name);

  s.trajectory.num_translations = r.translations;
  s.trajectory.translation_step_mm = r.step_mm;
  s.trajectory.num_orientations = r.orientations;
  s.trajectory.tilt_rad = r.tilt_deg * kDegToRad;
  s.trajectory.nominal_flange_from_tool = Rigid3::Translation(r.nominal_tcp_mm);
  s.trajectory.image_margin_px = r.margin_px;
  s.trajectory.max_facing_angle_rad = r.max_facing_deg * kDegToRad;

  s.kinematic_errors = r.kinematic_errors;
  s.kinematic_error_sizes.length_sigma_mm = r.kinematic_error_mm;
  s.kinematic_error_sizes.twist_sigma_rad = r.kinematic_error_deg * kDegToRad;
  s.kinematic_error_sizes.joint_zero_sigma_rad = r.kinematic_error_deg * kDegToRad;
  s.repeatability.position_sigma_mm = r.robot_noise_mm;
  s.repeatability.rotation_sigma_rad = r.robot_noise_deg * kDegToRad;

  if (r.verify) {
    s.verification = VerificationTrajectoryOptions{.num_poses = r.verify_poses,
                                                   .max_tilt_rad = r.verify_max_deg * kDegToRad};
  }

  s.render.read_noise_dn = r.image_noise_dn;
  s.render.blur_sigma_px = r.blur_px;
  s.render.shot_noise = r.shot_noise;
  return s;
}

}  // namespace tcpcal
