#include "tcpcal/util/gaussian_statistics.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace tcpcal {
namespace {

TEST(ChiSquare, KnownQuantiles) {
  // Tabulated values (e.g. NIST/SEMATECH e-Handbook, table 1.3.6.7.4).
  EXPECT_NEAR(ChiSquareQuantile(0.95, 1), 3.841459, 1e-5);
  EXPECT_NEAR(ChiSquareQuantile(0.95, 3), 7.814728, 1e-5);
  EXPECT_NEAR(ChiSquareQuantile(0.999, 4), 18.466827, 1e-5);
  EXPECT_NEAR(ChiSquareQuantile(0.5, 10), 9.341818, 1e-5);
  EXPECT_NEAR(ChiSquareCdf(2.0, 2), 1.0 - std::exp(-1.0), 1e-12);  // exponential for dof 2
  EXPECT_NEAR(ChiSquareCdf(50.0, 30), 0.987597, 1e-5);             // continued-fraction branch
}

TEST(GaussianBall, IsotropicIsChiOfThree) {
  const double sigma = 0.03;
  const double r = GaussianBallRadius(Eigen::Matrix3d::Identity() * sigma * sigma);
  EXPECT_NEAR(r / sigma, std::sqrt(7.814727903), 1e-7);
}

TEST(GaussianBall, NeedleIsOneDimensional) {
  // One direction only: the 95 % radius is the two-sided 1-D quantile 1.95996 sigma.
  const Eigen::Matrix3d cov = Eigen::Vector3d(4.0, 0.0, 0.0).asDiagonal();
  EXPECT_NEAR(GaussianBallRadius(cov), 2.0 * 1.959964, 1e-5);
  // A flat disc: chi with 2 dof, sqrt(-2 ln 0.05) sigma.
  const Eigen::Matrix3d disc = Eigen::Vector3d(1.0, 1.0, 0.0).asDiagonal();
  EXPECT_NEAR(GaussianBallRadius(disc), std::sqrt(-2.0 * std::log(0.05)), 1e-6);
}

TEST(GaussianBall, AnisotropicAgreesWithMonteCarlo) {
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3d cov =
      rot * Eigen::Vector3d(0.04, 0.01, 0.0004).asDiagonal() * rot.transpose();
  const double r = GaussianBallRadius(cov);
  EXPECT_NEAR(GaussianBallProbability(cov, r), 0.95, 1e-9);
  const Eigen::Matrix3d l = cov.llt().matrixL();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const int trials = 200000;
  int inside = 0;
  for (int i = 0; i < trials; ++i)
    inside += (l * Eigen::Vector3d(n(rng), n(rng), n(rng))).norm() <= r;
  // Binomial standard error sqrt(0.95 * 0.05 / 2e5) = 4.9e-4: 5 of them.
  EXPECT_NEAR(static_cast<double>(inside) / trials, 0.95, 2.5e-3);
  // Never below the 1-D bound along the longest axis, 1.96 sigma_max.
  EXPECT_GT(r, 1.959964 * 0.2);
}

TEST(ChiSquareMedian, MatchesTheDistribution) {
  for (const double dof : {1.0, 2.0, 3.0, 4.0, 10.0}) {
    const int k = static_cast<int>(dof);
    EXPECT_NEAR(ChiSquareCdf(ChiSquareMedian(dof), k), 0.5, 0.01) << dof;
  }
}

}  // namespace
}  // namespace tcpcal
