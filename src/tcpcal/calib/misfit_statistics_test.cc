#include "tcpcal/calib/misfit_statistics.h"

#include <gtest/gtest.h>

#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

const Rigid3 kSensorFromBase(QuaternionFromRotationVector(Eigen::Vector3d(0.3, -2.0, 0.4)),
                             Eigen::Vector3d(20.0, 1700.0, 100.0));
const Eigen::Vector3d kTcpMm(0.1, 0.25, 165.5);

NoiseModel TrendNoise() {
  NoiseModel noise;
  noise.point_sigma_mm = 0.005;
  noise.robot_sigma_mm = 0.02;
  noise.robot_sigma_deg = 0.002;
  return noise;
}

// The paper's design: 6 translations of +-15 mm and 6 tilts of 25 deg about the base's axes
// through the tool tip, measured exactly, the flange displaced by m_mm_per_rad * w_i (w_i the
// tilt's rotation vector).
std::vector<PointSample> Design(const Eigen::Matrix3d& m_mm_per_rad) {
  const Rigid3 start(
      QuaternionFromRotationVector(Eigen::Vector3d(0.0, 0.8 * std::numbers::pi, 0.0)),
      Eigen::Vector3d(1040.0, 0.0, 1380.0));
  std::vector<PointSample> points;
  for (int k = 0; k < 6; ++k) {
    Eigen::Vector3d move = Eigen::Vector3d::Zero();
    move(k / 2) = k % 2 == 0 ? 15.0 : -15.0;
    PointSample p;
    p.id = "t0" + std::to_string(k + 1);
    p.kind = PoseKind::kTranslation;
    p.base_from_flange = start;
    p.base_from_flange.translation += move;
    points.push_back(p);
  }
  for (int k = 0; k < 6; ++k) {
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    w(k / 2) = (k % 2 == 0 ? 25.0 : -25.0) * kDegToRad;
    PointSample p;
    p.id = "o0" + std::to_string(k + 1);
    p.kind = PoseKind::kOrientation;
    // About the tool tip, as the paper tilts (the tip stays where the start put it).
    const Eigen::Quaterniond rotation = QuaternionFromRotationVector(w) * start.rotation;
    p.base_from_flange = Rigid3(rotation, start.translation + start.rotation * kTcpMm -
                                              rotation * kTcpMm + m_mm_per_rad * w);
    points.push_back(p);
  }
  for (PointSample& p : points) {
    // What the controller reports: the flange without the trend.
    Eigen::Vector3d w =
        RotationVectorFromQuaternion(p.base_from_flange.rotation * start.rotation.conjugate());
    p.p_in_sensor = kSensorFromBase * (p.base_from_flange * kTcpMm);
    p.base_from_flange.translation -= m_mm_per_rad * w;
  }
  return points;
}

TEST(RotationTrend, NothingOnExactDataAndAtMostNineDof) {
  // M has 9 entries; its skew part turns R_i Pe with the rotation as the TCP does and is absorbed
  // to first order (in the simulated paper design the rank is 6; here, with tilts about three
  // axes, the second order of the 25 deg tilts keeps all 9).
  for (const bool known_cell : {false, true}) {
    const RotationTrendScore s = ScoreRotationTrend(
        Design(Eigen::Matrix3d::Zero()), {kSensorFromBase, kTcpMm}, known_cell, TrendNoise());
    EXPECT_GE(s.dof, 6);
    EXPECT_LE(s.dof, 9);
    EXPECT_NEAR(s.chi2, 0.0, 1e-6);
    EXPECT_NEAR(s.p_value, 1.0, 1e-9);
  }
}

TEST(RotationTrend, APlantedTrendIsFoundAndASkewOneIsMostlyAbsorbed) {
  // 0.1 mm per radian of tilt along the tilt's own axis (symmetric M): at 25 deg 0.044 mm, two
  // robot sigmas, on six poses; beyond the test's 0.5 %. The statistic is evaluated at the true
  // parameters here, so the fit's absorption is the projection P alone.
  const RotationTrendScore planted = ScoreRotationTrend(
      Design(0.1 * Eigen::Matrix3d::Identity()), {kSensorFromBase, kTcpMm}, false, TrendNoise());
  EXPECT_LT(planted.p_value, 5e-3) << planted.chi2;
  // A skew M of the same size is a TCP offset to first order: little is left to see.
  const RotationTrendScore skew =
      ScoreRotationTrend(Design(0.1 * Hat(Eigen::Vector3d(0.0, 0.0, 1.0))),
                         {kSensorFromBase, kTcpMm}, false, TrendNoise());
  EXPECT_LT(skew.chi2, 0.1 * planted.chi2);
}

TEST(RotationTrend, ItsShareIsNearOneForAPlantedTrendAndSmallForAnErrorOfTheTranslations) {
  // The planted trend is the whole misfit, far beyond what a misfit without structure puts
  // there. Points of the pure translations 0.1 mm off in alternate directions (a measurement
  // error, not the robot's) do not turn with the pose: little of that misfit is in the trend.
  const RotationTrendScore planted = ScoreRotationTrend(
      Design(0.1 * Eigen::Matrix3d::Identity()), {kSensorFromBase, kTcpMm}, false, TrendNoise());
  EXPECT_GT(planted.Share(), 0.99);
  EXPECT_LE(planted.chi2, planted.residual_chi2 * (1.0 + 1e-12));
  EXPECT_EQ(planted.residual_dof, 36 - 9);
  EXPECT_LT(planted.ShareProbability(), 1e-6);
  std::vector<PointSample> bumped = Design(Eigen::Matrix3d::Zero());
  for (int k = 0; k < 6; ++k) bumped[k].p_in_sensor.x() += k % 2 == 0 ? 0.1 : -0.1;
  const RotationTrendScore bump =
      ScoreRotationTrend(bumped, {kSensorFromBase, kTcpMm}, false, TrendNoise());
  EXPECT_GT(bump.residual_chi2, 10.0);
  EXPECT_LT(bump.Share(), 0.1) << bump.chi2 << " of " << bump.residual_chi2;
  EXPECT_GT(bump.ShareProbability(), 0.1);
  // Exact data: no misfit, no share.
  const RotationTrendScore exact = ScoreRotationTrend(
      Design(Eigen::Matrix3d::Zero()), {kSensorFromBase, kTcpMm}, false, TrendNoise());
  EXPECT_NEAR(exact.Share(), 0.0, 1e-6);
}

TEST(RotationTrend, PureTranslationsHaveNoTest) {
  std::vector<PointSample> translations = Design(Eigen::Matrix3d::Zero());
  translations.resize(6);
  EXPECT_EQ(ScoreRotationTrend(translations, {kSensorFromBase, kTcpMm}, false, TrendNoise()).dof,
            0);
}

TEST(MisfitTest, EitherStatisticFailsTheTestAtHalfTheSignificance) {
  const std::vector<PointSample> exact = Design(Eigen::Matrix3d::Zero());
  const CellAndTcp at{kSensorFromBase, kTcpMm};
  // Exact points leave no trend, so the total decides at 0.5 %: chi-square(27) exceeds 60 with
  // probability 3e-4 and 45 with 0.016.
  EXPECT_TRUE(TestMisfit(60.0, 27, exact, at, false, TrendNoise()).failed);
  EXPECT_FALSE(TestMisfit(45.0, 27, exact, at, false, TrendNoise()).failed);
  EXPECT_TRUE(TestMisfit(5.0, 27, exact, at, false, TrendNoise()).too_small);
  const MisfitTest trend =
      TestMisfit(27.0, 27, Design(0.1 * Eigen::Matrix3d::Identity()), at, false, TrendNoise());
  EXPECT_TRUE(trend.failed);
  EXPECT_GT(trend.p_value, 0.1);
}

// The outcome of a failed test: the factor, the covariance scaled by chi2/dof, and the warning
// with the causes; without inflation the warning says the sigmas are too small instead.
TEST(MisfitOutcome, AFailedTestGivesTheFactorTheScaleAndTheCauses) {
  const std::vector<PointSample> exact = Design(Eigen::Matrix3d::Zero());
  const CellAndTcp at{kSensorFromBase, kTcpMm};
  const MisfitTest failed = TestMisfit(108.0, 27, exact, at, false, TrendNoise());
  ASSERT_TRUE(failed.failed);
  const MisfitOutcome inflated = OutcomeOfMisfitTest(failed, std::nullopt, {}, true);
  EXPECT_DOUBLE_EQ(inflated.misfit_factor, 2.0);
  EXPECT_DOUBLE_EQ(inflated.covariance_scale, 4.0);
  EXPECT_EQ(inflated.warning.rfind(kResidualsExceedNoiseModel, 0), 0u) << inflated.warning;
  EXPECT_NE(inflated.warning.find("kinematic model is off"), std::string::npos);
  EXPECT_NE(inflated.warning.find("inflated by that factor"), std::string::npos);
  const MisfitOutcome kept = OutcomeOfMisfitTest(failed, std::nullopt, {}, false);
  EXPECT_DOUBLE_EQ(kept.covariance_scale, 1.0);
  EXPECT_NE(kept.warning.find("likely too small"), std::string::npos);

  const MisfitOutcome passed =
      OutcomeOfMisfitTest(TestMisfit(27.0, 27, exact, at, false, TrendNoise()), {}, {}, true);
  EXPECT_EQ(passed.misfit_factor, 0.0);
  EXPECT_EQ(passed.covariance_scale, 1.0);
  EXPECT_TRUE(passed.warning.empty());
  const MisfitOutcome small =
      OutcomeOfMisfitTest(TestMisfit(5.0, 27, exact, at, false, TrendNoise()), {}, {}, true);
  EXPECT_EQ(small.misfit_factor, 0.0);
  EXPECT_NE(small.warning.find("pessimistic"), std::string::npos);
}

// When only the rejected tilts carry the trend, the warning names them and both causes.
TEST(MisfitOutcome, ATrendOnlyInTheRejectedTiltsNamesThemAndBothCauses) {
  const std::vector<PointSample> exact = Design(Eigen::Matrix3d::Zero());
  const CellAndTcp at{kSensorFromBase, kTcpMm};
  const MisfitTest passed = TestMisfit(30.0, 27, exact, at, false, TrendNoise());
  ASSERT_FALSE(passed.failed);
  RotationTrendScore with_rejected;
  with_rejected.chi2 = 40.0;
  with_rejected.dof = 6;
  with_rejected.p_value = 1e-6;
  const MisfitOutcome o = OutcomeOfMisfitTest(passed, with_rejected, {"o03"}, true);
  EXPECT_GE(o.misfit_factor, 1.0);
  EXPECT_NEAR(o.covariance_scale, 30.0 / 27.0, 1e-12);
  EXPECT_NE(o.warning.find("rejected as outliers (o03)"), std::string::npos) << o.warning;
  EXPECT_NE(o.warning.find("or those poses are bad"), std::string::npos);
}

// The first solve's check: a trend the whole design carries is systematic; one that a single
// pose makes is that pose's.
TEST(SystematicTrend, SurvivesLeavingOutTheWorstPosesOnlyWhenEveryTiltCarriesIt) {
  const CellAndTcp at{kSensorFromBase, kTcpMm};
  const std::vector<PointSample> trend = Design(0.1 * Eigen::Matrix3d::Identity());
  std::vector<std::string> ids;
  for (const PointSample& p : trend) ids.push_back(p.id);
  const std::vector<bool> all(trend.size(), true);
  const auto equal_chi2 = [](int) { return 1.0; };
  const std::string systematic =
      DescribeSystematicTrend(trend, ids, all, equal_chi2, at, false, TrendNoise(), {});
  EXPECT_NE(systematic.find("grow with the pose's rotation"), std::string::npos) << systematic;

  // One tilt 0.3 mm off (an outlier), the rest exact: its trend goes with it.
  std::vector<PointSample> one_bad = Design(Eigen::Matrix3d::Zero());
  const int bad = static_cast<int>(one_bad.size()) - 1;
  one_bad[bad].p_in_sensor += Eigen::Vector3d(0.3, -0.2, 0.1);
  ASSERT_LT(ScoreRotationTrend(one_bad, at, false, TrendNoise()).p_value, 0.005);
  const auto bad_worst = [&](int i) { return i == bad ? 100.0 : 1.0; };
  EXPECT_EQ(DescribeSystematicTrend(one_bad, ids, all, bad_worst, at, false, TrendNoise(), {}), "");
  EXPECT_EQ(DescribeSystematicTrend(Design(Eigen::Matrix3d::Zero()), ids, all, equal_chi2, at,
                                    false, TrendNoise(), {}),
            "");
}

}  // namespace
}  // namespace tcpcal
