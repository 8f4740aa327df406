#include "tcpcal/camera/triangulation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "tcpcal/camera/stereo_geometry.h"

namespace tcpcal {
namespace {

using ::testing::HasSubstr;

StereoRig PaperRig() { return *StereoRigPreset("paper-2015"); }

// The paper's geometry with distortion removed: for cases whose pixels lie far outside the
// image, where the paper's polynomial would dominate the test instead of the geometry.
StereoRig PinholePaperRig() {
  StereoRig rig = PaperRig();
  rig.left.dist.setZero();
  rig.right.dist.setZero();
  return rig;
}

struct PixelPair {
  Eigen::Vector2d left;
  Eigen::Vector2d right;
};

PixelPair Pixels(const StereoRig& rig, const Eigen::Vector3d& p_in_sensor) {
  return {*rig.left.Project(p_in_sensor), *rig.right.Project(rig.right_from_left * p_in_sensor)};
}

Eigen::Vector3d WorkingPoint(const StereoRig& rig) {
  return DescribeStereoRig(rig).closest_approach->midpoint_in_sensor;
}

TEST(TriangulationTest, ExactProjectionsReturnThePoint) {
  const StereoRig rig = PaperRig();
  const Eigen::Vector3d centre = WorkingPoint(rig);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> offset_mm(-40.0, 40.0);
  int tested = 0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d gt_p_in_sensor =
        centre + Eigen::Vector3d(offset_mm(rng), offset_mm(rng), offset_mm(rng));
    const PixelPair uv = Pixels(rig, gt_p_in_sensor);
    if (!rig.left.IsInImage(uv.left) || !rig.right.IsInImage(uv.right)) continue;
    ++tested;
    for (auto* triangulate : {&TriangulateLinear, &TriangulateOptimal}) {
      const StatusOr<Triangulation> t = (*triangulate)(rig, uv.left, uv.right, {});
      ASSERT_TRUE(t.ok()) << t.status().ToString();
      EXPECT_LT((t->p_in_sensor - gt_p_in_sensor).norm(), 1e-6);
      EXPECT_LT(t->residual_px.maxCoeff(), 1e-6);
      EXPECT_LT((t->residual_px -
                 Eigen::Vector2d(t->residual_left_px.norm(), t->residual_right_px.norm()))
                    .norm(),
                1e-15);
      EXPECT_GT(t->ray_angle_rad, 0.3);
    }
  }
  EXPECT_GT(tested, 200);
}

TEST(TriangulationTest, OptimalReducesTheReprojectionErrorOfLinear) {
  const StereoRig rig = PaperRig();
  std::mt19937 rng(22);
  std::normal_distribution<double> noise_px(0.0, 1.0);
  const PixelPair uv = Pixels(rig, WorkingPoint(rig));
  double max_linear_to_optimal_mahalanobis = 0.0, max_linear_residual_px = 0.0;
  TriangulationOptions one_px;  // the covariance for the noise actually added
  one_px.sigma_px = 1.0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d left = uv.left + Eigen::Vector2d(noise_px(rng), noise_px(rng));
    const Eigen::Vector2d right = uv.right + Eigen::Vector2d(noise_px(rng), noise_px(rng));
    const StatusOr<Triangulation> linear = TriangulateLinear(rig, left, right, one_px);
    const StatusOr<Triangulation> optimal = TriangulateOptimal(rig, left, right, one_px);
    ASSERT_TRUE(linear.ok() && optimal.ok());
    EXPECT_LE(optimal->residual_px.squaredNorm(), linear->residual_px.squaredNorm() + 1e-12);
    EXPECT_GT(optimal->iterations, 0);
    const Eigen::Vector3d d = linear->p_in_sensor - optimal->p_in_sensor;
    max_linear_to_optimal_mahalanobis = std::max(
        max_linear_to_optimal_mahalanobis, std::sqrt(d.dot(optimal->covariance_mm2.inverse() * d)));
    max_linear_residual_px = std::max(max_linear_residual_px, linear->residual_px.maxCoeff());
  }
  // Not optimal, but close: both cameras weigh alike in the linear estimate, so it stays well
  // inside the optimal point's 1-sigma ellipsoid (for the 1 px noise added here).
  EXPECT_LT(max_linear_to_optimal_mahalanobis, 0.5);
  EXPECT_LT(max_linear_residual_px, 5.0);
}

TEST(TriangulationTest, CovarianceAgreesWithMonteCarloSpread) {
  const StereoRig rig = PaperRig();
  const Eigen::Vector3d gt_p_in_sensor = WorkingPoint(rig) + Eigen::Vector3d(10.0, -5.0, 8.0);
  const PixelPair uv = Pixels(rig, gt_p_in_sensor);
  TriangulationOptions options;
  options.sigma_px = 0.5;
  const StatusOr<Triangulation> exact = TriangulateOptimal(rig, uv.left, uv.right, options);
  ASSERT_TRUE(exact.ok());
  const Eigen::Matrix3d predicted = exact->covariance_mm2;

  constexpr int kSamples = 2000;
  std::mt19937 rng(23);
  std::normal_distribution<double> noise_px(0.0, options.sigma_px);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  const Eigen::Matrix3d information = predicted.inverse();
  double mahalanobis_sum = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const StatusOr<Triangulation> t =
        TriangulateOptimal(rig, uv.left + Eigen::Vector2d(noise_px(rng), noise_px(rng)),
                           uv.right + Eigen::Vector2d(noise_px(rng), noise_px(rng)), options);
    ASSERT_TRUE(t.ok()) << t.status().ToString();
    const Eigen::Vector3d d = t->p_in_sensor - gt_p_in_sensor;
    scatter += d * d.transpose();
    mahalanobis_sum += d.dot(information * d);
  }
  const Eigen::Matrix3d empirical = scatter / kSamples;
  // The standard error of a variance from n samples is sqrt(2/n) = 3.2%, of a sigma half of
  // that; 10% leaves room for the nonlinearity at sigma = 0.5 px.
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(std::sqrt(empirical(k, k)) / std::sqrt(predicted(k, k)), 1.0, 0.10) << "axis " << k;
  }
  // The whole matrix, not just its diagonal: E[d^T Sigma^-1 d] = 3 (chi-square, 3 dof).
  EXPECT_NEAR(mahalanobis_sum / kSamples, 3.0, 0.3);
  // The depth (z) is the least certain direction of this converging rig, by far.
  EXPECT_GT(predicted(2, 2), predicted(1, 1));
  // Linear and optimal agree on the covariance at the exact point.
  const StatusOr<Triangulation> linear = TriangulateLinear(rig, uv.left, uv.right, options);
  ASSERT_TRUE(linear.ok());
  EXPECT_LT((linear->covariance_mm2 - predicted).norm(), 1e-9 * predicted.norm());
  // The covariance scales with sigma_px^2.
  options.sigma_px = 1.0;
  EXPECT_LT((TriangulateOptimal(rig, uv.left, uv.right, options)->covariance_mm2 - 4.0 * predicted)
                .norm(),
            1e-9 * predicted.norm());
}

TEST(TriangulationTest, ResidualJacobianMatchesNumericalDerivative) {
  const StereoRig rig = PaperRig();
  std::mt19937 rng(24);
  std::uniform_real_distribution<double> offset_mm(-50.0, 50.0);
  const Eigen::Vector2d uv_left(600, 500), uv_right(700, 480);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p =
        WorkingPoint(rig) + Eigen::Vector3d(offset_mm(rng), offset_mm(rng), offset_mm(rng));
    Eigen::Matrix<double, 4, 3> analytic;
    ASSERT_TRUE(StereoReprojectionResiduals(rig, p, uv_left, uv_right, &analytic).has_value());
    Eigen::Matrix<double, 4, 3> numeric;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d h = 1e-4 * Eigen::Vector3d::Unit(k);
      numeric.col(k) = (*StereoReprojectionResiduals(rig, p + h, uv_left, uv_right) -
                        *StereoReprojectionResiduals(rig, p - h, uv_left, uv_right)) /
                       2e-4;
    }
    EXPECT_LT((analytic - numeric).norm(), 1e-6 * analytic.norm()) << "p=" << p.transpose();
  }
  EXPECT_FALSE(
      StereoReprojectionResiduals(rig, Eigen::Vector3d(0, 0, -10), uv_left, uv_right).has_value());
}

TEST(TriangulationTest, PointBehindACameraIsOutOfRange) {
  const StereoRig rig = PinholePaperRig();
  // Q is behind the left camera but in front of the right one. The left pixel of -Q lies on
  // the same line through the left centre, so the two rays (as lines) meet exactly at Q.
  const Eigen::Vector3d q(-100.0, 0.0, -50.0);
  ASSERT_GT((rig.right_from_left * q).z(), 0.0);
  const Eigen::Vector2d uv_left = *rig.left.Project(-q);
  const Eigen::Vector2d uv_right = *rig.right.Project(rig.right_from_left * q);
  for (auto* triangulate : {&TriangulateLinear, &TriangulateOptimal}) {
    const StatusOr<Triangulation> t = (*triangulate)(rig, uv_left, uv_right, {});
    ASSERT_FALSE(t.ok());
    EXPECT_EQ(t.status().code(), StatusCode::kOutOfRange);
    EXPECT_THAT(t.status().message(), HasSubstr("behind the left camera"));
  }
  // And the mirror case: behind the right camera only.
  const Eigen::Vector3d q_right_in_right(50.0, 0.0, -60.0);
  const Eigen::Vector3d q2 = rig.right_from_left.Inverse() * q_right_in_right;
  ASSERT_GT(q2.z(), 0.0);
  const StatusOr<Triangulation> t2 =
      TriangulateLinear(rig, *rig.left.Project(q2), *rig.right.Project(-q_right_in_right), {});
  ASSERT_FALSE(t2.ok());
  EXPECT_EQ(t2.status().code(), StatusCode::kOutOfRange);
  EXPECT_THAT(t2.status().message(), HasSubstr("behind the right camera"));
}

TEST(TriangulationTest, NearParallelRaysAreDegenerate) {
  const StereoRig rig = PaperRig();
  // 10 km away along the left axis: the rays differ by 105 mm / 10 km = 1e-5 rad.
  const PixelPair uv = Pixels(rig, Eigen::Vector3d(0.0, 0.0, 1e7));
  for (auto* triangulate : {&TriangulateLinear, &TriangulateOptimal}) {
    const StatusOr<Triangulation> t = (*triangulate)(rig, uv.left, uv.right, {});
    ASSERT_FALSE(t.ok());
    EXPECT_EQ(t.status().code(), StatusCode::kDegenerate);
    EXPECT_THAT(t.status().message(), HasSubstr("nearly parallel"));
  }
  // The threshold is an option: with it off, the far point comes back, if poorly.
  TriangulationOptions no_threshold;
  no_threshold.min_ray_angle_rad = 0.0;
  const StatusOr<Triangulation> far = TriangulateOptimal(rig, uv.left, uv.right, no_threshold);
  ASSERT_TRUE(far.ok()) << far.status().ToString();
  EXPECT_NEAR(far->p_in_sensor.z(), 1e7, 1e5);
  EXPECT_GT(far->SigmaMm().z(), 1e5);  // and says how poorly
}

TEST(TriangulationTest, PixelThatDoesNotUndistortIsNotConverged) {
  const StereoRig rig = PaperRig();
  // The right lens' polynomial (k2 < 0) folds back at a distorted radius of ~0.7.
  const Eigen::Vector2d far_right(rig.right.cx + rig.right.fx, rig.right.cy);
  const PixelPair uv = Pixels(rig, WorkingPoint(rig));
  const StatusOr<Triangulation> t = TriangulateOptimal(rig, uv.left, far_right);
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code(), StatusCode::kNotConverged);
  EXPECT_THAT(t.status().message(), HasSubstr("right camera: undistortion"));
}

TEST(TriangulationDeathTest, InvalidOptionsAbort) {
  const StereoRig rig = PaperRig();
  TriangulationOptions bad;
  bad.sigma_px = 0.0;
  EXPECT_DEATH((void)TriangulateLinear(rig, {600, 500}, {600, 500}, bad), "sigma_px");
}

}  // namespace
}  // namespace tcpcal
