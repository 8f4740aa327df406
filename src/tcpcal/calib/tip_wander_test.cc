#include "tcpcal/calib/tip_wander.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace tcpcal {
namespace {

// Sums of a few numbers of order 1: exact to rounding.
constexpr double kExactMm = 1e-12;

// Four tips at the corners of a square of side 2 about (10, 20, 30), and the axis of each
// along x or z.
std::vector<TipPosition> Square() {
  const Eigen::Vector3d c(10, 20, 30);
  return {{"v01", c + Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(1, 0, 0)},
          {"v02", c + Eigen::Vector3d(-1, 1, 0), Eigen::Vector3d(0, 0, 2)},
          {"v03", c + Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(-1, 0, 0)},
          {"v04", c + Eigen::Vector3d(1, -1, 0), std::nullopt}};
}

TEST(TipWander, SpreadAboutTheMeanPerPoseAndAlongTheAxis) {
  const StatusOr<TipWander> w = MeasureTipWander(Square(), {.tolerance_mm = 2.0});
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  EXPECT_LT((w->mean_in_sensor_mm - Eigen::Vector3d(10, 20, 30)).norm(), kExactMm);
  ASSERT_EQ(w->poses.size(), 4u);
  EXPECT_NEAR(w->rms_mm, std::sqrt(2.0), kExactMm);
  EXPECT_NEAR(w->max_mm, std::sqrt(2.0), kExactMm);
  EXPECT_LT((w->poses[1].deviation_in_sensor_mm - Eigen::Vector3d(-1, 1, 0)).norm(), kExactMm);
  // Along x for v01 (+1) and v03 (-x . (-1, -1, 0) = +1), along z for v02 (0; the axis is
  // normalised), none for v04.
  EXPECT_NEAR(*w->poses[0].along_tool_axis_mm, 1.0, kExactMm);
  EXPECT_NEAR(*w->poses[1].along_tool_axis_mm, 0.0, kExactMm);
  EXPECT_NEAR(*w->poses[2].along_tool_axis_mm, 1.0, kExactMm);
  EXPECT_FALSE(w->poses[3].along_tool_axis_mm.has_value());
  EXPECT_NEAR(*w->along_axis_rms_mm, std::sqrt(2.0 / 3.0), kExactMm);
  EXPECT_NEAR(*w->along_axis_max_mm, 1.0, kExactMm);
  EXPECT_TRUE(w->passed);
  EXPECT_NE(w->verdict.find("within the tolerance 2.0000 mm"), std::string::npos) << w->verdict;
}

TEST(TipWander, FailsWhenOnePoseLeavesTheTolerance) {
  std::vector<TipPosition> tips = Square();
  tips[2].p_in_sensor += Eigen::Vector3d(0, 0, 3);  // mean moves 0.75 mm in z
  const StatusOr<TipWander> w = MeasureTipWander(tips, {.tolerance_mm = 2.0});
  ASSERT_TRUE(w.ok());
  EXPECT_FALSE(w->passed);
  EXPECT_EQ(w->max_pose, "v03");
  EXPECT_NEAR(w->max_mm, std::sqrt(2.0 + 2.25 * 2.25), kExactMm);
  EXPECT_NE(w->verdict.find("at pose v03"), std::string::npos) << w->verdict;
  EXPECT_NE(w->verdict.find("beyond the tolerance"), std::string::npos) << w->verdict;
  // At exactly the largest deviation it passes: the rule is max <= tolerance.
  EXPECT_TRUE(MeasureTipWander(tips, {.tolerance_mm = w->max_mm})->passed);
}

TEST(TipWander, RefusesTooFewPosesAndNonFiniteInput) {
  std::vector<TipPosition> tips = Square();
  tips.resize(2);
  EXPECT_EQ(MeasureTipWander(tips).status().code(), StatusCode::kDegenerate);
  tips = Square();
  tips[1].p_in_sensor.x() = std::nan("");
  const Status s = MeasureTipWander(tips).status();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("v02"), std::string::npos) << s.message();
}

TEST(TipWander, RmsOfIsotropicScatterMatchesItsExpectation) {
  // Independent N(0, s^2 I3) tips: E |d_i|^2 = 3 s^2 (n - 1) / n about the mean. Over 2000 sets
  // of 8 the mean of rms^2 is within 3 % of it (its standard error is ~0.6 %).
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0.0, 0.02);
  double sum = 0.0;
  const int sets = 2000, n = 8;
  for (int k = 0; k < sets; ++k) {
    std::vector<TipPosition> tips;
    for (int i = 0; i < n; ++i)
      tips.push_back({"v" + std::to_string(i),
                      Eigen::Vector3d(normal(rng), normal(rng), normal(rng)), std::nullopt});
    const double rms = MeasureTipWander(tips)->rms_mm;
    sum += rms * rms;
  }
  const double expected = 3 * 0.02 * 0.02 * (n - 1) / n;
  EXPECT_NEAR(sum / sets / expected, 1.0, 0.03);
}

TEST(TipWander, PredictedWanderIsTheFitResidualRms) {
  PointSample a, b;
  a.p_in_sensor = Eigen::Vector3d(1, 0, 0);  // both flanges at the identity: predicted = tcp
  b.p_in_sensor = Eigen::Vector3d(0, 0, 3);
  EXPECT_NEAR(PredictTipWanderMm({a, b}, Rigid3(), Eigen::Vector3d::Zero()), std::sqrt(5.0), 1e-12);
}

}  // namespace
}  // namespace tcpcal
