#include "tcpcal/sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "tcpcal/sim/cell.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

std::string PoseId(char prefix, int index_from_one) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%c%02d", prefix, index_from_one);
  return buffer;
}

std::string Format(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), format, a, b, c);
  return buffer;
}

// Points on a marker's outline in a camera frame: a disk's rim, or the circle where the
// tangent cone from the camera centre touches a sphere (its silhouette). nullopt when the
// camera centre is inside a sphere.
std::optional<std::vector<Eigen::Vector3d>> OutlineInCamera(const ToolTarget& marker,
                                                            const Rigid3& camera_from_tool,
                                                            int samples) {
  const Eigen::Vector3d centre = camera_from_tool * marker.p_in_tool;
  const double radius = 0.5 * marker.diameter_mm;
  Eigen::Vector3d axis;
  Eigen::Vector3d circle_centre;
  double circle_radius = radius;
  if (marker.type == TargetType::kDisk) {
    axis = (camera_from_tool.rotation * marker.normal_in_tool).normalized();
    circle_centre = centre;
  } else {
    const double d = centre.norm();
    if (d <= radius) return std::nullopt;
    axis = centre / d;
    // The tangent points lie on a circle of radius r sqrt(d^2 - r^2) / d at distance
    // (d^2 - r^2) / d from the camera centre.
    circle_radius = radius * std::sqrt(d * d - radius * radius) / d;
    circle_centre = axis * ((d * d - radius * radius) / d);
  }
  const Eigen::Vector3d u = axis.unitOrthogonal();
  const Eigen::Vector3d v = axis.cross(u);
  std::vector<Eigen::Vector3d> points;
  points.reserve(samples);
  for (int k = 0; k < samples; ++k) {
    const double phi = 2.0 * M_PI * k / samples;
    points.push_back(circle_centre + circle_radius * (std::cos(phi) * u + std::sin(phi) * v));
  }
  return points;
}

Status CheckMarkerInCamera(const Camera& camera, const char* camera_name, const ToolTarget& marker,
                           const Rigid3& camera_from_tool, const std::string& pose_id,
                           const TrajectoryOptions& options) {
  const std::string where = "pose " + pose_id + ": ";
  const Eigen::Vector3d centre = camera_from_tool * marker.p_in_tool;
  if (marker.type == TargetType::kDisk) {
    const Eigen::Vector3d normal = (camera_from_tool.rotation * marker.normal_in_tool).normalized();
    const double facing = std::acos(std::clamp(normal.dot(-centre.normalized()), -1.0, 1.0));
    if (facing > options.max_facing_angle_rad) {
      return OutOfRange(where + "disk faces away from the " + camera_name + " camera by " +
                        Format("%.1f deg (max %.1f deg)", facing * kRadToDeg,
                               options.max_facing_angle_rad * kRadToDeg));
    }
  }
  const auto outline = OutlineInCamera(marker, camera_from_tool, options.outline_samples);
  if (!outline)
    return OutOfRange(where + "the " + std::string(camera_name) +
                      " camera is inside the sphere marker");
  const double m = options.image_margin_px;
  for (const Eigen::Vector3d& p : *outline) {
    const std::optional<Eigen::Vector2d> uv = camera.Project(p);
    if (!uv) {
      return OutOfRange(where + "target is behind the " + std::string(camera_name) + " camera");
    }
    if (!camera.IsInImage(*uv, m)) {
      const bool u_out = (*uv)(0) < m - 0.5 || (*uv)(0) > camera.width - 0.5 - m;
      return OutOfRange(where + "target leaves the image of the " + camera_name + " camera " +
                        (u_out ? Format("(u = %.1f px, allowed [%.1f, %.1f] px with the margin)",
                                        (*uv)(0), m - 0.5, camera.width - 0.5 - m)
                               : Format("(v = %.1f px, allowed [%.1f, %.1f] px with the margin)",
                                        (*uv)(1), m - 0.5, camera.height - 0.5 - m)));
    }
  }
  return Status::Ok();
}

}  // namespace

void TrajectoryOptions::Check() const {
  TCPCAL_CHECK(num_translations >= 0 && num_orientations >= 0);
  TCPCAL_CHECK_MSG(num_translations + num_orientations > 0, "a trajectory needs a pose");
  TCPCAL_CHECK(std::isfinite(translation_step_mm) && translation_step_mm > 0.0);
  TCPCAL_CHECK_MSG(std::isfinite(tilt_rad) && tilt_rad > 0.0 && tilt_rad < M_PI,
                   "tilt_rad = " << tilt_rad);
  TCPCAL_CHECK(nominal_flange_from_tool.translation.allFinite());
  TCPCAL_CHECK(std::abs(nominal_flange_from_tool.rotation.norm() - 1.0) < 1e-9);
  TCPCAL_CHECK(std::isfinite(image_margin_px) && image_margin_px >= 0.0);
  TCPCAL_CHECK(max_facing_angle_rad > 0.0 && max_facing_angle_rad <= M_PI / 2);
  TCPCAL_CHECK(outline_samples >= 4);
}

std::vector<TrajectoryPose> MakeTrajectoryPoses(const Rigid3& start_base_from_flange,
                                                const TrajectoryOptions& options) {
  options.Check();
  std::vector<TrajectoryPose> poses;
  for (int k = 0; k < options.num_translations; ++k) {
    Eigen::Vector3d delta = Eigen::Vector3d::Zero();
    delta[(k % 6) / 2] = (k % 2 == 0 ? 1.0 : -1.0) * options.translation_step_mm * (1 + k / 6);
    TrajectoryPose pose;
    pose.id = PoseId('t', k + 1);
    pose.kind = PoseKind::kTranslation;
    // Only the translation changes; the rotation is copied, not recomputed, so it is
    // identical to the start's bit for bit.
    pose.base_from_flange = start_base_from_flange;
    pose.base_from_flange.translation += delta;
    poses.push_back(pose);
  }
  const Rigid3& flange_from_tool = options.nominal_flange_from_tool;
  const Rigid3 base_from_tool = start_base_from_flange * flange_from_tool;
  for (int j = 0; j < options.num_orientations; ++j) {
    const double phi = 2.0 * M_PI * j / options.num_orientations;
    const Eigen::Vector3d axis_in_tool(std::cos(phi), std::sin(phi), 0.0);
    const Rigid3 tilt(Eigen::Quaterniond(Eigen::AngleAxisd(options.tilt_rad, axis_in_tool)),
                      Eigen::Vector3d::Zero());
    TrajectoryPose pose;
    pose.id = PoseId('o', j + 1);
    pose.kind = PoseKind::kOrientation;
    pose.base_from_flange = base_from_tool * tilt * flange_from_tool.Inverse();
    poses.push_back(pose);
  }
  return poses;
}

Status CheckTargetVisible(const Cell& cell, const std::string& pose_id,
                          const Rigid3& base_from_flange, const TrajectoryOptions& options) {
  const Rigid3 left_from_tool = cell.SensorFromTool(base_from_flange);
  const Rigid3 right_from_tool = cell.rig.right_from_left * left_from_tool;
  for (const ToolTarget& marker : cell.markers) {
    if (Status s =
            CheckMarkerInCamera(cell.rig.left, "left", marker, left_from_tool, pose_id, options);
        !s.ok()) {
      return s;
    }
    if (Status s =
            CheckMarkerInCamera(cell.rig.right, "right", marker, right_from_tool, pose_id, options);
        !s.ok()) {
      return s;
    }
  }
  return Status::Ok();
}

void VerificationTrajectoryOptions::Check() const {
  TCPCAL_CHECK_MSG(num_poses >= 3, "num_poses = " << num_poses);
  TCPCAL_CHECK_MSG(std::isfinite(max_tilt_rad) && max_tilt_rad > 0.0 && max_tilt_rad < M_PI / 2,
                   "max_tilt_rad = " << max_tilt_rad);
}

std::vector<TrajectoryPose> MakeVerificationPoses(const Rigid3& start_base_from_flange,
                                                  const Rigid3& flange_from_tool,
                                                  const VerificationTrajectoryOptions& options,
                                                  char id_prefix) {
  options.Check();
  const double golden_angle_rad = M_PI * (3.0 - std::sqrt(5.0));
  const Rigid3 base_from_tool = start_base_from_flange * flange_from_tool;
  std::vector<TrajectoryPose> poses;
  for (int j = 0; j < options.num_poses; ++j) {
    const double theta = options.max_tilt_rad * std::sqrt((j + 0.5) / options.num_poses);
    const double psi = j * golden_angle_rad;
    const Eigen::Vector3d axis_in_tool(std::cos(psi), std::sin(psi), 0.0);
    const Rigid3 tilt(Eigen::Quaterniond(Eigen::AngleAxisd(theta, axis_in_tool)),
                      Eigen::Vector3d::Zero());
    TrajectoryPose pose;
    pose.id = PoseId(id_prefix, j + 1);
    pose.kind = PoseKind::kOrientation;
    pose.base_from_flange = base_from_tool * tilt * flange_from_tool.Inverse();
    poses.push_back(pose);
  }
  return poses;
}

StatusOr<std::vector<TrajectoryPose>> PlanTrajectory(const Cell& cell,
                                                     const TrajectoryOptions& options) {
  return PlanPoses(cell, MakeTrajectoryPoses(cell.start_base_from_flange, options), options);
}

StatusOr<std::vector<TrajectoryPose>> PlanPoses(const Cell& cell, std::vector<TrajectoryPose> poses,
                                                const TrajectoryOptions& options) {
  for (TrajectoryPose& pose : poses) {
    // Seeded at the start joints: every pose is a small move from there, so IK lands on the
    // same arm configuration (no elbow or wrist flip between poses).
    StatusOr<Joints> q_serial =
        SolveIk(cell.nominal_robot, pose.base_from_flange, cell.start_q_serial);
    if (!q_serial.ok()) {
      return Status(q_serial.status().code(),
                    "pose " + pose.id + ": " + q_serial.status().message());
    }
    pose.q_serial = *q_serial;
    if (Status visible = CheckTargetVisible(cell, pose.id, pose.base_from_flange, options);
        !visible.ok()) {
      return visible;
    }
  }
  return poses;
}

}  // namespace tcpcal
