#include "tcpcal/calib/robust_start.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tcpcal/calib/linear_method.h"
#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/calib/paper_method.h"
#include "tcpcal/calib/recalibration.h"
#include "tcpcal/camera/testing/paper_rig.h"
#include "tcpcal/sim/synthetic_scene.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using testing::PaperRig;

NoiseModel StartNoise() {
  NoiseModel noise;
  noise.sigma_px = 0.05;
  noise.robot_sigma_mm = 0.02;
  noise.robot_sigma_deg = 0.002;
  return noise;
}

SyntheticScene PixelScene(uint64_t seed) {
  SyntheticSceneOptions o;
  o.noise = StartNoise();
  o.seed = seed;
  return SimulateTcpScene(PaperDesign(), o, &PaperRig());
}

// A typo in a pose row's x, another in z, a wrong angle: the kinds of gross error the pose file
// of a hand-jogged calibration holds.
void Corrupt(std::vector<PixelSample>* pixels) {
  (*pixels)[2].base_from_flange.translation.x() += 200.0;
  (*pixels)[7].base_from_flange.translation.z() += 500.0;
  (*pixels)[10].base_from_flange =
      Rigid3::FromRotationVector(Eigen::Vector3d(30.0 * kDegToRad, 0.0, 0.0),
                                 Eigen::Vector3d::Zero()) *
      (*pixels)[10].base_from_flange;
}

TEST(RobustStartTest, GrossOutliersAreNamedAndTheMlResultIsTheCleanOne) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    const SyntheticScene scene = PixelScene(seed);
    std::vector<PixelSample> bad = scene.pixels;
    Corrupt(&bad);
    // The clean result on the same 9 good poses is the reference.
    std::vector<PixelSample> good;
    for (int i : {0, 1, 3, 4, 5, 6, 8, 9, 11}) good.push_back(scene.pixels[i]);
    const StatusOr<TcpEstimate> clean =
        EstimateTcpMaximumLikelihood(PaperRig(), good, StartNoise());
    ASSERT_TRUE(clean.ok()) << clean.status().ToString();

    const StatusOr<TcpEstimate> ml = EstimateTcpMaximumLikelihood(PaperRig(), bad, StartNoise());
    ASSERT_TRUE(ml.ok()) << ml.status().ToString();
    EXPECT_THAT(ml->rejected_poses,
                ::testing::UnorderedElementsAre(bad[2].id, bad[7].id, bad[10].id));
    int named = 0;
    for (const std::string& w : ml->warnings) named += w.find("gross outlier") != w.npos;
    EXPECT_EQ(named, 3);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(ml->tcp_in_flange(k), clean->tcp_in_flange(k),
                  1e-6 + 0.01 * clean->tcp_sigma_mm(k))
          << "axis " << k;
    }
  }
}

TEST(RobustStartTest, CleanDataLosesAGoodPoseInFewerThanOnePercentOfRuns) {
  // 200 clean scenes of 9 to 12 poses (the fewer, the harder to tell an outlier from a pose that
  // holds the design together): the start excludes nothing in >= 99 % of them.
  int runs_with_exclusions = 0;
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    const SyntheticScene scene = PixelScene(1000 + seed);
    std::vector<PointSample> points = scene.points;
    points.resize(9 + seed % 4);
    std::vector<std::string> ids;
    for (const PointSample& p : points) ids.push_back(p.id);
    const RobustStart start = FindRobustStart(ids, points, StartNoise(), {});
    ASSERT_TRUE(start.ran) << start.why_not;
    runs_with_exclusions += start.excluded_ids.empty() ? 0 : 1;
  }
  EXPECT_LE(runs_with_exclusions, 2);
}

TEST(RobustStartTest, WithoutItTheOutliersBreakTheSolve) {
  // The reason for the start: the same data, started from the linear method on every pose.
  const SyntheticScene scene = PixelScene(1);
  std::vector<PixelSample> bad = scene.pixels;
  Corrupt(&bad);
  MaximumLikelihoodOptions options;
  options.robust_start.enabled = false;
  const StatusOr<TcpEstimate> ml =
      EstimateTcpMaximumLikelihood(PaperRig(), bad, StartNoise(), options);
  const bool broken = !ml.ok() || (ml->tcp_in_flange - scene.gt_tcp_in_flange).norm() >
                                      10.0 * ml->tcp_sigma_mm.norm();
  EXPECT_TRUE(broken) << "the corrupted poses no longer break the plain start";
  // The linear method, which has no outlier test of its own, is pulled off by them.
  LinearMethodOptions linear_off;
  linear_off.robust_start.enabled = false;
  const StatusOr<TcpEstimate> linear = EstimateTcpLinear(PaperRig(), bad, StartNoise(), linear_off);
  EXPECT_TRUE(!linear.ok() || (linear->tcp_in_flange - scene.gt_tcp_in_flange).norm() > 5.0);
}

TEST(RobustStartTest, CleanDataExcludesNothingAndKeepsTheResult) {
  const SyntheticScene scene = PixelScene(3);
  MaximumLikelihoodOptions off;
  off.robust_start.enabled = false;
  const StatusOr<TcpEstimate> with =
      EstimateTcpMaximumLikelihood(PaperRig(), scene.pixels, StartNoise());
  const StatusOr<TcpEstimate> without =
      EstimateTcpMaximumLikelihood(PaperRig(), scene.pixels, StartNoise(), off);
  ASSERT_TRUE(with.ok() && without.ok());
  EXPECT_TRUE(with->rejected_poses.empty());
  EXPECT_LT((with->tcp_in_flange - without->tcp_in_flange).norm(), 1e-6);
}

TEST(RobustStartTest, AnExclusionThatLeavesTheDesignUnobservableSaysSo) {
  // The tilts are the poses the TCP needs; with four of six corrupted (and the translations
  // alone unable to fix it), the start names them and the solve refuses with the fix.
  const SyntheticScene scene = PixelScene(4);
  std::vector<PixelSample> bad = scene.pixels;
  for (int i : {6, 7, 8, 9, 10}) bad[i].base_from_flange.translation.y() += 150.0 + 40.0 * i;
  const StatusOr<TcpEstimate> ml = EstimateTcpMaximumLikelihood(PaperRig(), bad, StartNoise());
  ASSERT_FALSE(ml.ok());
  EXPECT_EQ(ml.status().code(), StatusCode::kDegenerate) << ml.status().ToString();
  EXPECT_THAT(ml.status().message(), ::testing::HasSubstr("gross outliers"))
      << ml.status().ToString();
}

TEST(RobustStartTest, TooFewPosesSkipTheStart) {
  const SyntheticScene scene = PixelScene(5);
  std::vector<PointSample> points = scene.points;
  points.resize(7);
  std::vector<std::string> ids;
  for (const PointSample& p : points) ids.push_back(p.id);
  const RobustStart start = FindRobustStart(ids, points, StartNoise(), {});
  EXPECT_FALSE(start.ran);
  EXPECT_THAT(start.why_not, ::testing::HasSubstr("only 7 poses"));
}

std::vector<PixelSample> GoodPoses(const std::vector<PixelSample>& pixels) {
  std::vector<PixelSample> good;
  for (int i : {0, 1, 3, 4, 5, 6, 8, 9, 11}) good.push_back(pixels[i]);
  return good;
}

int GrossOutlierWarnings(const std::vector<std::string>& warnings) {
  int named = 0;
  for (const std::string& w : warnings) named += w.find("gross outlier") != w.npos;
  return named;
}

TEST(RobustStartTest, TheClosedFormMethodsExcludeTheGrossOutliersToo) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(seed);
    const SyntheticScene scene = PixelScene(seed);
    std::vector<PixelSample> bad = scene.pixels;
    Corrupt(&bad);
    const std::vector<PixelSample> good = GoodPoses(scene.pixels);
    for (const TcpMethod method : {TcpMethod::kLinear, TcpMethod::kPaper}) {
      SCOPED_TRACE(TcpMethodName(method));
      const auto solve = [&](const std::vector<PixelSample>& pixels) {
        return method == TcpMethod::kLinear ? EstimateTcpLinear(PaperRig(), pixels, StartNoise())
                                            : EstimateTcpPaper(PaperRig(), pixels, StartNoise());
      };
      const StatusOr<TcpEstimate> clean = solve(good);
      const StatusOr<TcpEstimate> robust = solve(bad);
      ASSERT_TRUE(clean.ok()) << clean.status().ToString();
      ASSERT_TRUE(robust.ok()) << robust.status().ToString();
      EXPECT_THAT(robust->rejected_poses,
                  ::testing::UnorderedElementsAre(bad[2].id, bad[7].id, bad[10].id));
      EXPECT_EQ(GrossOutlierWarnings(robust->warnings), 3);
      EXPECT_EQ(robust->poses_used.size(), 9u);
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(robust->tcp_in_flange(k), clean->tcp_in_flange(k), clean->tcp_sigma_mm(k));
      // The rejected poses keep their residuals (rejected), for the report.
      int rejected_residuals = 0;
      for (const PoseResidual& r : robust->residuals) rejected_residuals += r.rejected;
      EXPECT_EQ(rejected_residuals, 3);
    }
  }
}

TEST(RobustStartTest, ReCalibrationWithAKnownCellExcludesTheGrossOutliers) {
  const SyntheticScene scene = PixelScene(6);
  std::vector<PixelSample> bad = scene.pixels;
  Corrupt(&bad);
  const KnownCell cell{scene.gt_sensor_from_base, {}};
  const StatusOr<TcpEstimate> clean =
      RecalibrateTcp(PaperRig(), GoodPoses(scene.pixels), cell, StartNoise());
  const StatusOr<TcpEstimate> robust = RecalibrateTcp(PaperRig(), bad, cell, StartNoise());
  ASSERT_TRUE(clean.ok()) << clean.status().ToString();
  ASSERT_TRUE(robust.ok()) << robust.status().ToString();
  EXPECT_THAT(robust->rejected_poses,
              ::testing::UnorderedElementsAre(bad[2].id, bad[7].id, bad[10].id));
  EXPECT_EQ(GrossOutlierWarnings(robust->warnings), 3);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(robust->tcp_in_flange(k), clean->tcp_in_flange(k), clean->tcp_sigma_mm(k));

  // Three tilts, one of them 200 mm off: the two that agree outvote it.
  std::vector<PixelSample> three = {scene.pixels[6], scene.pixels[8], scene.pixels[9]};
  three[1].base_from_flange.translation.x() += 200.0;
  const StatusOr<TcpEstimate> small = RecalibrateTcp(PaperRig(), three, cell, StartNoise());
  ASSERT_TRUE(small.ok()) << small.status().ToString();
  EXPECT_THAT(small->rejected_poses, ::testing::ElementsAre(three[1].id));
  EXPECT_LT((small->tcp_in_flange - scene.gt_tcp_in_flange).norm(), 0.2);
}

TEST(RobustStartTest, WithAKnownCellAToolThatMovedIsNoOutlierAndTwoPosesAreTooFew) {
  const SyntheticScene scene = PixelScene(7);
  std::vector<PointSample> points = scene.points;
  // Every pose sees the TCP 3 mm further along the tool: the tool moved, no pose is wrong.
  for (PointSample& p : points) {
    const Rigid3 sensor_from_flange = scene.gt_sensor_from_base * p.base_from_flange;
    p.p_in_sensor = sensor_from_flange * (scene.gt_tcp_in_flange + Eigen::Vector3d(0, 0, 3.0));
  }
  std::vector<std::string> ids;
  for (const PointSample& p : points) ids.push_back(p.id);
  const RobustStart moved =
      FindRobustStartKnownCell(ids, points, scene.gt_sensor_from_base, StartNoise(), {});
  ASSERT_TRUE(moved.ran) << moved.why_not;
  EXPECT_TRUE(moved.excluded_ids.empty());
  EXPECT_NEAR(moved.initial->tcp_in_flange.z(), scene.gt_tcp_in_flange.z() + 3.0, 1e-6);

  points.resize(2);
  ids.resize(2);
  points[1].base_from_flange.translation.x() += 200.0;
  const RobustStart two =
      FindRobustStartKnownCell(ids, points, scene.gt_sensor_from_base, StartNoise(), {});
  EXPECT_FALSE(two.ran);
  EXPECT_TRUE(two.excluded_ids.empty());
}

}  // namespace
}  // namespace tcpcal
