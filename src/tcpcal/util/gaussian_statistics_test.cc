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

namespace tcpcal {
namespace {

TEST(ChiSquareShare, ClosedFormsAndKnownValues) {
  // part 2: Beta(1, b), P(share >= s) = (1 - s)^b; of 4, uniform.
  for (const double s : {0.0, 0.1, 0.5, 0.9, 1.0}) {
    EXPECT_NEAR(ChiSquareShareProbability(s, 2, 4), 1.0 - s, 1e-12) << s;
    EXPECT_NEAR(ChiSquareShareProbability(s, 2, 10), std::pow(1.0 - s, 4), 1e-12) << s;
  }
  // Beta(3, 10.5) and Beta(3, 19.5), Beta(4.5, 18) by numerical integration of the density.
  EXPECT_NEAR(ChiSquareShareProbability(0.5, 6, 27) / 1.47e-2, 1.0, 0.01);
  EXPECT_NEAR(ChiSquareShareProbability(0.41, 6, 45) / 1.45e-3, 1.0, 0.01);
  EXPECT_NEAR(ChiSquareShareProbability(0.65, 9, 45) / 4.87e-6, 1.0, 0.01);
  // Symmetric: Beta(a, a) has its median at one half.
  EXPECT_NEAR(ChiSquareShareProbability(0.5, 5, 10), 0.5, 1e-12);
}

TEST(ChiSquareShare, AgreesWithMonteCarlo) {
  // 20000 draws of 27 squared normals: the frequency of the first 6 holding at least 40 % of
  // the sum, within 4 binomial sigmas of the probability.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  const int draws = 20000;
  int beyond = 0;
  for (int i = 0; i < draws; ++i) {
    double part = 0.0, total = 0.0;
    for (int k = 0; k < 27; ++k) {
      const double z2 = std::pow(normal(rng), 2);
      total += z2;
      if (k < 6) part += z2;
    }
    beyond += part >= 0.4 * total ? 1 : 0;
  }
  const double p = ChiSquareShareProbability(0.4, 6, 27);
  EXPECT_NEAR(static_cast<double>(beyond) / draws, p, 4.0 * std::sqrt(p * (1.0 - p) / draws));
}

}  // namespace
}  // namespace tcpcal
