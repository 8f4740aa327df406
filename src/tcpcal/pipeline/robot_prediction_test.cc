#include "tcpcal/pipeline/robot_prediction.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "tcpcal/camera/testing/paper_rig.h"
#include "tcpcal/dataset/dataset_writer.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/pipeline/dataset_calibration.h"
#include "tcpcal/sim/cell.h"
#include "tcpcal/sim/testing/simulate_or_die.h"
#include "tcpcal/tool/tool_target.h"
#include "tcpcal/util/testing/fresh_dir.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using testing::FreshTestDir;
using testing::PaperRig;
using testing::SimulateOrDie;

double Mahalanobis2(const Eigen::Vector2d& e, const Eigen::Matrix2d& covariance) {
  return e.dot(covariance.inverse() * e);
}

// The simulated cell's sensor and start pose, with the paper's TCP.
struct StartPose {
  Rigid3 sensor_from_base;
  Rigid3 base_from_flange;
  Eigen::Vector3d tcp_in_flange;
};

StartPose PaperStartPose() {
  const StatusOr<Cell> cell = MakeCell(CellOptions{});
  EXPECT_TRUE(cell.ok()) << cell.status().ToString();
  return {cell->gt_sensor_from_base, cell->start_base_from_flange,
          cell->gt_flange_from_tool.translation};
}

TEST(PredictTcpTargetTest, ExactEstimateWithoutNoisePredictsTheTrueProjections) {
  const StartPose s = PaperStartPose();
  TcpEstimate estimate;
  estimate.tcp_in_flange = s.tcp_in_flange;
  estimate.sensor_from_base = s.sensor_from_base;
  const TargetPrediction p =
      PredictTcpTarget(PaperRig(), estimate, s.base_from_flange, NoiseModel{}, "tcp", 0.5);
  const Eigen::Vector3d in_sensor = s.sensor_from_base * (s.base_from_flange * s.tcp_in_flange);
  ASSERT_TRUE(p.left && p.right);
  EXPECT_EQ(p.target_id, "tcp");
  EXPECT_LT((p.left->center_px - *PaperRig().left.Project(in_sensor)).norm(), 1e-9);
  EXPECT_LT((p.right->center_px - *PaperRig().right.Project(PaperRig().right_from_left * in_sensor))
                .norm(),
            1e-9);
  // Only the floor is left: 0.5 px per axis.
  EXPECT_NEAR(p.left->covariance_px2(0, 0), 0.25, 1e-12);
  EXPECT_NEAR(p.left->covariance_px2(0, 1), 0.0, 1e-12);
}

// Monte-Carlo: the true TCP drawn from the estimate's covariance and the flange pose from the
// robot's repeatability; the true images' Mahalanobis distances from the prediction are then
// chi-square(2), mean 2, when the floor is negligible.
TEST(PredictTcpTargetTest, CovarianceMatchesTheScatterOfTheTrueImages) {
  const StartPose s = PaperStartPose();
  TcpEstimate estimate;
  estimate.tcp_in_flange = s.tcp_in_flange;
  estimate.sensor_from_base = s.sensor_from_base;
  const Eigen::Vector3d sigma_tcp_mm(0.3, 0.1, 0.6);
  estimate.tcp_covariance_mm2 = sigma_tcp_mm.cwiseAbs2().asDiagonal();
  NoiseModel noise;
  noise.robot_sigma_mm = 0.2;
  noise.robot_sigma_deg = 0.05;
  const TargetPrediction p =
      PredictTcpTarget(PaperRig(), estimate, s.base_from_flange, noise, "tcp", 1e-6);
  ASSERT_TRUE(p.left && p.right);

  std::mt19937_64 rng(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const auto draw = [&](double sigma) -> Eigen::Vector3d {
    return Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)) * sigma;
  };
  constexpr int kTrials = 4000;
  double sum_left = 0.0;
  double sum_right = 0.0;
  for (int k = 0; k < kTrials; ++k) {
    const Eigen::Vector3d tcp = s.tcp_in_flange + sigma_tcp_mm.cwiseProduct(draw(1.0));
    // The robot's noise as NoiseModel defines it: R_true = Exp(d_rot) R, T_true = T + d_t.
    const Rigid3 flange(QuaternionFromRotationVector(draw(noise.robot_sigma_deg * kDegToRad)) *
                            s.base_from_flange.rotation,
                        s.base_from_flange.translation + draw(noise.robot_sigma_mm));
    const Eigen::Vector3d in_sensor = s.sensor_from_base * (flange * tcp);
    sum_left += Mahalanobis2(*PaperRig().left.Project(in_sensor) - p.left->center_px,
                             p.left->covariance_px2);
    sum_right += Mahalanobis2(
        *PaperRig().right.Project(PaperRig().right_from_left * in_sensor) - p.right->center_px,
        p.right->covariance_px2);
  }
  // chi-square(2) has variance 4: the mean of 4000 has sigma 0.032; 0.15 is > 4 sigma.
  EXPECT_NEAR(sum_left / kTrials, 2.0, 0.15);
  EXPECT_NEAR(sum_right / kTrials, 2.0, 0.15);
}

// A target off the TCP is placed by the tool frame: exact frame, exact projections; the
// frame's rotation uncertainty widens the prediction by its lever arm.
TEST(PredictToolTargetTest, ExactFramePredictsTheTrueProjectionsAndRotationWidensIt) {
  const StartPose s = PaperStartPose();
  const std::vector<ToolTarget> targets = ThreeDiskToolTargets();
  ToolFrameEstimate frame;
  frame.flange_from_tool =
      Rigid3::FromRotationVector(Eigen::Vector3d(0.0, 0.0, 0.4), s.tcp_in_flange);
  frame.sensor_from_base = s.sensor_from_base;
  TcpEstimate tcp;
  tcp.tcp_in_flange = s.tcp_in_flange;
  tcp.sensor_from_base = s.sensor_from_base;
  const std::vector<TargetPrediction> p =
      PredictTargets(PaperRig(), tcp, frame, targets, s.base_from_flange, NoiseModel{}, 0.5);
  ASSERT_EQ(p.size(), targets.size());
  for (size_t k = 0; k < targets.size(); ++k) {
    SCOPED_TRACE(targets[k].id);
    EXPECT_EQ(p[k].target_id, targets[k].id);
    const Eigen::Vector3d in_sensor =
        s.sensor_from_base * (s.base_from_flange * (frame.flange_from_tool * targets[k].p_in_tool));
    ASSERT_TRUE(p[k].left);
    EXPECT_LT((p[k].left->center_px - *PaperRig().left.Project(in_sensor)).norm(), 1e-9);
  }
  // Without a frame, the TCP target alone.
  EXPECT_EQ(
      PredictTargets(PaperRig(), tcp, std::nullopt, targets, s.base_from_flange, NoiseModel{}, 0.5)
          .size(),
      1u);
  // 1 deg of rotation sigma about every axis: a target 20 mm off the TCP moves ~0.35 mm, some
  // pixels at the paper's scale; the TCP target itself does not.
  const double sigma_rad = 1.0 * kDegToRad;
  frame.flange_from_tool_covariance.topLeftCorner<3, 3>() =
      sigma_rad * sigma_rad * Eigen::Matrix3d::Identity();
  const TargetPrediction wide =
      PredictToolTarget(PaperRig(), frame, targets[1], s.base_from_flange, NoiseModel{}, 0.5);
  const TargetPrediction at_tcp =
      PredictToolTarget(PaperRig(), frame, targets[0], s.base_from_flange, NoiseModel{}, 0.5);
  EXPECT_GT(wide.left->covariance_px2.trace(), 2.0 * 0.25 + 1.0);
  ASSERT_EQ(targets[0].p_in_tool, Eigen::Vector3d::Zero());
  EXPECT_NEAR(at_tcp.left->covariance_px2.trace(), 2.0 * 0.25, 1e-9);
}

TEST(RobotPredictionOptionsTest, DefaultsAreValid) {
  RobotPredictionOptions options;
  options.Check();
  EXPECT_TRUE(options.enabled);
  EXPECT_GT(options.min_sigma_px, 0.0);
}

// The worst distance of a used TCP-target centre from the exact projection of the true centre,
// over both cameras and every used pose.
double WorstUsedCentreErrorPx(const ImageDataset& ds, const SimulatedDataset& sim) {
  double worst = 0.0;
  for (const DatasetPose& pose : ds.poses) {
    if (!pose.used()) continue;
    for (const SimulatedPose& truth : sim.poses) {
      if (truth.id != pose.pose.id) continue;
      worst = std::max(worst, (pose.left.center_px - truth.gt_uv_left).norm());
      worst = std::max(worst, (pose.right.center_px - truth.gt_uv_right).norm());
    }
  }
  return worst;
}

// The same over every target of every pose: the worst used centre's distance from its own
// target's true projection.
double WorstUsedTargetErrorPx(const ImageDataset& ds, const SimulatedDataset& sim) {
  double worst = 0.0;
  for (const DatasetPose& pose : ds.poses) {
    for (const SimulatedPose& truth : sim.poses) {
      if (truth.id != pose.pose.id) continue;
      for (size_t k = 0; k < pose.targets.size() && k < truth.gt_targets.size(); ++k) {
        const TargetDetection& t = pose.targets[k];
        if (!t.used()) continue;
        worst = std::max(worst, (t.left.center_px - truth.gt_targets[k].gt_uv_left).norm());
        worst = std::max(worst, (t.right.center_px - truth.gt_targets[k].gt_uv_right).norm());
      }
    }
  }
  return worst;
}

// A cluttered cell of the given seed written to a fresh folder, and the calibration options of
// bench/cluttered_scenes (its robot noise).
struct ClutteredCell {
  SimulatedDataset sim;
  std::filesystem::path dir;
  DatasetCalibrationOptions options;
};

ClutteredCell WriteClutteredCell(uint64_t seed, double occlusion_fraction, const char* name,
                                 std::vector<ToolTarget> markers = {ToolTarget{}}) {
  SimulationOptions o;
  o.seed = seed;
  o.scene.kind = SceneKind::kCluttered;
  o.scene.occlusion_fraction = occlusion_fraction;
  o.cell.markers = std::move(markers);
  ClutteredCell cell{SimulateOrDie(o), FreshTestDir(name), {}};
  WriteDataset(cell.sim, cell.dir);
  cell.options.noise.robot_sigma_mm = 0.02;
  cell.options.noise.robot_sigma_deg = 0.002;
  return cell;
}

// Seed 36 of the cluttered cell (bench/cluttered_scenes found it): at o04 the target is hidden
// and a bolt head of the same size and facing passes every image check. Without the robot the
// bolt head is used; with it the pick is refused, and no used centre is off the target.
TEST(ApplyRobotPredictionTest, ATwinPickedWhileTheTargetIsHiddenIsRefused) {
  ClutteredCell cell = WriteClutteredCell(36, 0.1, "robot_prediction_twin");
  const SimulatedDataset& sim = cell.sim;
  const std::filesystem::path& dir = cell.dir;
  DatasetCalibrationOptions& options = cell.options;

  options.robot_prediction.enabled = false;
  const StatusOr<DatasetCalibration> without = CalibrateDataset(dir, options);
  ASSERT_TRUE(without.ok()) << without.status().ToString();
  EXPECT_GT(WorstUsedCentreErrorPx(without->dataset, sim), 50.0)
      << "the scene no longer has the twin this test is about";
  EXPECT_FALSE(without->robot_prediction.ran);

  options.robot_prediction.enabled = true;
  const StatusOr<DatasetCalibration> with = CalibrateDataset(dir, options);
  ASSERT_TRUE(with.ok()) << with.status().ToString();
  EXPECT_TRUE(with->robot_prediction.ran) << with->robot_prediction.why_not;
  EXPECT_THAT(with->robot_prediction.contradicted, ::testing::Contains("o04"));
  EXPECT_LT(WorstUsedCentreErrorPx(with->dataset, sim), 1.0);
  bool noted = false;
  for (const std::string& n : with->dataset.notes)
    noted = noted || n.rfind("robot prediction", 0) == 0;
  EXPECT_TRUE(noted);
  const Eigen::Vector3d error =
      with->Result().tcp_in_flange - sim.cell.gt_flange_from_tool.translation;
  EXPECT_LT(error.norm(), 0.2) << error.transpose();
  std::filesystem::remove_all(dir);
}

// Seed 16 of the cluttered cell (bench/cluttered_scenes): a round part on the tool of the
// target's size and facing makes 8 of the 12 poses ambiguous; the 4 left are too few for a
// first solve. The robot's consistency across poses tells the target from the twin at every
// one of them, so all 12 are used and none is off the target.
TEST(ApplyRobotPredictionTest, TwinsAtMostPosesAreResolvedByTheRobotsConsistency) {
  ClutteredCell cell = WriteClutteredCell(16, 0.0, "robot_prediction_consistency");
  const SimulatedDataset& sim = cell.sim;
  const std::filesystem::path& dir = cell.dir;
  DatasetCalibrationOptions& options = cell.options;

  options.robot_prediction.resolve_by_consistency = false;
  const StatusOr<DatasetCalibration> without = CalibrateDataset(dir, options);
  ASSERT_FALSE(without.ok()) << "the scene no longer has the twins this test is about";
  EXPECT_EQ(without.status().code(), StatusCode::kDegenerate) << without.status().ToString();

  options.robot_prediction.resolve_by_consistency = true;
  const StatusOr<DatasetCalibration> with = CalibrateDataset(dir, options);
  ASSERT_TRUE(with.ok()) << with.status().ToString();
  const RobotPredictionSummary& summary = with->robot_prediction;
  EXPECT_TRUE(summary.consistency_ran);
  // Most poses are ambiguous (8 or 9 of 12, as the detector's candidates go) and all resolved.
  EXPECT_GE(summary.resolved.size(), 8u) << summary.consistency_note;
  EXPECT_TRUE(summary.consistency_note.empty()) << summary.consistency_note;
  EXPECT_EQ(with->dataset.Samples().size(), 12u);
  EXPECT_LT(WorstUsedCentreErrorPx(with->dataset, sim), 1.0);
  // A resolved pose was measured again at its consistent pair: chosen by that prediction.
  for (const DatasetPose& pose : with->dataset.poses) {
    if (std::find(summary.resolved.begin(), summary.resolved.end(), pose.pose.id) ==
        summary.resolved.end())
      continue;
    EXPECT_EQ(pose.targets.front().evidence, IdentificationEvidence::kPrediction) << pose.pose.id;
  }
  bool noted = false;
  for (const std::string& n : with->dataset.notes)
    noted = noted || n.rfind("robot consistency: " + std::to_string(summary.resolved.size()) +
                                 " ambiguous poses, " + std::to_string(summary.resolved.size()) +
                                 " resolved",
                             0) == 0;
  EXPECT_TRUE(noted);
  const Eigen::Vector3d error =
      with->Result().tcp_in_flange - sim.cell.gt_flange_from_tool.translation;
  EXPECT_LT(error.norm(), 0.2) << error.transpose();
  std::filesystem::remove_all(dir);
}

// Seed 28 of the cluttered three-disk cell (bench/cluttered_scenes): at half the poses the TCP
// disk has one pair that passes every check, but two distractors match a and b, lying as far
// apart as a and b do, so the assignment naming a and b tied with the one naming the tip and
// its neighbour, and the tip was left ambiguous even after the robot's consistency predicted it
// there. An assignment naming the predicted target now wins; every pose is used, on target.
TEST(ApplyRobotPredictionTest, APredictedTcpTargetIsNotOutvotedByTwoDistractors) {
  ClutteredCell cell =
      WriteClutteredCell(28, 0.0, "robot_prediction_three_disks", ThreeDiskToolTargets());
  const StatusOr<DatasetCalibration> c = CalibrateDataset(cell.dir, cell.options);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->dataset.Samples().size(), 12u);
  EXPECT_GE(c->robot_prediction.resolved.size(), 1u);
  EXPECT_LT(WorstUsedCentreErrorPx(c->dataset, cell.sim), 1.0);
  const Eigen::Vector3d error =
      c->Result().tcp_in_flange - cell.sim.cell.gt_flange_from_tool.translation;
  EXPECT_LT(error.norm(), 0.2) << error.transpose();
  std::filesystem::remove_all(cell.dir);
}

// Seed 16 of the cluttered three-disk cell (bench/cluttered_scenes): a round part on the tool,
// 21.7 mm from the tip where the 8 mm target b is 20 mm from it, passes every check of the poses
// where b is hidden, and was picked as b at 4 of the 6 poses that named b: the first tool-frame
// solve did not converge, so no target but the tip was predicted and the wrong picks stayed.
// The sightings' consensus leaves them out (the part is 38 mm from a, b 20 mm), the frame
// predicts b, and every used centre of every target is on its target.
TEST(ApplyRobotPredictionTest, ALookAlikeOnTheToolPickedAsASecondTargetIsLeftOut) {
  ClutteredCell cell =
      WriteClutteredCell(16, 0.0, "robot_prediction_look_alike", ThreeDiskToolTargets());
  const StatusOr<DatasetCalibration> c = CalibrateDataset(cell.dir, cell.options);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  const RobotPredictionSummary& summary = c->robot_prediction;
  EXPECT_TRUE(summary.tool_frame_note.empty()) << summary.tool_frame_note;
  EXPECT_GE(summary.contradicted.size(), 3u);
  EXPECT_LT(WorstUsedTargetErrorPx(c->dataset, cell.sim), 1.0);
  ASSERT_TRUE(c->tool_frame.has_value());
  ASSERT_TRUE(c->tool_frame->ok()) << c->tool_frame->status().ToString();
  const double angle_deg =
      ToolAxisAngleDeg((*c->tool_frame)->flange_from_tool, cell.sim.cell.gt_flange_from_tool);
  EXPECT_LT(angle_deg, 0.3);
  std::filesystem::remove_all(cell.dir);
}

}  // namespace
}  // namespace tcpcal
