#include "tcpcal/sim/trajectory.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/sim/cell.h"
#include "tcpcal/sim/testing/ik_tolerance.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using testing::kIkToleranceMm;

// Poses are composed in closed form from the start: agreement to rounding of ~1000 mm values.
constexpr double kComposeToleranceMm = 1e-9;
constexpr double kComposeToleranceRad = 1e-12;

Cell DefaultCell() {
  StatusOr<Cell> cell = MakeCell(CellOptions{});
  TCPCAL_CHECK(cell.ok());
  return std::move(cell).value();
}

TEST(Trajectory, TranslationsArePureAndFollowTheBaseAxes) {
  const Rigid3 start =
      Rigid3::FromRotationVector(Eigen::Vector3d(0.1, 0.9, -0.2), Eigen::Vector3d(1000, 20, 1300));
  TrajectoryOptions options;
  options.num_translations = 8;  // a second round starts at 2 x step
  options.num_orientations = 0;
  const std::vector<TrajectoryPose> poses = MakeTrajectoryPoses(start, options);
  ASSERT_EQ(poses.size(), 8u);
  const Eigen::Vector3d expected[] = {{15, 0, 0}, {-15, 0, 0}, {0, 15, 0}, {0, -15, 0},
                                      {0, 0, 15}, {0, 0, -15}, {30, 0, 0}, {-30, 0, 0}};
  for (size_t k = 0; k < poses.size(); ++k) {
    SCOPED_TRACE(poses[k].id);
    EXPECT_EQ(poses[k].kind, PoseKind::kTranslation);
    // Identical rotations, bit for bit: eq. 5 of the paper relies on R being unchanged.
    EXPECT_EQ(poses[k].base_from_flange.rotation.coeffs(), start.rotation.coeffs());
    EXPECT_LT((poses[k].base_from_flange.translation - start.translation - expected[k]).norm(),
              kComposeToleranceMm);
  }
  EXPECT_EQ(poses[0].id, "t01");
  EXPECT_EQ(poses[7].id, "t08");
}

TEST(Trajectory, TiltsTurnAboutAxesPerpendicularToTheToolThroughTheNominalTcp) {
  const Rigid3 start =
      Rigid3::FromRotationVector(Eigen::Vector3d(0.1, 0.9, -0.2), Eigen::Vector3d(1000, 20, 1300));
  TrajectoryOptions options;
  options.num_translations = 0;
  options.nominal_flange_from_tool =
      Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 0).normalized())),
             Eigen::Vector3d(5, -3, 160));
  const std::vector<TrajectoryPose> poses = MakeTrajectoryPoses(start, options);
  ASSERT_EQ(poses.size(), 6u);
  const Rigid3 start_base_from_tool = start * options.nominal_flange_from_tool;
  std::vector<Eigen::Vector3d> axes;
  for (const TrajectoryPose& pose : poses) {
    SCOPED_TRACE(pose.id);
    EXPECT_EQ(pose.kind, PoseKind::kOrientation);
    const Rigid3 base_from_tool = pose.base_from_flange * options.nominal_flange_from_tool;
    // The nominal TCP stays put.
    EXPECT_LT((base_from_tool.translation - start_base_from_tool.translation).norm(),
              kComposeToleranceMm);
    // The motion, seen in the start tool frame, is a rotation by the tilt angle...
    const Eigen::Vector3d rvec = RotationVectorFromQuaternion(
        start_base_from_tool.rotation.inverse() * base_from_tool.rotation);
    EXPECT_NEAR(rvec.norm(), 25.0 * kDegToRad, kComposeToleranceRad);
    // ... about an axis perpendicular to the tool axis z.
    EXPECT_NEAR(rvec.normalized().z(), 0.0, kComposeToleranceRad);
    axes.push_back(rvec.normalized());
  }
  // Six distinct axes, 60 deg apart in turn.
  for (size_t j = 0; j < axes.size(); ++j) {
    EXPECT_NEAR(std::acos(axes[j].dot(axes[(j + 1) % axes.size()])), 60.0 * kDegToRad, 1e-9);
  }
  EXPECT_EQ(poses[0].id, "o01");
  EXPECT_EQ(poses[5].id, "o06");
}

TEST(Trajectory, VerificationPosesTurnAboutTheTcpOverTheWholeCap) {
  const Rigid3 start =
      Rigid3::FromRotationVector(Eigen::Vector3d(0.1, 0.9, -0.2), Eigen::Vector3d(1000, 20, 1300));
  const Rigid3 flange_from_tool(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, -1, 0).normalized())),
      Eigen::Vector3d(3, -2, 170));
  const VerificationTrajectoryOptions options;  // 8 poses within 30 deg
  const std::vector<TrajectoryPose> poses =
      MakeVerificationPoses(start, flange_from_tool, options, 'w');
  ASSERT_EQ(poses.size(), 8u);
  EXPECT_EQ(poses.front().id, "w01");
  EXPECT_EQ(poses.back().id, "w08");
  const Rigid3 start_base_from_tool = start * flange_from_tool;
  const Eigen::Vector3d z_start = start_base_from_tool.rotation * Eigen::Vector3d::UnitZ();
  std::vector<Eigen::Vector3d> z_axes;
  double previous_tilt = 0.0;
  for (const TrajectoryPose& pose : poses) {
    SCOPED_TRACE(pose.id);
    EXPECT_EQ(pose.kind, PoseKind::kOrientation);
    const Rigid3 base_from_tool = pose.base_from_flange * flange_from_tool;
    // The TCP under test stays put: only its orientation changes.
    EXPECT_LT((base_from_tool.translation - start_base_from_tool.translation).norm(),
              kComposeToleranceMm);
    const Eigen::Vector3d z = base_from_tool.rotation * Eigen::Vector3d::UnitZ();
    const double tilt = std::acos(std::clamp(z.dot(z_start), -1.0, 1.0));
    // Within the cap, every pose at its own, larger tilt.
    EXPECT_LE(tilt, options.max_tilt_rad + kComposeToleranceRad);
    EXPECT_GT(tilt, previous_tilt + 1.0 * kDegToRad);
    previous_tilt = tilt;
    // A tilt only: no turn about the tool axis beyond what tilting the axis needs.
    const Eigen::Vector3d rvec = RotationVectorFromQuaternion(
        start_base_from_tool.rotation.inverse() * base_from_tool.rotation);
    EXPECT_NEAR(rvec.normalized().z(), 0.0, kComposeToleranceRad);
    z_axes.push_back(z);
  }
  // Spread over directions: the tilted axes point to every side of the start's axis (each
  // quadrant around it holds at least one), and no two are within 8 deg of each other.
  const Eigen::Vector3d x_start = start_base_from_tool.rotation * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d y_start = start_base_from_tool.rotation * Eigen::Vector3d::UnitY();
  int quadrants[4] = {0, 0, 0, 0};
  for (size_t j = 0; j < z_axes.size(); ++j) {
    const double azimuth = std::atan2(z_axes[j].dot(y_start), z_axes[j].dot(x_start));
    ++quadrants[static_cast<int>(std::floor((azimuth + M_PI) / (M_PI / 2))) % 4];
    for (size_t k = j + 1; k < z_axes.size(); ++k) {
      EXPECT_GT(std::acos(std::clamp(z_axes[j].dot(z_axes[k]), -1.0, 1.0)), 8.0 * kDegToRad)
          << poses[j].id << " " << poses[k].id;
    }
  }
  for (int q : quadrants) EXPECT_GE(q, 1);
}

TEST(Trajectory, VerificationPosesDifferFromTheCalibrationTilts) {
  const Cell cell = DefaultCell();
  const TrajectoryOptions calibration;
  const std::vector<TrajectoryPose> tilts =
      MakeTrajectoryPoses(cell.start_base_from_flange, calibration);
  const std::vector<TrajectoryPose> verification =
      MakeVerificationPoses(cell.start_base_from_flange, calibration.nominal_flange_from_tool,
                            VerificationTrajectoryOptions{});
  for (const TrajectoryPose& v : verification) {
    for (const TrajectoryPose& t : tilts) {
      if (t.kind != PoseKind::kOrientation) continue;
      EXPECT_GT(RotationDistance(v.base_from_flange, t.base_from_flange), 3.0 * kDegToRad)
          << v.id << " " << t.id;
    }
  }
  const StatusOr<std::vector<TrajectoryPose>> planned =
      PlanPoses(cell, verification, TrajectoryOptions{});
  ASSERT_TRUE(planned.ok()) << planned.status().ToString();
  for (const TrajectoryPose& pose : *planned) {
    EXPECT_LT(TranslationDistance(cell.nominal_robot.BaseFromFlange(pose.q_serial),
                                  pose.base_from_flange),
              kIkToleranceMm);
  }
}

TEST(Trajectory, DefaultPlanIsReachableAndVisible) {
  const Cell cell = DefaultCell();
  const StatusOr<std::vector<TrajectoryPose>> plan = PlanTrajectory(cell, TrajectoryOptions{});
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  ASSERT_EQ(plan->size(), 12u);
  for (const TrajectoryPose& pose : *plan) {
    SCOPED_TRACE(pose.id);
    const Rigid3 fk = cell.nominal_robot.BaseFromFlange(pose.q_serial);
    EXPECT_LT(TranslationDistance(fk, pose.base_from_flange), kIkToleranceMm);
    EXPECT_LT(RotationDistance(fk, pose.base_from_flange), kComposeToleranceRad * 10);
    EXPECT_TRUE(cell.nominal_robot.WithinLimits(pose.q_serial));
    // Same arm configuration as the start: no joint moves by more than the tilt.
    EXPECT_LT((pose.q_serial - cell.start_q_serial).cwiseAbs().maxCoeff(), 60.0 * kDegToRad);
  }
}

TEST(Trajectory, UnreachablePoseIsNamed) {
  const Cell cell = DefaultCell();
  TrajectoryOptions options;
  options.translation_step_mm = 2500.0;  // beyond the IRB 2400's 1.55 m reach
  const auto plan = PlanTrajectory(cell, options);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(plan.status().message().rfind("pose t01: ", 0), 0u) << plan.status().message();
  const bool says_why = plan.status().message().find("unreachable") != std::string::npos ||
                        plan.status().message().find("joint limits") != std::string::npos;
  EXPECT_TRUE(says_why) << plan.status().message();
}

TEST(Trajectory, PoseLeavingTheImageIsNamed) {
  const Cell cell = DefaultCell();
  TrajectoryOptions options;
  options.translation_step_mm = 80.0;  // the field of view is ~90 x 70 mm at 165 mm
  const auto plan = PlanTrajectory(cell, options);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(plan.status().message().rfind("pose t0", 0), 0u) << plan.status().message();
  EXPECT_NE(plan.status().message().find("leaves the image of the"), std::string::npos)
      << plan.status().message();
}

TEST(Trajectory, TiltThatFacesAwayIsNamed) {
  const Cell cell = DefaultCell();
  TrajectoryOptions options;
  options.tilt_rad = 55.0 * kDegToRad;  // 18 deg off-axis already: one camera sees it at > 60 deg
  const auto plan = PlanTrajectory(cell, options);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.status().message().rfind("pose o0", 0), 0u) << plan.status().message();
  EXPECT_NE(plan.status().message().find("faces away from the"), std::string::npos)
      << plan.status().message();
}

TEST(Trajectory, CheckTargetVisibleMeasuresTheFacingAngle) {
  const Cell cell = DefaultCell();
  TrajectoryOptions options;
  // At the start pose the disk is ~18.4 deg off both cameras: a 15 deg limit refuses it.
  options.max_facing_angle_rad = 15.0 * kDegToRad;
  const Status s = CheckTargetVisible(cell, "start", cell.start_base_from_flange, options);
  EXPECT_NE(s.message().find("pose start: disk faces away from the left camera by 18."),
            std::string::npos)
      << s.message();
  options.max_facing_angle_rad = 20.0 * kDegToRad;
  EXPECT_TRUE(CheckTargetVisible(cell, "start", cell.start_base_from_flange, options).ok());
}

TEST(Trajectory, SphereIsCheckedByItsSilhouette) {
  CellOptions cell_options;
  cell_options.markers[0].type = TargetType::kSphere;
  cell_options.markers[0].diameter_mm = 10.0;
  StatusOr<Cell> cell = MakeCell(cell_options);
  ASSERT_TRUE(cell.ok());
  TrajectoryOptions options;
  options.tilt_rad = 60.0 * kDegToRad;  // a sphere faces every camera: only the image bounds count
  EXPECT_TRUE(PlanTrajectory(*cell, options).ok());
  // The silhouette is 10 mm at 165 mm, ~145 px across: a margin of 600 px leaves no room.
  options.image_margin_px = 600.0;
  const Status s = CheckTargetVisible(*cell, "x", cell->start_base_from_flange, options);
  EXPECT_NE(s.message().find("leaves the image"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace tcpcal
