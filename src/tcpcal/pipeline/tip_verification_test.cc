#include "tcpcal/pipeline/tip_verification.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tcpcal/pipeline/history_record.h"
#include "tcpcal/pipeline/pipeline_test_scenes.h"
#include "tcpcal/robot/robot_error.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/sim/testing/simulate_or_die.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using testing::SimulateOrDie;

// The detector's centre scatter on the simulated images is a few hundredths of a pixel
// (docs/formats.md); the pixel samples here carry this much.
constexpr double kCentreSigmaPx = 0.03;

// A verification run on the simulated cell: the controller told `told_tcp_mm`, the true TCP the
// paper's; robot repeatability at its defaults, kinematic errors of the given sizes (0: none).
SimulatedDataset VerificationRun(std::uint64_t seed, const Eigen::Vector3d& told_tcp_mm,
                                 double kinematic_error_mm = 0.0, double kinematic_error_deg = 0.0,
                                 bool images = false) {
  SimulationOptions o;
  o.seed = seed;
  o.render_images = images;
  o.verification = VerificationTrajectoryOptions{};
  o.trajectory.nominal_flange_from_tool = Rigid3::Translation(told_tcp_mm);
  o.kinematic_errors = kinematic_error_mm > 0.0 || kinematic_error_deg > 0.0;
  o.kinematic_error_sizes.length_sigma_mm = kinematic_error_mm;
  o.kinematic_error_sizes.twist_sigma_rad = kinematic_error_deg * kDegToRad;
  o.kinematic_error_sizes.joint_zero_sigma_rad = kinematic_error_deg * kDegToRad;
  return SimulateOrDie(o);
}

// The exact projections with the detector's scatter, as pixel samples.
TipVerificationMeasurements Measured(const SimulatedDataset& ds, std::uint64_t seed) {
  std::mt19937_64 rng(seed * 7919 + 3);
  TipVerificationMeasurements m;
  m.rig = ds.cell.rig;
  m.pixels = MeasuredCentres(ds, kCentreSigmaPx, rng);
  return m;
}

PointSample Point(const std::string& id, const Eigen::Vector3d& p_in_sensor) {
  PointSample s;
  s.id = id;
  s.p_in_sensor = p_in_sensor;
  return s;
}

// The wander the simulator produced: of the true tip, from the ground truth.
TipWander TrueWander(const SimulatedDataset& ds) {
  std::vector<TipPosition> tips;
  for (const SimulatedPose& pose : ds.poses)
    tips.push_back({pose.id, pose.gt_tcp_in_sensor, std::nullopt});
  return MeasureTipWander(tips).value();
}

TEST(TipVerification, WorkPointIsTheIdWithoutItsNumber) {
  EXPECT_EQ(WorkPointOf("v03"), "v");
  EXPECT_EQ(WorkPointOf("w12"), "w");
  EXPECT_EQ(WorkPointOf("cell2_a07"), "cell2_a");
  EXPECT_EQ(WorkPointOf("17"), "");
}

TEST(TipVerification, AVerificationRunHasTheIdsOfPlanVerifyOnly) {
  EXPECT_TRUE(IsVerificationRun({"v01", "v02", "v03"}));
  EXPECT_TRUE(IsVerificationRun({"v01", "v02", "w01", "w02"}));
  // A calibration (t01.., o01..), a mixture, ids without a number, none.
  EXPECT_FALSE(IsVerificationRun({"t01", "t02", "o01"}));
  EXPECT_FALSE(IsVerificationRun({"v01", "o01"}));
  EXPECT_FALSE(IsVerificationRun({"v", "w"}));
  EXPECT_FALSE(IsVerificationRun({"vx01"}));
  EXPECT_FALSE(IsVerificationRun({}));
}

TEST(TipVerification, EachWorkPointIsMeasuredOnItsOwn) {
  // Two work points far apart, each with a tip that stays put: together they would be a huge
  // spread, apart each is zero.
  TipVerificationMeasurements m;
  for (int i = 0; i < 4; ++i) {
    m.points.push_back(Point("v0" + std::to_string(i + 1), Eigen::Vector3d(0, 0, 165)));
    m.points.push_back(Point("w0" + std::to_string(i + 1), Eigen::Vector3d(300, 0, 165 + 0.1 * i)));
  }
  const StatusOr<TipVerification> v = VerifyTip(m, {});
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  ASSERT_EQ(v->work_points.size(), 2u);
  EXPECT_EQ(v->work_points[0].work_point, "v");
  EXPECT_NEAR(v->work_points[0].wander.max_mm, 0.0, 1e-12);
  EXPECT_NEAR(v->work_points[1].wander.max_mm, 0.15, 1e-9);
  EXPECT_FALSE(v->passed);  // w's 0.15 mm beyond the default 0.1 mm
  EXPECT_NE(v->verdict.find("work point w: the tip moved 0.1500 mm"), std::string::npos)
      << v->verdict;
  EXPECT_THAT(v->notes,
              ::testing::Contains(::testing::HasSubstr("no pose measured the tool axis")));
  // The history record carries the largest deviation, in the sensor frame.
  const HistoryRecord r =
      VerificationHistoryRecord(*v, "torch", Eigen::Vector3d(0, 0, 165), {"dir", "", {}}, "T");
  EXPECT_EQ(r.command, "verify");
  EXPECT_EQ(r.status, "fail");
  EXPECT_NEAR(r.deviation_mm->norm(), 0.15, 1e-9);
  EXPECT_EQ(*r.tolerance_mm, 0.1);
}

TEST(TipVerification, TooFewPosesOrNoneAreRefusedByName) {
  TipVerificationMeasurements m;
  m.notes = {"skipped v01: no target found"};
  const Status none = VerifyTip(m, {}).status();
  EXPECT_EQ(none.code(), StatusCode::kNotFound);
  EXPECT_NE(none.message().find("skipped v01"), std::string::npos) << none.message();
  for (const char* id : {"v01", "v02", "w01", "w02", "w03"})
    m.points.push_back(Point(id, Eigen::Vector3d(0, 0, 165)));
  const Status few = VerifyTip(m, {}).status();
  EXPECT_EQ(few.code(), StatusCode::kDegenerate);
  EXPECT_NE(few.message().find("work point 'v'"), std::string::npos) << few.message();
}

TEST(TipVerification, PassesACorrectTcpOnAPerfectRobotAndFailsAHalfMillimetreError) {
  // 200 runs each: a correct TCP on a robot with repeatability only (0.02 mm, 0.002 deg) passes
  // the default 0.1 mm tolerance in at least 99 %; a TCP 0.5 mm off in a random direction fails
  // in at least 99 %.
  const int runs = 200;
  int passed_correct = 0, failed_wrong = 0;
  std::mt19937_64 directions(11);
  for (int k = 0; k < runs; ++k) {
    const SimulatedDataset good = VerificationRun(1000 + k, kPaperTcpInFlangeMm);
    const StatusOr<TipVerification> pass = VerifyTip(Measured(good, k), {});
    ASSERT_TRUE(pass.ok()) << pass.status().ToString();
    passed_correct += pass->passed ? 1 : 0;

    Eigen::Vector3d u(NormalDraw(directions), NormalDraw(directions), NormalDraw(directions));
    const SimulatedDataset off =
        VerificationRun(2000 + k, kPaperTcpInFlangeMm + 0.5 * u.normalized());
    const StatusOr<TipVerification> fail = VerifyTip(Measured(off, k), {});
    ASSERT_TRUE(fail.ok()) << fail.status().ToString();
    failed_wrong += fail->passed ? 0 : 1;
  }
  EXPECT_GE(passed_correct, 0.99 * runs);
  EXPECT_GE(failed_wrong, 0.99 * runs);
}

TEST(TipVerification, MeasuresTheWanderTheRobotProducesWithinTenPercent) {
  // A robot with kinematic errors of 0.3 mm / 0.03 deg told its true TCP: over 100 runs the
  // measured RMS wander is within 10 % of the true tip's in at least 95 %.
  const int runs = 100;
  int within = 0;
  for (int k = 0; k < runs; ++k) {
    const SimulatedDataset ds = VerificationRun(3000 + k, kPaperTcpInFlangeMm, 0.3, 0.03);
    const StatusOr<TipVerification> v = VerifyTip(Measured(ds, k), {});
    ASSERT_TRUE(v.ok()) << v.status().ToString();
    const double ratio = v->work_points.front().wander.rms_mm / TrueWander(ds).rms_mm;
    within += std::abs(ratio - 1.0) <= 0.10 ? 1 : 0;
  }
  EXPECT_GE(within, 0.95 * runs);
}

TEST(TipVerification, MeasuresTheWanderFromImages) {
  // The whole measurement on rendered images (detection, naming, the bias correction): a TCP
  // 0.5 mm off along x; the tool axis comes from the disk's normal.
  const SimulatedDataset ds =
      VerificationRun(41, kPaperTcpInFlangeMm + Eigen::Vector3d(0.5, 0, 0), 0, 0, true);
  TipVerificationMeasurements m;
  m.images = testing::MeasureSimulatedImages(ds);
  const StatusOr<TipVerification> v = VerifyTip(m, {});
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  const TipWander& w = v->work_points.front().wander;
  EXPECT_EQ(w.poses.size(), 8u);
  EXPECT_FALSE(v->passed);
  EXPECT_NEAR(w.rms_mm / TrueWander(ds).rms_mm, 1.0, 0.10);
  ASSERT_TRUE(w.along_axis_rms_mm.has_value());
  for (const TipWanderPose& p : w.poses) EXPECT_TRUE(p.along_tool_axis_mm.has_value()) << p.id;
}

}  // namespace
}  // namespace tcpcal
