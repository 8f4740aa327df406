#include "tcpcal/geometry/euler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

// Rounding of a few trigonometric products: ~10 ulp of 1.
constexpr double kMatrixTol = 1e-14;
// Angles in degrees after atan2 of products of O(1) entries: a few ulp of 180.
constexpr double kAngleTolDeg = 1e-11;

Eigen::Matrix3d EigenZyx(const Eigen::Vector3d& abc_deg) {
  const Eigen::Vector3d rad = abc_deg * kDegToRad;
  return (Eigen::AngleAxisd(rad[0], Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rad[1], Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rad[2], Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

double RotationError(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return LogSO3(a.transpose() * b).norm();
}

Eigen::Quaterniond RandomQuaternion(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

TEST(EulerTest, MatchesEigenAngleAxisProduct) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-400.0, 400.0);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d abc(u(rng), u(rng), u(rng));
    EXPECT_LT((RotationFromEulerZyxDeg(abc) - EigenZyx(abc)).cwiseAbs().maxCoeff(), kMatrixTol);
    EXPECT_LT(
        (QuaternionFromEulerZyxDeg(abc).toRotationMatrix() - EigenZyx(abc)).cwiseAbs().maxCoeff(),
        kMatrixTol);
  }
}

TEST(EulerTest, ElementaryRotationsAndExactQuarterTurns) {
  // Rz(90) takes x to y; Ry(90) takes z to x; Rx(90) takes y to z.
  EXPECT_EQ(RotationFromEulerZyxDeg({90, 0, 0}) * Eigen::Vector3d::UnitX(),
            Eigen::Vector3d::UnitY());
  EXPECT_EQ(RotationFromEulerZyxDeg({0, 90, 0}) * Eigen::Vector3d::UnitZ(),
            Eigen::Vector3d::UnitX());
  EXPECT_EQ(RotationFromEulerZyxDeg({0, 0, 90}) * Eigen::Vector3d::UnitY(),
            Eigen::Vector3d::UnitZ());
  // Reduced in degrees, so these are exact, not 6e-17 off.
  EXPECT_EQ(RotationFromEulerZyxDeg({0, 90, 0})(0, 0), 0.0);
  EXPECT_EQ(RotationFromEulerZyxDeg({-270, 0, 0})(1, 0), 1.0);
  EXPECT_EQ(QuaternionFromEulerZyxDeg({0, 0, 180}).w(), 0.0);
}

TEST(EulerTest, AnglesRoundTripInCanonicalRanges) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> ac(-180.0, 180.0);
  std::uniform_real_distribution<double> b(-89.0, 89.0);
  for (int i = 0; i < 10000; ++i) {
    const Eigen::Vector3d abc(ac(rng), b(rng), ac(rng));
    const Eigen::Vector3d back = EulerZyxDegFromRotation(RotationFromEulerZyxDeg(abc));
    EXPECT_LT((back - abc).cwiseAbs().maxCoeff(), kAngleTolDeg) << abc.transpose();
  }
}

TEST(EulerTest, RotationRoundTripAndRanges) {
  std::mt19937 rng(3);
  for (int i = 0; i < 10000; ++i) {
    const Eigen::Quaterniond q = RandomQuaternion(rng);
    const Eigen::Vector3d abc = EulerZyxDegFromQuaternion(q);
    EXPECT_GT(abc[0], -180.0);
    EXPECT_LE(abc[0], 180.0);
    EXPECT_GE(abc[1], -90.0);
    EXPECT_LE(abc[1], 90.0);
    EXPECT_GT(abc[2], -180.0);
    EXPECT_LE(abc[2], 180.0);
    EXPECT_LT(AngleBetween(QuaternionFromEulerZyxDeg(abc), q), 1e-14) << abc.transpose();
  }
}

TEST(EulerTest, HalfTurnsLandOnPlus180) {
  EXPECT_EQ(EulerZyxDegFromRotation(RotationFromEulerZyxDeg({0, 0, 180})),
            Eigen::Vector3d(0, 0, 180));
  EXPECT_EQ(EulerZyxDegFromRotation(RotationFromEulerZyxDeg({-180, 0, 0})),
            Eigen::Vector3d(180, 0, 0));
}

TEST(EulerTest, GimbalLockPutsEverythingIntoA) {
  EXPECT_EQ(EulerZyxDegFromRotation(RotationFromEulerZyxDeg({0, 90, 0})),
            Eigen::Vector3d(0, 90, 0));
  // Via a quaternion the matrix is only good to rounding, still far inside the threshold.
  EXPECT_LT((EulerZyxDegFromQuaternion(
                 Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()))) -
             Eigen::Vector3d(0, 90, 0))
                .norm(),
            kAngleTolDeg);
  // b = +90: only a - c is defined; b = -90: only a + c.
  const Eigen::Vector3d up = EulerZyxDegFromRotation(RotationFromEulerZyxDeg({50, 90, 20}));
  EXPECT_LT((up - Eigen::Vector3d(30, 90, 0)).norm(), kAngleTolDeg);
  const Eigen::Vector3d down = EulerZyxDegFromRotation(RotationFromEulerZyxDeg({50, -90, 20}));
  EXPECT_LT((down - Eigen::Vector3d(70, -90, 0)).norm(), kAngleTolDeg);
  EXPECT_EQ(up[2], 0.0);
  EXPECT_EQ(down[2], 0.0);
}

TEST(EulerTest, GimbalLockIsStableUnderTinyPerturbations) {
  // Without the gimbal rule, a 1e-14 rad nudge could move a and c by tens of degrees each.
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0.0, 1e-14);
  const Eigen::Matrix3d locked = RotationFromEulerZyxDeg({25, 90, 0});
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Matrix3d nudged = locked * ExpSO3(Eigen::Vector3d(n(rng), n(rng), n(rng)));
    EXPECT_LT((EulerZyxDegFromRotation(nudged) - Eigen::Vector3d(25, 90, 0)).norm(), 1e-9);
  }
}

TEST(EulerTest, NearGimbalLockReproducesTheRotation) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ac(-180.0, 180.0);
  // From well above the threshold to well below it, on both poles.
  for (double off_deg : {1e-3, 1e-5, 1e-6, 5e-7, 1e-7, 1e-9, 1e-12}) {
    for (double pole : {90.0, -90.0}) {
      for (int i = 0; i < 200; ++i) {
        const double b = pole - std::copysign(off_deg, pole);
        const Eigen::Matrix3d r = RotationFromEulerZyxDeg({ac(rng), b, ac(rng)});
        const Eigen::Vector3d abc = EulerZyxDegFromRotation(r);
        // Below the threshold the dropped rotation is 2 cos(b) sin(c/2) <= 2 cos(b) rad.
        const double cos_b = std::cos((90.0 - off_deg) * kDegToRad);
        const double tol = cos_b < kGimbalLockCosine ? 2.0 * cos_b + 1e-13 : 1e-13;
        EXPECT_LT(RotationError(RotationFromEulerZyxDeg(abc), r), tol)
            << "b = " << b << " -> " << abc.transpose();
      }
    }
  }
  // The brief's case: B = 90 deg - 1e-9 deg.
  const Eigen::Matrix3d r = RotationFromEulerZyxDeg({30, 90.0 - 1e-9, 10});
  EXPECT_LT(RotationError(RotationFromEulerZyxDeg(EulerZyxDegFromRotation(r)), r), 1e-9);
}

}  // namespace
}  // namespace tcpcal
