#include "tcpcal/calib/tcp_deviation.h"

#include <gtest/gtest.h>

#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/sim/synthetic_scene.h"

namespace tcpcal {
namespace {

// The after-collision scenario on 3-D point samples (cheap, no images): a reference
// calibration from the paper's 12 poses, then a check from 3 of its tilts measured again.
struct Scenario {
  TcpEstimate reference;
  std::vector<PointSample> check;  // unbumped
  SyntheticScene check_scene;
};

NoiseModel Noise() {
  NoiseModel noise;
  noise.point_sigma_mm = 0.02;
  noise.robot_sigma_mm = 0.02;
  noise.robot_sigma_deg = 0.002;
  return noise;
}

Scenario MakeScenario(uint64_t seed) {
  const TcpDesign design = PaperDesign();
  SyntheticSceneOptions o;
  o.noise = Noise();
  o.seed = 2 * seed;
  const SyntheticScene reference = SimulateTcpScene(design, o, nullptr);
  o.seed = 2 * seed + 1;
  Scenario s;
  s.check_scene = SimulateTcpScene(design, o, nullptr);
  const StatusOr<TcpEstimate> e = EstimateTcpMaximumLikelihood(reference.points, Noise());
  TCPCAL_CHECK(e.ok());
  s.reference = *e;
  for (int i = 6; i < 9; ++i) s.check.push_back(s.check_scene.points[i]);  // tilts o1..o3
  return s;
}

// The check as `tcpcal check` does it: CheckTcp per pose, combined.
TcpDeviation Check(const Scenario& s, const std::vector<PointSample>& samples,
                   const TcpDeviationOptions& options) {
  std::vector<TcpCheck> checks;
  std::vector<Rigid3> poses;
  for (const PointSample& sample : samples) {
    const StatusOr<TcpCheck> c = CheckTcp(sample, s.reference, Noise());
    TCPCAL_CHECK(c.ok());
    checks.push_back(*c);
    poses.push_back(sample.base_from_flange);
  }
  return CombineTcpChecks(checks, poses, s.reference, options);
}

// The measurement of a bumped tool at the same true poses: the point moves by R0 R_i bump.
std::vector<PointSample> Bumped(const Scenario& s, const Eigen::Vector3d& bump_mm) {
  std::vector<PointSample> bumped = s.check;
  for (int i = 0; i < 3; ++i) {
    bumped[i].p_in_sensor += s.check_scene.gt_sensor_from_base.rotation *
                             (s.check_scene.gt_base_from_flange[6 + i].rotation * bump_mm);
  }
  return bumped;
}

// Acceptance: false-alarm rate <= 1 % over 200 seeded trials at the default
// tolerance (0.1 mm, significance 0.01), and 0.8 mm bumps detected. The chi-square part alone
// (tolerance 0) must stay near its nominal 1 % too, which checks the covariance.
TEST(TcpDeviation, FalseAlarmRateAndBumpDetectionOver200Trials) {
  const int trials = 200;
  int false_alarms = 0, chi2_only_alarms = 0, bumps = 0, detected = 0;
  double max_detectable_mm = 0.0, sum_m2 = 0.0;
  for (int t = 0; t < trials; ++t) {
    const Scenario s = MakeScenario(1000 + t);
    const TcpDeviation ok = Check(s, s.check, TcpDeviationOptions{});
    false_alarms += !ok.passed;
    chi2_only_alarms += ok.p_value < 0.01;
    sum_m2 += ok.mahalanobis * ok.mahalanobis;
    max_detectable_mm = std::max(max_detectable_mm, ok.detectable_mm);
    if (t % 10 == 0) {  // the bump is a 30-sigma effect: a few trials show it
      const TcpDeviation bumped =
          Check(s, Bumped(s, Eigen::Vector3d(0.8, 0.0, 0.0)), TcpDeviationOptions{});
      ++bumps;
      detected += !bumped.passed;
      EXPECT_NEAR(bumped.deviation_mm.x(), 0.8, 5 * bumped.sigma_mm.x());
    }
  }
  std::printf(
      "false alarms %d/%d (tolerance 0.1 mm), %d/%d (chi-square alone); mean chi2 %.2f (3 "
      "expected); bumps detected %d/%d; largest 95 %% detectable deviation %.4f mm\n",
      false_alarms, trials, chi2_only_alarms, trials, sum_m2 / trials, detected, bumps,
      max_detectable_mm);
  EXPECT_LE(false_alarms, trials / 100);
  // Binomial(200, 0.01): P(X >= 7) ~ 0.5 %.
  EXPECT_LE(chi2_only_alarms, 6);
  // The mean of chi2(3) over 200 trials: 3 +- 0.17 (1 sigma); a wrong covariance shows here.
  EXPECT_NEAR(sum_m2 / trials, 3.0, 0.6);
  EXPECT_EQ(detected, bumps);
  EXPECT_LT(max_detectable_mm, 0.1);  // 3 tilts resolve the default tolerance
}

TEST(TcpDeviation, SmallRealShiftPassesTheToleranceButNotTheChiSquareTest) {
  const Scenario s = MakeScenario(7);
  const std::vector<PointSample> bumped = Bumped(s, Eigen::Vector3d(0.0, 0.06, 0.0));
  TcpDeviationOptions options;
  options.tolerance_mm = 0.2;
  const TcpDeviation d = Check(s, bumped, options);
  EXPECT_TRUE(d.passed) << d.verdict;
  EXPECT_NE(d.verdict.find("within the tolerance"), std::string::npos) << d.verdict;
}

TEST(TcpDeviation, OnePoseDetectsTheBump) {
  const Scenario s = MakeScenario(11);
  const std::vector<PointSample> bumped = Bumped(s, Eigen::Vector3d(0.0, 0.0, -0.8));
  const TcpDeviation d = Check(s, {bumped[0]}, {});
  EXPECT_FALSE(d.passed) << d.verdict;
  EXPECT_NEAR(d.deviation_mm.z(), -0.8, 5 * d.sigma_mm.z());
  EXPECT_TRUE(Check(s, {s.check[0]}, {}).passed);
}

TEST(TcpDeviation, ImpreciseCheckWarnsThatItCannotResolveTheTolerance) {
  const Eigen::Matrix3d wide = Eigen::Matrix3d::Identity() * 0.1 * 0.1;
  const TcpDeviation d = CompareTcp(Eigen::Vector3d(0.15, 0, 0), wide, Eigen::Vector3d::Zero(),
                                    Eigen::Matrix3d::Zero(), {});
  EXPECT_TRUE(d.passed);
  EXPECT_NE(d.verdict.find("not the noise"), std::string::npos) << d.verdict;
  EXPECT_NE(d.warning.find("add poses"), std::string::npos) << d.warning;
}

}  // namespace
}  // namespace tcpcal
