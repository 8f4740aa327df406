#include "tcpcal/plan/calibration_plan.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "tcpcal/plan/design_sigma.h"
#include "tcpcal/robot/irb2400.h"
#include "tcpcal/sim/cell.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using ::testing::HasSubstr;

struct PlanSetup {
  Cell cell;
  SerialChain robot = Irb2400();
  CalibrationPlanOptions options;
};

// The simulator's default cell: its start pose is one at which the target is seen at the
// optical axes' closest approach, exactly what `tcpcal plan` asks the user for.
PlanSetup PaperSetup() {
  StatusOr<Cell> cell = MakeCell(CellOptions{});
  EXPECT_TRUE(cell.ok());
  PlanSetup s{.cell = *cell, .robot = Irb2400(), .options = {}};
  s.options.trajectory.nominal_flange_from_tool = cell->gt_flange_from_tool;
  return s;
}

// Visibility recomputed from scratch: the disk's outline (36 points) projected through the
// full lens model at the plan's assumed sensor pose lies `margin` inside both images, and the
// disk faces both cameras within 60 deg.
void ExpectVisible(const StereoRig& rig, const CalibrationPlan& plan, const ToolTarget& marker,
                   const Rigid3& flange_from_tool, double margin_px) {
  for (const TrajectoryPose& pose : plan.poses) {
    const Rigid3 left_from_tool =
        plan.assumed_sensor_from_base * pose.base_from_flange * flange_from_tool;
    for (int cam = 0; cam < 2; ++cam) {
      const Camera& camera = cam == 0 ? rig.left : rig.right;
      const Rigid3 camera_from_tool =
          cam == 0 ? left_from_tool : rig.right_from_left * left_from_tool;
      const Eigen::Vector3d centre = camera_from_tool * marker.p_in_tool;
      const Eigen::Vector3d normal = camera_from_tool.rotation * marker.normal_in_tool;
      EXPECT_LT(std::acos(normal.dot(-centre.normalized())), 60.0 * kDegToRad) << pose.id;
      const Eigen::Vector3d u = normal.unitOrthogonal();
      const Eigen::Vector3d v = normal.cross(u);
      for (int k = 0; k < 36; ++k) {
        const double a = 2 * M_PI * k / 36;
        const Eigen::Vector3d p =
            centre + 0.5 * marker.diameter_mm * (std::cos(a) * u + std::sin(a) * v);
        const std::optional<Eigen::Vector2d> uv = camera.Project(p);
        ASSERT_TRUE(uv.has_value()) << pose.id;
        EXPECT_TRUE(camera.IsInImage(*uv, margin_px)) << pose.id << " " << uv->transpose();
      }
    }
  }
}

TEST(CalibrationPlan, PaperCellWithRobot) {
  PlanSetup s = PaperSetup();
  s.options.robot = &s.robot;
  s.options.trajectory.num_translations = 6;
  s.options.trajectory.num_orientations = 6;
  StatusOr<CalibrationPlan> plan =
      PlanCalibration(s.cell.rig, s.cell.start_base_from_flange, s.options);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  // The plan's construction of the sensor is the simulator's (sim/cell.h).
  EXPECT_LT(TranslationDistance(plan->assumed_sensor_from_base, s.cell.gt_sensor_from_base), 1e-9);
  EXPECT_LT(RotationDistance(plan->assumed_sensor_from_base, s.cell.gt_sensor_from_base), 1e-12);
  ASSERT_EQ(plan->poses.size(), 12u);
  EXPECT_EQ(plan->poses[0].id, "t01");
  EXPECT_EQ(plan->poses[6].id, "o01");
  EXPECT_EQ(plan->poses[6].kind, PoseKind::kOrientation);
  ASSERT_TRUE(plan->start_q_serial.has_value());
  for (const TrajectoryPose& pose : plan->poses) {
    // IK joints reproduce the pose and respect the limits.
    EXPECT_LT(TranslationDistance(s.robot.BaseFromFlange(pose.q_serial), pose.base_from_flange),
              1e-6);
    EXPECT_TRUE(s.robot.WithinLimits(pose.q_serial));
  }
  ExpectVisible(s.cell.rig, *plan, s.options.marker, s.options.trajectory.nominal_flange_from_tool,
                s.options.trajectory.image_margin_px);
  EXPECT_EQ(plan->uv_left.size(), 12u);
}

TEST(CalibrationPlan, WithoutRobotOnlyVisibility) {
  PlanSetup s = PaperSetup();
  s.options.trajectory.num_translations = 12;
  s.options.trajectory.num_orientations = 8;
  s.options.trajectory.tilt_rad = 20 * kDegToRad;
  StatusOr<CalibrationPlan> plan =
      PlanCalibration(s.cell.rig, s.cell.start_base_from_flange, s.options);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  EXPECT_EQ(plan->poses.size(), 20u);
  EXPECT_FALSE(plan->start_q_serial.has_value());
  ExpectVisible(s.cell.rig, *plan, s.options.marker, s.options.trajectory.nominal_flange_from_tool,
                s.options.trajectory.image_margin_px);
}

TEST(CalibrationPlan, NamesThePoseThatFails) {
  PlanSetup s = PaperSetup();
  // 150 mm steps leave the paper rig's ~100 mm field of view at its working distance.
  s.options.trajectory.translation_step_mm = 150;
  s.options.trajectory.max_facing_angle_rad = 89 * kDegToRad;  // (it also turns away by 67 deg)
  StatusOr<CalibrationPlan> plan =
      PlanCalibration(s.cell.rig, s.cell.start_base_from_flange, s.options);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.status().code(), StatusCode::kOutOfRange);
  EXPECT_THAT(plan.status().message(), HasSubstr("pose t01: target leaves the image"));

  // Tilting 80 deg turns the disk away from the cameras.
  s = PaperSetup();
  s.options.trajectory.tilt_rad = 80 * kDegToRad;
  plan = PlanCalibration(s.cell.rig, s.cell.start_base_from_flange, s.options);
  ASSERT_FALSE(plan.ok());
  EXPECT_THAT(plan.status().message(), HasSubstr("pose o01:"));

  // A start pose out of the IRB 2400's reach (5 m away).
  s = PaperSetup();
  s.options.robot = &s.robot;
  Rigid3 far = s.cell.start_base_from_flange;
  far.translation.x() += 5000;
  plan = PlanCalibration(s.cell.rig, far, s.options);
  ASSERT_FALSE(plan.ok());
  EXPECT_THAT(plan.status().message(), HasSubstr("start pose: "));

  // A rig without image size cannot be checked.
  s = PaperSetup();
  StereoRig rig = s.cell.rig;
  rig.left.width = 0;
  plan = PlanCalibration(rig, s.cell.start_base_from_flange, s.options);
  ASSERT_FALSE(plan.ok());
  EXPECT_THAT(plan.status().message(), HasSubstr("has no image size"));
}

TEST(CalibrationPlan, ReachabilityFailureNamesThePose) {
  PlanSetup s = PaperSetup();
  s.options.robot = &s.robot;
  // t01 moves +X by 3 m: beyond the IRB 2400's 1.55 m reach. Reachability is checked before
  // visibility, so the message is IK's.
  s.options.trajectory.translation_step_mm = 3000;
  StatusOr<CalibrationPlan> plan =
      PlanCalibration(s.cell.rig, s.cell.start_base_from_flange, s.options);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.status().code(), StatusCode::kOutOfRange);
  EXPECT_THAT(plan.status().message(), HasSubstr("pose t01: "));
  EXPECT_THAT(plan.status().message(), HasSubstr("unreachable"));
}

// The design's predicted sigma: the Cramer-Rao bound is linear in the pixel noise when the
// robot is perfect, and more tilt gives a better-determined TCP.
TEST(DesignSigma, ScalesWithNoiseAndImprovesWithTilt) {
  PlanSetup s = PaperSetup();
  auto sigma_of = [&](double tilt_deg, double sigma_px, double robot_mm) {
    s.options.trajectory.tilt_rad = tilt_deg * kDegToRad;
    StatusOr<CalibrationPlan> plan =
        PlanCalibration(s.cell.rig, s.cell.start_base_from_flange, s.options);
    EXPECT_TRUE(plan.ok()) << plan.status().ToString();
    std::vector<Rigid3> flanges;
    for (const TrajectoryPose& p : plan->poses) flanges.push_back(p.base_from_flange);
    DesignSigmaOptions o;
    o.sigma_px = sigma_px;
    o.robot_sigma_mm = robot_mm;
    StatusOr<DesignSigma> sigma =
        PredictDesignSigma(s.cell.rig, flanges, plan->assumed_sensor_from_base,
                           s.options.trajectory.nominal_flange_from_tool.translation, o);
    EXPECT_TRUE(sigma.ok()) << sigma.status().ToString();
    return *sigma;
  };
  const DesignSigma a = sigma_of(25, 0.1, 0.0);
  const DesignSigma b = sigma_of(25, 0.3, 0.0);
  EXPECT_TRUE(((b.tcp_sigma_mm - 3.0 * a.tcp_sigma_mm).array().abs() < 1e-9).all());
  EXPECT_NEAR(b.tcp_95_radius_mm, 3.0 * a.tcp_95_radius_mm, 1e-9);
  EXPECT_GT(a.tcp_95_radius_mm, a.tcp_sigma_mm.maxCoeff());
  const DesignSigma flat = sigma_of(10, 0.1, 0.0);
  EXPECT_GT(flat.tcp_95_radius_mm, a.tcp_95_radius_mm);
  const DesignSigma noisy_robot = sigma_of(25, 0.1, 0.02);
  EXPECT_GT(noisy_robot.tcp_95_radius_mm, a.tcp_95_radius_mm);
}

}  // namespace
}  // namespace tcpcal
