#include "tcpcal/sim/simulation.h"

#include <cmath>
#include <optional>
#include <random>

#include "tcpcal/sim/functional_accuracy.h"
#include "tcpcal/util/check.h"

namespace tcpcal {

RenderOptions DefaultSimulationRenderOptions() {
  RenderOptions render;
  render.blur_sigma_px = 0.7;
  render.read_noise_dn = 2.0;
  return render;
}

void SimulationOptions::Check() const {
  cell.Check();
  trajectory.Check();
  kinematic_error_sizes.Check();
  repeatability.Check();
  render.Check();
  scene.Check();
  TCPCAL_CHECK(bump_translation_mm.allFinite());
  TCPCAL_CHECK(std::isfinite(bump_rotation_x_rad));
  if (verification) verification->Check();
}

Rigid3 BumpedFlangeFromTool(const SimulationOptions& options) {
  const Rigid3& reference = options.cell.gt_flange_from_tool;
  const Eigen::Quaterniond turn(
      Eigen::AngleAxisd(options.bump_rotation_x_rad, Eigen::Vector3d::UnitX()));
  return Rigid3((reference.rotation * turn).normalized(),
                reference.translation + options.bump_translation_mm);
}

std::vector<PixelSample> MeasuredCentres(const SimulatedDataset& dataset, double sigma_px,
                                         std::mt19937_64& rng) {
  TCPCAL_CHECK(std::isfinite(sigma_px) && sigma_px >= 0.0);
  std::vector<PixelSample> pixels;
  for (const SimulatedPose& p : dataset.poses) {
    PixelSample s;
    s.id = p.id;
    s.base_from_flange = p.base_from_flange;
    s.kind = p.kind;
    s.uv_left = p.gt_uv_left + sigma_px * Eigen::Vector2d(NormalDraw(rng), NormalDraw(rng));
    s.uv_right = p.gt_uv_right + sigma_px * Eigen::Vector2d(NormalDraw(rng), NormalDraw(rng));
    s.covariance_px2 = Eigen::Matrix4d::Identity() * sigma_px * sigma_px;
    pixels.push_back(s);
  }
  return pixels;
}

StatusOr<SimulatedDataset> Simulate(const SimulationOptions& options) {
  options.Check();
  StatusOr<Cell> cell = MakeCell(options.cell);
  if (!cell.ok()) return cell.status();
  // After MakeCell: the sensor was placed for the reference tool and stays where it is.
  cell->gt_flange_from_tool = BumpedFlangeFromTool(options);
  StatusOr<std::vector<TrajectoryPose>> trajectory =
      options.verification
          ? PlanPoses(*cell,
                      MakeVerificationPoses(cell->start_base_from_flange,
                                            options.trajectory.nominal_flange_from_tool,
                                            *options.verification),
                      options.trajectory)
          : PlanTrajectory(*cell, options.trajectory);
  if (!trajectory.ok()) return trajectory.status();

  SimulatedController controller(cell->nominal_robot, SimulatedControllerOptionsOf(options));

  std::seed_seq image_seed{static_cast<std::uint32_t>(options.seed),
                           static_cast<std::uint32_t>(options.seed >> 32), std::uint32_t{1}};
  std::mt19937_64 image_rng(image_seed);
  std::optional<ClutteredScene> cluttered;
  if (options.render_images && options.scene.kind == SceneKind::kCluttered) {
    cluttered.emplace(*cell, options.scene, options.render, options.seed);
  }

  SimulatedDataset dataset{.options = options,
                           .cell = *cell,
                           .gt_kinematic_errors = controller.kinematic_errors(),
                           .poses = {}};
  for (const TrajectoryPose& planned : *trajectory) {
    SimulatedPose pose;
    pose.id = planned.id;
    pose.kind = planned.kind;
    pose.q_serial = planned.q_serial;
    pose.q_controller = cell->nominal_robot.ControllerFromSerialJoints(planned.q_serial);
    const ControllerMove move = controller.Move(pose.q_controller);
    pose.base_from_flange = move.reported_base_from_flange;
    pose.gt_base_from_flange = move.gt_base_from_flange;

    const Rigid3 left_from_tool = cell->SensorFromTool(pose.gt_base_from_flange);
    const Rigid3 right_from_tool = cell->rig.right_from_left * left_from_tool;
    pose.gt_tcp_in_sensor = left_from_tool.translation;
    const std::optional<Eigen::Vector2d> uv_left =
        cell->rig.left.Project(left_from_tool.translation);
    const std::optional<Eigen::Vector2d> uv_right =
        cell->rig.right.Project(right_from_tool.translation);
    if (!uv_left || !uv_right) {
      return OutOfRange("pose " + pose.id + ": the true TCP is behind the " +
                        (uv_left ? "right" : "left") + " camera");
    }
    pose.gt_uv_left = *uv_left;
    pose.gt_uv_right = *uv_right;
    for (const ToolTarget& marker : cell->markers) {
      SimulatedTargetProjection t;
      t.id = marker.id;
      t.gt_center_in_sensor = left_from_tool * marker.p_in_tool;
      if (marker.type == TargetType::kDisk) {
        t.gt_normal_in_sensor = (left_from_tool.rotation * marker.normal_in_tool).normalized();
      }
      const auto l = cell->rig.left.Project(t.gt_center_in_sensor);
      const auto r = cell->rig.right.Project(right_from_tool * marker.p_in_tool);
      if (!l || !r) {
        return OutOfRange("pose " + pose.id + ": target " + marker.id + " is behind the " +
                          (l ? "right" : "left") + " camera");
      }
      t.gt_uv_left = *l;
      t.gt_uv_right = *r;
      pose.gt_targets.push_back(t);
    }

    if (cluttered.has_value()) {
      ClutteredPose rendered = cluttered->Render(left_from_tool, right_from_tool, image_rng);
      pose.left_image = std::move(rendered.left_image);
      pose.right_image = std::move(rendered.right_image);
      pose.scene_left = std::move(rendered.left);
      pose.scene_right = std::move(rendered.right);
      pose.scene_cable = rendered.cable;
    } else if (options.render_images) {
      std::vector<TargetInCamera> left_views;
      std::vector<TargetInCamera> right_views;
      for (const ToolTarget& marker : cell->markers) {
        left_views.push_back({marker, left_from_tool});
        right_views.push_back({marker, right_from_tool});
      }
      pose.left_image = RenderMarkers(cell->rig.left, left_views, options.render, image_rng);
      pose.right_image = RenderMarkers(cell->rig.right, right_views, options.render, image_rng);
    }
    dataset.poses.push_back(std::move(pose));
  }
  return dataset;
}

}  // namespace tcpcal
