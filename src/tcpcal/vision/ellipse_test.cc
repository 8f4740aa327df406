#include "tcpcal/vision/ellipse.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace tcpcal {
namespace {

Ellipse RandomEllipse(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Ellipse e;
  e.center = Eigen::Vector2d(1280 * u(rng), 1024 * u(rng));
  e.semi_major = 5.0 + 60.0 * u(rng);
  e.semi_minor = e.semi_major * (0.2 + 0.8 * u(rng));
  e.angle_rad = M_PI * (u(rng) - 0.5);
  return e;
}

double AxisAngleDifference(double a, double b) { return std::abs(std::remainder(a - b, M_PI)); }

TEST(EllipseTest, ConicRoundTrip) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 1000; ++i) {
    const Ellipse e = RandomEllipse(rng);
    // Any scale and sign of the conic describes the same ellipse.
    const double scale = (i % 2 ? -1.0 : 1.0) * std::pow(10.0, i % 7 - 3);
    const StatusOr<Ellipse> back = EllipseFromConic(scale * ConicFromEllipse(e));
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_LT((back->center - e.center).norm(), 1e-8);
    EXPECT_NEAR(back->semi_major, e.semi_major, 1e-9 * e.semi_major);
    EXPECT_NEAR(back->semi_minor, e.semi_minor, 1e-9 * e.semi_major);
    if (e.semi_major - e.semi_minor > 1e-3) {
      EXPECT_LT(AxisAngleDifference(back->angle_rad, e.angle_rad), 1e-8);
    }
    EXPECT_GT(back->angle_rad, -M_PI / 2);
    EXPECT_LE(back->angle_rad, M_PI / 2);
    // Points of the parameterisation are on the conic; the normal is its gradient direction.
    const Eigen::Matrix3d c = ConicFromEllipse(e);
    const double t = 0.37 * i;
    const Eigen::Vector3d x(EllipsePoint(e, t).x(), EllipsePoint(e, t).y(), 1.0);
    EXPECT_NEAR(x.dot(c * x), 0.0, 1e-9);
    const Eigen::Vector2d grad = (c * x).head<2>().normalized();
    EXPECT_LT((grad - EllipseNormal(e, t)).norm(), 1e-9);
  }
}

TEST(EllipseTest, NonEllipsesAreDegenerate) {
  Eigen::Matrix3d hyperbola = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  EXPECT_EQ(EllipseFromConic(hyperbola).status().code(), StatusCode::kDegenerate);
  Eigen::Matrix3d imaginary = Eigen::Vector3d(1.0, 1.0, 1.0).asDiagonal();
  EXPECT_EQ(EllipseFromConic(imaginary).status().code(), StatusCode::kDegenerate);
  Eigen::Matrix3d parabola;
  parabola << 1, 0, 0, 0, 0, -0.5, 0, -0.5, 0;  // x^2 - y = 0
  EXPECT_EQ(EllipseFromConic(parabola).status().code(), StatusCode::kDegenerate);
  EXPECT_EQ(EllipseFromConic(Eigen::Matrix3d::Constant(NAN)).status().code(),
            StatusCode::kDegenerate);
}

TEST(EllipseTest, SampsonJacobianMatchesNumericalDerivative) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Ellipse e = RandomEllipse(rng);
    const EllipseParams p = ParamsFromEllipse(e);
    const Eigen::Vector2d q = EllipsePoint(e, 0.1 * i) + 2.0 * Eigen::Vector2d(n(rng), n(rng));
    Eigen::Matrix<double, 1, 5> j;
    SampsonDistance(p, q, &j);
    for (int k = 0; k < 5; ++k) {
      // Step relative to the parameter's own scale: the ellipse size for the centre, |M_ij|
      // (~1e-3 px^-2) for the matrix entries.
      const double h = 1e-5 * (k < 2 ? e.semi_minor : std::max(std::abs(p[k]), p[2]));
      EllipseParams pp = p, pm = p;
      pp[k] += h;
      pm[k] -= h;
      const double numeric = (SampsonDistance(pp, q) - SampsonDistance(pm, q)) / (2 * h);
      EXPECT_NEAR(j[k], numeric, 1e-5 * std::max(1.0, std::abs(numeric))) << "param " << k;
    }
  }
}

TEST(EllipseTest, SampsonDistanceIsSignedOrthogonalDistanceNearTheCurve) {
  std::mt19937_64 rng(3);
  for (int i = 0; i < 200; ++i) {
    const Ellipse e = RandomEllipse(rng);
    const double t = 0.05 * i;
    for (double d : {-0.3, -0.01, 0.0, 0.02, 0.3}) {
      const Eigen::Vector2d q = EllipsePoint(e, t) + d * EllipseNormal(e, t);
      // The first-order error is O(d^2 * curvature); curvature <= a / b^2 <= 1 / (0.04 * 5).
      const double curvature = e.semi_major / (e.semi_minor * e.semi_minor);
      EXPECT_NEAR(SampsonDistance(ParamsFromEllipse(e), q), d, 2.0 * d * d * curvature + 1e-12);
    }
  }
}

std::vector<Eigen::Vector2d> NoisyPoints(const Ellipse& e, int n, double sigma,
                                         std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n;
    points.push_back(EllipsePoint(e, t) + noise(rng) * EllipseNormal(e, t));
  }
  return points;
}

TEST(EllipseTest, DirectFitRecoversExactEllipses) {
  std::mt19937_64 rng(4);
  for (int i = 0; i < 300; ++i) {
    const Ellipse e = RandomEllipse(rng);
    const StatusOr<Ellipse> fit = FitEllipseDirect(NoisyPoints(e, 6 + i % 40, 0.0, rng));
    ASSERT_TRUE(fit.ok()) << fit.status().ToString();
    EXPECT_LT((fit->center - e.center).norm(), 1e-7 * e.semi_major);
    EXPECT_NEAR(fit->semi_minor, e.semi_minor, 1e-7 * e.semi_major);
  }
}

TEST(EllipseTest, DirectFitRejectsDegenerateInput) {
  std::vector<Eigen::Vector2d> line;
  for (int i = 0; i < 20; ++i) line.emplace_back(i, 2.0 * i + 1.0);
  EXPECT_EQ(FitEllipseDirect(line).status().code(), StatusCode::kDegenerate);
  EXPECT_EQ(FitEllipseDirect({{0, 0}, {1, 0}, {0, 1}}).status().code(), StatusCode::kDegenerate);
}

// The reported centre covariance against the Monte-Carlo spread: both ways round, so that an
// over- or under-confident covariance fails.
TEST(EllipseTest, GeometricFitCovarianceMatchesMonteCarloSpread) {
  std::mt19937_64 rng(5);
  Ellipse truth;
  truth.center = Eigen::Vector2d(400.3, 300.7);
  truth.semi_major = 40.0;
  truth.semi_minor = 25.0;
  truth.angle_rad = 0.4;
  const double sigma = 0.05;
  const int trials = 400;
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero(), reported = Eigen::Matrix2d::Zero();
  Eigen::Vector2d mean_error = Eigen::Vector2d::Zero();
  for (int k = 0; k < trials; ++k) {
    const std::vector<Eigen::Vector2d> points = NoisyPoints(truth, 200, sigma, rng);
    const StatusOr<Ellipse> direct = FitEllipseDirect(points);
    ASSERT_TRUE(direct.ok());
    const StatusOr<EllipseFit> fit = FitEllipseGeometric(points, *direct);
    ASSERT_TRUE(fit.ok()) << fit.status().ToString();
    const Eigen::Vector2d err = fit->ellipse.center - truth.center;
    mean_error += err / trials;
    scatter += err * err.transpose() / trials;
    reported += fit->covariance.topLeftCorner<2, 2>() / trials;
    EXPECT_NEAR(fit->rms, sigma, 0.2 * sigma);
  }
  // Unbiased to well within one sigma of the mean of 400 trials.
  EXPECT_LT(mean_error.norm(), 3.0 * std::sqrt(scatter.trace() / trials));
  // Variances agree to ~15 % (400 samples: the relative s.e. of a variance is ~7 %).
  EXPECT_NEAR(scatter(0, 0), reported(0, 0), 0.15 * reported(0, 0));
  EXPECT_NEAR(scatter(1, 1), reported(1, 1), 0.15 * reported(1, 1));
}

TEST(EllipseTest, GeometricFitOfACircleIsWellPosed) {
  // (a, b, theta) would be singular here; the (c, M) parameters are not.
  std::mt19937_64 rng(6);
  Ellipse circle;
  circle.center = Eigen::Vector2d(10.0, -5.0);
  circle.semi_major = circle.semi_minor = 30.0;
  const std::vector<Eigen::Vector2d> points = NoisyPoints(circle, 100, 0.02, rng);
  const StatusOr<EllipseFit> fit = FitEllipseGeometric(points, *FitEllipseDirect(points));
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  EXPECT_LT((fit->ellipse.center - circle.center).norm(), 0.02);
  EXPECT_GT(fit->covariance(0, 0), 0.0);
  EXPECT_LT(std::sqrt(fit->covariance(0, 0)), 0.01);
}

TEST(EllipseTest, GeometricFitRejectsOutliers) {
  std::mt19937_64 rng(7);
  Ellipse truth;
  truth.center = Eigen::Vector2d(200.0, 100.0);
  truth.semi_major = 30.0;
  truth.semi_minor = 20.0;
  truth.angle_rad = -0.7;
  std::vector<Eigen::Vector2d> points = NoisyPoints(truth, 150, 0.02, rng);
  std::uniform_real_distribution<double> u(1.0, 4.0);
  // 15 outliers on one side of the ellipse, so that they pull its centre.
  for (int i = 0; i < 30; i += 2) points[i] += u(rng) * EllipseNormal(truth, 2 * M_PI * i / 150);
  const StatusOr<EllipseFit> fit = FitEllipseGeometric(points, *FitEllipseDirect(points));
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  // All 15 outliers go; a 3-sigma cut may take one or two of the 135 good points with them.
  EXPECT_GE(fit->num_inliers, 133);
  EXPECT_LE(fit->num_inliers, 135);
  for (int i = 0; i < 30; i += 2) EXPECT_FALSE(fit->inlier[i]);
  EXPECT_LT((fit->ellipse.center - truth.center).norm(), 0.01);
  // Without rejection the outliers pull the centre by a tenth of a pixel or more.
  EllipseFitOptions no_rejection;
  no_rejection.max_rounds = 1;
  const StatusOr<EllipseFit> plain =
      FitEllipseGeometric(points, *FitEllipseDirect(points), no_rejection);
  ASSERT_TRUE(plain.ok());
  EXPECT_GT((plain->ellipse.center - truth.center).norm(), 0.05);
}

// A loose tolerance stops earlier near the same minimum: what the detector's first pass, which
// only places the second pass's edge profiles, needs.
TEST(EllipseTest, LooseToleranceStopsEarlierNearTheSameMinimum) {
  std::mt19937_64 rng(8);
  const Ellipse truth{.center = Eigen::Vector2d(640.2, 512.9),
                      .semi_major = 45.0,
                      .semi_minor = 38.0,
                      .angle_rad = 1.1};
  const std::vector<Eigen::Vector2d> points = NoisyPoints(truth, 280, 0.05, rng);
  const Ellipse direct = *FitEllipseDirect(points);
  const StatusOr<EllipseFit> tight = FitEllipseGeometric(points, direct);
  EllipseFitOptions loose_options;
  loose_options.relative_tolerance = 1e-3;
  const StatusOr<EllipseFit> loose = FitEllipseGeometric(points, direct, loose_options);
  ASSERT_TRUE(tight.ok() && loose.ok());
  EXPECT_LT(loose->iterations, tight->iterations);
  EXPECT_LT((loose->ellipse.center - tight->ellipse.center).norm(), 1e-3);
}

}  // namespace
}  // namespace tcpcal
