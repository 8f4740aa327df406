#include "tcpcal/calib/pivot_calibration.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using ::testing::HasSubstr;

const Eigen::Vector3d kGtTcp(1.2, -0.8, 165.3);
const Eigen::Vector3d kGtFixed(850.0, -120.0, 410.0);

struct TouchUps {
  std::vector<TouchUpPose> poses;
  std::vector<bool> outlier;
};

// Touch-ups of kGtFixed from random orientations within +-tilt_deg of a tool pointing down,
// each missing the point by N(0, alignment_mm^2) per axis; a fraction of them are mis-touches
// off by 4-15 mm.
TouchUps MakeTouchUps(int n, double alignment_mm, double outlier_fraction, uint64_t seed,
                      double tilt_deg = 35.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const int num_outliers = static_cast<int>(std::round(outlier_fraction * n));
  TouchUps t;
  const Eigen::Quaterniond down =
      QuaternionFromRotationVector(Eigen::Vector3d(std::numbers::pi, 0, 0));
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d rvec(uniform(rng), uniform(rng), 2.0 * uniform(rng));
    const Eigen::Quaterniond q =
        (down * QuaternionFromRotationVector(rvec * tilt_deg * kDegToRad)).normalized();
    Eigen::Vector3d miss = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) * alignment_mm;
    const bool outlier = i < num_outliers;
    if (outlier) {
      const Eigen::Vector3d dir =
          Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      miss += dir * (4.0 + 11.0 * (0.5 + 0.5 * uniform(rng)));
    }
    // R Pe + T = P_fixed + miss.
    t.poses.push_back({std::to_string(i + 1), Rigid3(q, kGtFixed + miss - q * kGtTcp)});
    t.outlier.push_back(outlier);
  }
  return t;
}

TEST(PivotCalibration, ExactWithoutNoise) {
  const TouchUps t = MakeTouchUps(6, 0.0, 0.0, 1);
  const StatusOr<PivotCalibration> c = CalibratePivot(t.poses);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_LT((c->tcp_in_flange - kGtTcp).norm(), 1e-6);
  EXPECT_LT((c->fixed_point_in_base - kGtFixed).norm(), 1e-6);
  EXPECT_LT(c->max_mm, 1e-6);
}

TEST(PivotCalibration, RecoversTheTcpWithinThreeSigmaDespiteThirtyPercentOutliers) {
  const int trials = 100, n = 20;
  int within = 0, all_outliers_rejected = 0;
  double sum_sq = 0.0, sum_trace = 0.0;
  for (int trial = 0; trial < trials; ++trial) {
    const TouchUps t = MakeTouchUps(n, 0.3, 0.3, 100 + trial);
    PivotCalibrationOptions options;
    options.seed = trial;
    const StatusOr<PivotCalibration> c = CalibratePivot(t.poses, options);
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    const Eigen::Vector3d err = c->tcp_in_flange - kGtTcp;
    const double m2 = err.dot(c->tcp_covariance_mm2.ldlt().solve(err));
    within += m2 <= 14.156;  // chi-square(3) at 99.73 %: "within 3 sigma" in 3-D
    sum_sq += err.squaredNorm();
    sum_trace += c->tcp_covariance_mm2.trace();
    bool rejected_all = true;
    for (int i = 0; i < n; ++i)
      if (t.outlier[i])
        rejected_all = rejected_all && std::count(c->rejected_poses.begin(),
                                                  c->rejected_poses.end(), t.poses[i].id) == 1;
    all_outliers_rejected += rejected_all;
    if (trial == 0) {
      EXPECT_EQ(c->rejected_poses.size(), 6u);
      EXPECT_EQ(c->poses_used.size(), 14u);
      EXPECT_GT(c->rms_mm, 0.3);  // 3-D residual norm ~ sqrt(3) x 0.3 minus the fit's share
      EXPECT_LT(c->rms_mm, 0.8);
    }
  }
  std::printf(
      "pivot: %d/%d within 3 sigma, outliers all rejected in %d, RMS error %.3f mm, "
      "reported %.3f mm\n",
      within, trials, all_outliers_rejected, std::sqrt(sum_sq / trials),
      std::sqrt(sum_trace / trials));
  EXPECT_GE(within, 96);
  EXPECT_GE(all_outliers_rejected, 95);
  // The residual-based sigma is honest (within 20 % of the empirical spread over 100 trials).
  EXPECT_NEAR(std::sqrt(sum_trace / sum_sq), 1.0, 0.2);
}

// Tracked pointer data as a real pivot run has it: 1151 poses pivoting about one point within
// +-35 deg, each pose's noise 1-3 mm per axis, the pivot point drifting slowly (a 1.5 mm
// wave and a 1 mm creep over the run), and 12 planted gross outliers of 20-40 mm. A fixed 2 mm
// threshold rejects about half of such data; the threshold from the data keeps >= 90 % of the
// inliers and rejects every planted outlier, and the summary stays one line (two with the
// rejected-fraction warning).
TEST(PivotCalibration, AutomaticThresholdOnNoisyDriftingTrackedData) {
  const int n = 1151, planted = 12;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const Eigen::Quaterniond down =
      QuaternionFromRotationVector(Eigen::Vector3d(std::numbers::pi, 0, 0));
  std::vector<TouchUpPose> poses;
  std::vector<bool> outlier(n, false);
  for (int i = 0; i < planted; ++i) outlier[40 + 90 * i] = true;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d rvec(uniform(rng), uniform(rng), 2.0 * uniform(rng));
    const Eigen::Quaterniond q =
        (down * QuaternionFromRotationVector(rvec * 35.0 * kDegToRad)).normalized();
    const double t = static_cast<double>(i) / n;
    const Eigen::Vector3d drift(1.5 * std::sin(2.0 * std::numbers::pi * t), 0.0, 1.0 * t);
    const double sigma_mm = 2.0 + uniform(rng);  // 1 to 3 mm
    Eigen::Vector3d miss = sigma_mm * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    if (outlier[i])
      miss += (20.0 + 10.0 * (1.0 + uniform(rng))) *
              Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    poses.push_back({"t" + std::to_string(i + 1), Rigid3(q, kGtFixed + drift + miss - q * kGtTcp)});
  }
  const StatusOr<PivotCalibration> c = CalibratePivot(poses);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_TRUE(c->inlier_threshold_automatic);
  EXPECT_GT(c->robust_sigma_mm, 1.0);
  EXPECT_LT(c->robust_sigma_mm, 3.5);
  int inliers_kept = 0, outliers_rejected = 0;
  for (int i = 0; i < n; ++i) {
    const bool rejected =
        std::count(c->rejected_poses.begin(), c->rejected_poses.end(), poses[i].id) == 1;
    if (outlier[i]) outliers_rejected += rejected;
    if (!outlier[i]) inliers_kept += !rejected;
  }
  std::printf(
      "tracked pivot: threshold %.2f mm (sigma %.2f), kept %d of %d inliers, rejected %d "
      "of %d outliers, TCP error %.3f mm\n",
      c->inlier_threshold_mm, c->robust_sigma_mm, inliers_kept, n - planted, outliers_rejected,
      planted, (c->tcp_in_flange - kGtTcp).norm());
  EXPECT_GE(inliers_kept, 0.9 * (n - planted));
  EXPECT_EQ(outliers_rejected, planted);
  EXPECT_LT((c->tcp_in_flange - kGtTcp).norm(), 0.5);
  ASSERT_EQ(c->warnings.size(), 1u) << (c->warnings.empty() ? "" : c->warnings.back());
  EXPECT_THAT(c->warnings[0], HasSubstr("touch-ups (residual > "));
  EXPECT_THAT(c->warnings[0], HasSubstr("; worst "));
  EXPECT_LT(c->warnings[0].size(), 400u);

  // The fixed 2 mm threshold of old: half the data rejected, and a warning that says so.
  PivotCalibrationOptions fixed;
  fixed.inlier_threshold_mm = 2.0;
  const StatusOr<PivotCalibration> f = CalibratePivot(poses, fixed);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_GT(f->rejected_poses.size(), n / 3u);
  EXPECT_FALSE(f->inlier_threshold_automatic);
  ASSERT_EQ(f->warnings.size(), 2u);
  EXPECT_THAT(f->warnings[1], HasSubstr("% of the touch-ups rejected (more than 20 %)"));
}

TEST(PivotCalibration, IndexRangesAreCompact) {
  EXPECT_EQ(FormatIndexRanges({}, 3), "");
  EXPECT_EQ(FormatIndexRanges({4}, 3), "4");
  EXPECT_EQ(FormatIndexRanges({1, 2, 3, 7, 9, 10}, 3), "1-3, 7, 9-10");
  EXPECT_EQ(FormatIndexRanges({1, 2, 3, 7, 9, 10, 12, 13}, 2), "1-3, 7, ... (4 more)");
}

TEST(PivotCalibration, RefusesDegenerateTouchUps) {
  {  // static: the same pose four times
    std::vector<TouchUpPose> poses(5, {"p", Rigid3::Translation(Eigen::Vector3d(1, 2, 3))});
    const Status s = CalibratePivot(poses).status();
    EXPECT_EQ(s.code(), StatusCode::kDegenerate);
    EXPECT_THAT(s.message(), HasSubstr("static data"));
  }
  {  // all orientations about one axis (the tool axis spun): Pe_z is unobservable
    std::vector<TouchUpPose> poses;
    for (int i = 0; i < 6; ++i) {
      const Eigen::Quaterniond q = QuaternionFromRotationVector(Eigen::Vector3d(0, 0, 0.4 * i));
      poses.push_back({std::to_string(i), Rigid3(q, kGtFixed - q * kGtTcp)});
    }
    const Status s = CalibratePivot(poses).status();
    EXPECT_EQ(s.code(), StatusCode::kDegenerate);
    EXPECT_THAT(s.message(), HasSubstr("add a tilt about the tool's X axis"));
  }
  {  // too few
    const TouchUps t = MakeTouchUps(3, 0.3, 0.0, 5);
    const Status s = CalibratePivot(t.poses).status();
    EXPECT_EQ(s.code(), StatusCode::kDegenerate);
    EXPECT_THAT(s.message(), HasSubstr("too few poses: have 3, need 4"));
  }
}

TEST(PivotCalibration, WarnsOnSmallOrientationSpread) {
  const TouchUps t = MakeTouchUps(8, 0.05, 0.0, 9, 4.0);
  const StatusOr<PivotCalibration> c = CalibratePivot(t.poses);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  ASSERT_FALSE(c->warnings.empty());
  EXPECT_THAT(c->warnings.back(), HasSubstr("tilt further"));
}

}  // namespace
}  // namespace tcpcal
