#include "tcpcal/tool/tool_target.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tcpcal/sim/simulation.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

TEST(ToolPresets, ThreeDisksAreCoplanarNamedAndTellableApartBySize) {
  const std::vector<ToolTarget> markers = ThreeDiskToolTargets();
  ASSERT_EQ(markers.size(), 3u);
  EXPECT_EQ(markers[0].id, "tip");
  EXPECT_EQ(markers[0].p_in_tool, Eigen::Vector3d::Zero());
  for (size_t i = 0; i < markers.size(); ++i) {
    markers[i].Check();
    EXPECT_EQ(markers[i].type, TargetType::kDisk);
    EXPECT_EQ(markers[i].normal_in_tool, Eigen::Vector3d::UnitZ());
    EXPECT_EQ(markers[i].p_in_tool.z(), 0.0);
    for (size_t j = 0; j < i; ++j) {
      EXPECT_NE(markers[i].id, markers[j].id);
      const double a = markers[i].diameter_mm, b = markers[j].diameter_mm;
      EXPECT_GE(std::abs(a - b), 0.15 * std::max(a, b));
    }
  }
  // Not collinear: the three give the whole tool frame.
  const Eigen::Vector3d u = markers[1].p_in_tool - markers[0].p_in_tool;
  const Eigen::Vector3d v = markers[2].p_in_tool - markers[0].p_in_tool;
  EXPECT_GT(u.cross(v).norm(), 0.5 * u.norm() * v.norm());
  EXPECT_NEAR(u.norm(), 20.0, 1e-12);
  EXPECT_NEAR(v.norm(), 20.0, 1e-12);
  EXPECT_NEAR((u - v).norm(), 20.0, 1e-12);
}

TEST(ToolPresets, NamedPresets) {
  EXPECT_EQ(ToolPresetTargets("disk").size(), 1u);
  EXPECT_EQ(ToolPresetTargets("disk")[0].diameter_mm, ToolTarget{}.diameter_mm);
  ASSERT_EQ(ToolPresetTargets("sphere").size(), 1u);
  EXPECT_EQ(ToolPresetTargets("sphere")[0].type, TargetType::kSphere);
  EXPECT_EQ(ToolPresetTargets("three-disks").size(), 3u);
  EXPECT_TRUE(ToolPresetTargets("four-disks").empty());
}

// The paper's trajectory keeps all three disks inside both images (PlanTrajectory checks every
// marker), they do not overlap, and gt_targets are the projections of each disk's centre.
void ExpectThreeDisksSeen(const Rigid3& gt_flange_from_tool) {
  SimulationOptions options;
  options.render_images = false;
  options.cell.markers = ThreeDiskToolTargets();
  options.cell.gt_flange_from_tool = gt_flange_from_tool;
  auto sim = Simulate(options);
  ASSERT_TRUE(sim.ok()) << sim.status().ToString();
  const Cell& cell = sim->cell;
  ASSERT_EQ(sim->poses.size(), 12u);
  double closest_gap_px = 1e9;
  for (const SimulatedPose& pose : sim->poses) {
    SCOPED_TRACE(pose.id);
    ASSERT_EQ(pose.gt_targets.size(), 3u);
    EXPECT_EQ(pose.gt_targets[0].gt_uv_left, pose.gt_uv_left);
    EXPECT_EQ(pose.gt_targets[0].gt_uv_right, pose.gt_uv_right);
    const Rigid3 left_from_tool = cell.SensorFromTool(pose.gt_base_from_flange);
    for (size_t k = 0; k < 3; ++k) {
      const ToolTarget& m = cell.markers[k];
      const SimulatedTargetProjection& t = pose.gt_targets[k];
      EXPECT_EQ(t.id, m.id);
      const Eigen::Vector3d p = left_from_tool * m.p_in_tool;
      EXPECT_LT((t.gt_center_in_sensor - p).norm(), 1e-9);
      EXPECT_LT((t.gt_uv_left - *cell.rig.left.Project(p)).norm(), 1e-9);
      EXPECT_LT((t.gt_uv_right - *cell.rig.right.Project(cell.rig.right_from_left * p)).norm(),
                1e-9);
      EXPECT_NEAR(t.gt_normal_in_sensor.norm(), 1.0, 1e-12);
      EXPECT_LT(t.gt_normal_in_sensor.dot(p), 0.0);  // faces the camera
      for (size_t j = 0; j < k; ++j) {
        // Image radius ~ f r / z; the gap between the outlines must be clear of the detector's
        // edge profiles (a few px).
        const double f = cell.rig.left.fx;
        const ToolTarget& o = cell.markers[j];
        const double rk = f * 0.5 * m.diameter_mm / t.gt_center_in_sensor.z();
        const double rj = f * 0.5 * o.diameter_mm / pose.gt_targets[j].gt_center_in_sensor.z();
        const double gap = std::min((t.gt_uv_left - pose.gt_targets[j].gt_uv_left).norm(),
                                    (t.gt_uv_right - pose.gt_targets[j].gt_uv_right).norm()) -
                           rk - rj;
        closest_gap_px = std::min(closest_gap_px, gap);
      }
    }
  }
  std::printf("[ measured ] closest gap between two disks' outlines: %.1f px\n", closest_gap_px);
  EXPECT_GT(closest_gap_px, 40.0);
}

TEST(ToolPresets, ThreeDisksStayInBothImagesOverThePaperTrajectory) {
  ExpectThreeDisksSeen(Rigid3::Translation(kPaperTcpInFlangeMm));
}

TEST(ToolPresets, ThreeDisksOnARotatedTool) {
  const Eigen::Quaterniond r = Eigen::AngleAxisd(20.0 * kDegToRad, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(-4.0 * kDegToRad, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(3.0 * kDegToRad, Eigen::Vector3d::UnitX());
  ExpectThreeDisksSeen(Rigid3(r, kPaperTcpInFlangeMm));
}

}  // namespace
}  // namespace tcpcal
