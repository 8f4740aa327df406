#include "tcpcal/geometry/so3.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace tcpcal {
namespace {

// Central differences with h = 1e-6 on O(1) functions are good to ~1e-9.
constexpr double kNumDiffTol = 1e-7;

Eigen::Vector3d RandomRotationVector(std::mt19937& rng, double max_angle) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, max_angle);
  Eigen::Vector3d axis(n(rng), n(rng), n(rng));
  return axis.normalized() * u(rng);
}

TEST(So3Test, HatIsCrossProduct) {
  const Eigen::Vector3d a(1, -2, 3), b(0.5, 4, -1);
  EXPECT_LT((Hat(a) * b - a.cross(b)).norm(), 1e-15);
}

TEST(So3Test, ExpOfKnownRotations) {
  const Eigen::Matrix3d rz = ExpSO3(Eigen::Vector3d(0, 0, M_PI / 2));
  EXPECT_LT((rz * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((ExpSO3(Eigen::Vector3d::Zero()) - Eigen::Matrix3d::Identity()).norm(), 1e-15);
}

TEST(So3Test, ExpLogRoundTripIncludingSmallAndNearPi) {
  std::mt19937 rng(7);
  for (int i = 0; i < 10000; ++i) {
    const Eigen::Vector3d w = RandomRotationVector(rng, M_PI - 1e-6);
    EXPECT_LT((LogSO3(ExpSO3(w)) - w).norm(), 1e-9) << w.transpose();
  }
  for (double theta : {0.0, 1e-12, 1e-8, 1e-6, 1e-4}) {
    const Eigen::Vector3d w = Eigen::Vector3d(1, 2, -2).normalized() * theta;
    EXPECT_LT((LogSO3(ExpSO3(w)) - w).norm(), 1e-15 + 1e-12 * theta);
  }
  // At theta = pi the axis sign is ambiguous: the rotation must survive, not the vector.
  for (double eps : {0.0, 1e-12, 1e-9, 1e-6}) {
    const Eigen::Vector3d w = Eigen::Vector3d(0.3, -0.4, 0.5).normalized() * (M_PI - eps);
    const Eigen::Matrix3d r = ExpSO3(w);
    EXPECT_LT((ExpSO3(LogSO3(r)) - r).norm(), 1e-9);
    EXPECT_NEAR(LogSO3(r).norm(), M_PI - eps, 1e-9);
  }
}

TEST(So3Test, RightJacobianMatchesNumericalDerivative) {
  std::mt19937 rng(11);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d w = RandomRotationVector(rng, i < 20 ? 1e-7 : 3.0);
    const Eigen::Matrix3d jr = SO3RightJacobian(w);
    // Column k: Log(Exp(w)^T Exp(w + h e_k)) / h, by central difference.
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-6;
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(k) * h;
      const Eigen::Vector3d plus = LogSO3(ExpSO3(w).transpose() * ExpSO3(w + e));
      const Eigen::Vector3d minus = LogSO3(ExpSO3(w).transpose() * ExpSO3(w - e));
      EXPECT_LT(((plus - minus) / (2 * h) - jr.col(k)).norm(), kNumDiffTol) << w.transpose();
    }
    const Eigen::Matrix3d jl = SO3LeftJacobian(w);
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-6;
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(k) * h;
      const Eigen::Vector3d plus = LogSO3(ExpSO3(w + e) * ExpSO3(w).transpose());
      const Eigen::Vector3d minus = LogSO3(ExpSO3(w - e) * ExpSO3(w).transpose());
      EXPECT_LT(((plus - minus) / (2 * h) - jl.col(k)).norm(), kNumDiffTol);
    }
  }
}

TEST(So3Test, JacobianInversesAreInverses) {
  std::mt19937 rng(13);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d w = RandomRotationVector(rng, i < 50 ? 1e-7 : M_PI);
    EXPECT_LT(
        (SO3RightJacobian(w) * SO3RightJacobianInverse(w) - Eigen::Matrix3d::Identity()).norm(),
        1e-9);
    EXPECT_LT((SO3LeftJacobian(w) * SO3LeftJacobianInverse(w) - Eigen::Matrix3d::Identity()).norm(),
              1e-9);
  }
}

TEST(So3Test, LogJacobianMatchesNumericalDerivative) {
  // d Log(Exp(w) Exp(d)) / d d at d = 0 is Jr(w)^-1.
  std::mt19937 rng(17);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d w = RandomRotationVector(rng, 3.0);
    const Eigen::Matrix3d r = ExpSO3(w);
    const Eigen::Matrix3d expected = SO3RightJacobianInverse(w);
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-6;
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(k) * h;
      const Eigen::Vector3d d = (LogSO3(r * ExpSO3(e)) - LogSO3(r * ExpSO3(-e))) / (2.0 * h);
      EXPECT_LT((d - expected.col(k)).norm(), kNumDiffTol);
    }
  }
}

TEST(So3Test, CanonicalQuaternionAndAngle) {
  const Eigen::Quaterniond q(-0.5, 0.5, -0.5, 0.5);
  const Eigen::Quaterniond c = CanonicalQuaternion(q);
  EXPECT_GE(c.w(), 0.0);
  EXPECT_NEAR(AngleBetween(q, c), 0.0, 1e-12);
  const Eigen::Quaterniond half_turn(0.0, 0.0, -1.0, 0.0);
  EXPECT_GT(CanonicalQuaternion(half_turn).y(), 0.0);
  EXPECT_NEAR(AngleBetween(Eigen::Quaterniond::Identity(),
                           QuaternionFromRotationVector(Eigen::Vector3d(0, 0.3, 0))),
              0.3, 1e-14);
}

TEST(So3Test, RotationBetweenTakesOneDirectionOntoTheOther) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d a(n(rng), n(rng), n(rng)), b(n(rng), n(rng), n(rng));
    const Eigen::Quaterniond q = RotationBetween(a, 3.0 * b);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    EXPECT_LT((q * a.normalized() - b.normalized()).norm(), 1e-12);
    // The smallest such rotation: its angle is the angle between the directions, its axis
    // perpendicular to both.
    const Eigen::AngleAxisd aa(q);
    EXPECT_NEAR(aa.angle(), std::acos(a.normalized().dot(b.normalized())), 1e-9);
    EXPECT_NEAR(aa.axis().dot(a), 0.0, 1e-9);
  }
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  EXPECT_TRUE(RotationBetween(z, 2.0 * z).isApprox(Eigen::Quaterniond::Identity()));
  for (const Eigen::Vector3d& a : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 2, -3)}) {
    const Eigen::Quaterniond flip = RotationBetween(a, -a);
    EXPECT_LT((flip * a + a).norm(), 1e-12);
    EXPECT_NEAR(Eigen::AngleAxisd(flip).angle(), M_PI, 1e-12);
  }
}

}  // namespace
}  // namespace tcpcal
