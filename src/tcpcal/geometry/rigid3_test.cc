#include "tcpcal/geometry/rigid3.h"

#include <gtest/gtest.h>

#include <random>

#include "tcpcal/geometry/so3.h"

namespace tcpcal {
namespace {

Rigid3 RandomRigid(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Rigid3::FromRotationVector(Eigen::Vector3d(n(rng), n(rng), n(rng)),
                                    100.0 * Eigen::Vector3d(n(rng), n(rng), n(rng)));
}

TEST(Rigid3Test, ComposeInverseApply) {
  std::mt19937 rng(3);
  for (int i = 0; i < 1000; ++i) {
    const Rigid3 b_from_a = RandomRigid(rng), c_from_b = RandomRigid(rng);
    const Eigen::Vector3d p_in_a(10, -20, 30);
    const Rigid3 c_from_a = c_from_b * b_from_a;
    EXPECT_LT((c_from_a * p_in_a - c_from_b * (b_from_a * p_in_a)).norm(), 1e-10);
    EXPECT_LT((b_from_a.Inverse() * (b_from_a * p_in_a) - p_in_a).norm(), 1e-10);
    EXPECT_LT((c_from_a.ToMatrix4d() - c_from_b.ToMatrix4d() * b_from_a.ToMatrix4d()).norm(), 1e-9);
  }
}

TEST(Rigid3Test, CheckingConstructorRejectsNonRotations) {
  const Eigen::Vector3d t(1, 2, 3);
  EXPECT_TRUE(Rigid3::FromRotationMatrix(Eigen::Matrix3d::Identity(), t).ok());
  Eigen::Matrix3d scaled = 1.01 * Eigen::Matrix3d::Identity();
  auto bad = Rigid3::FromRotationMatrix(scaled, t);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("not orthonormal"), std::string::npos);
  Eigen::Matrix3d reflection = Eigen::Matrix3d::Identity();
  reflection(2, 2) = -1;
  auto refl = Rigid3::FromRotationMatrix(reflection, t);
  ASSERT_FALSE(refl.ok());
  EXPECT_NE(refl.status().message().find("reflection"), std::string::npos);
}

TEST(Rigid3Test, FitToRotationProjectsRoundedMatrices) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Matrix3d r = ExpSO3(Eigen::Vector3d(n(rng), n(rng), n(rng)));
    // Rounded to six decimals, as a robot file prints it.
    const Eigen::Matrix3d rounded = (r * 1e6).array().round() / 1e6;
    const Eigen::Matrix3d fitted = FitToRotation(rounded);
    EXPECT_LT(OrthonormalityError(fitted), 1e-14);
    EXPECT_NEAR(fitted.determinant(), 1.0, 1e-14);
    EXPECT_LT((fitted - r).cwiseAbs().maxCoeff(), 1e-6);
  }
  // A near-reflection projects onto a rotation, not a reflection.
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m(2, 2) = -1e-3;
  EXPECT_NEAR(FitToRotation(m).determinant(), 1.0, 1e-12);
}

TEST(Rigid3Test, DistancesSeparateRotationAndTranslation) {
  const Rigid3 a = Rigid3::FromRotationVector(Eigen::Vector3d(0, 0, 0.1), Eigen::Vector3d(1, 0, 0));
  const Rigid3 b = Rigid3::FromRotationVector(Eigen::Vector3d(0, 0, 0.3), Eigen::Vector3d(1, 3, 4));
  EXPECT_NEAR(RotationDistance(a, b), 0.2, 1e-14);
  EXPECT_NEAR(TranslationDistance(a, b), 5.0, 1e-14);
}

TEST(Rigid3DeathTest, NonUnitQuaternionIsAProgrammerError) {
  EXPECT_DEATH(Rigid3(Eigen::Quaterniond(2, 0, 0, 0), Eigen::Vector3d::Zero()), "quaternion norm");
}

}  // namespace
}  // namespace tcpcal
