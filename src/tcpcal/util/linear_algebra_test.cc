#include "tcpcal/util/linear_algebra.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <random>

namespace tcpcal {
namespace {

Eigen::MatrixXd RandomMatrix(int rows, int cols, std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) m(r, c) = n(*rng);
  return m;
}

template <int N>
void ExpectDecomposes(const Eigen::Matrix<double, N, N>& m) {
  const SymmetricEigen<N> eig(m);
  ASSERT_EQ(eig.info(), Eigen::Success);
  const auto& v = eig.eigenvectors();
  const auto& d = eig.eigenvalues();
  const int n = static_cast<int>(m.rows());
  EXPECT_LT((v * d.asDiagonal() * v.transpose() - m).norm(), 1e-12 * (1.0 + m.norm()));
  EXPECT_LT((v.transpose() * v - Eigen::MatrixXd::Identity(n, n)).norm(), 1e-12);
  for (int k = 1; k < n; ++k) EXPECT_LE(d[k - 1], d[k]);
}

TEST(SymmetricEigen, DecomposesFixedAndDynamicSizes) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::MatrixXd a2 = RandomMatrix(2, 2, &rng), a3 = RandomMatrix(3, 3, &rng),
                          a9 = RandomMatrix(9, 9, &rng), a7 = RandomMatrix(7, 7, &rng);
    ExpectDecomposes<2>(a2 + a2.transpose());
    ExpectDecomposes<3>(a3 * a3.transpose());
    ExpectDecomposes<9>(a9 + a9.transpose());
    ExpectDecomposes<Eigen::Dynamic>(a7 * a7.transpose());
  }
}

TEST(SymmetricEigen, KnownSpectrumAndTheLowerTriangle) {
  Eigen::Matrix3d m;
  m << 2, 0, 0, 0, 3, 0, 0, 0, 1;
  const SymmetricEigen<3> eig(m);
  EXPECT_TRUE(eig.eigenvalues().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_NEAR(std::abs(eig.eigenvectors().col(0).z()), 1.0, 1e-15);
  // Like Eigen's solver, only the lower triangle is read.
  Eigen::Matrix2d lower;
  lower << 1, 100, 0.5, 1;
  const SymmetricEigen<2> l(lower);
  EXPECT_TRUE(l.eigenvalues().isApprox(Eigen::Vector2d(0.5, 1.5)));
}

TEST(SingularValues, ThinDecompositionOfTallWideAndSquare) {
  std::mt19937 rng(5);
  const Eigen::Matrix<double, 4, 3> tall = RandomMatrix(4, 3, &rng);
  const SingularValues<4, 3> t(tall);
  EXPECT_LT((t.matrixU() * t.singularValues().asDiagonal() * t.matrixV().transpose() - tall).norm(),
            1e-12);
  EXPECT_LT((t.matrixU().transpose() * t.matrixU() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_GE(t.singularValues()[0], t.singularValues()[1]);
  EXPECT_GE(t.singularValues()[1], t.singularValues()[2]);

  const Eigen::Matrix3d square = RandomMatrix(3, 3, &rng);
  const SingularValues<3, 3> s(square);
  EXPECT_LT(
      (s.matrixU() * s.singularValues().asDiagonal() * s.matrixV().transpose() - square).norm(),
      1e-12);
  EXPECT_NEAR(std::abs(s.matrixU().determinant()), 1.0, 1e-12);

  const Eigen::MatrixXd wide = RandomMatrix(5, 8, &rng);
  const SingularValues<Eigen::Dynamic, Eigen::Dynamic> w(wide);
  EXPECT_EQ(w.matrixU().cols(), 5);
  EXPECT_EQ(w.matrixV().rows(), 8);
  EXPECT_LT((w.matrixU() * w.singularValues().asDiagonal() * w.matrixV().transpose() - wide).norm(),
            1e-12);
}

TEST(SingularValues, SolvesLeastSquaresWithTheMinimumNorm) {
  std::mt19937 rng(9);
  const Eigen::Matrix<double, 4, 3> a = RandomMatrix(4, 3, &rng);
  const Eigen::Vector4d b = RandomMatrix(4, 1, &rng);
  const Eigen::Vector3d x = SingularValues<4, 3>(a).solve(b);
  // The normal equations hold at the least-squares solution.
  EXPECT_LT((a.transpose() * (a * x - b)).norm(), 1e-12);
  // Rank 1: the minimum-norm solution lies in the row space.
  Eigen::Matrix2d r1;
  r1 << 1, 1, 1, 1;
  const Eigen::Vector2d y = SingularValues<2, 2>(r1).solve(Eigen::Vector2d(2, 2));
  EXPECT_TRUE(y.isApprox(Eigen::Vector2d(1, 1), 1e-12));
}

TEST(SingularValues, RankDeficiencyShowsInTheLastValue) {
  Eigen::Matrix3d m;
  m << 1, 2, 3, 2, 4, 6, 1, 0, 1;  // row 2 = 2 * row 1
  const SingularValues<3, 3> s(m);
  EXPECT_LT(s.singularValues()[2], 1e-14 * s.singularValues()[0]);
  // The null vector is the last column of V.
  EXPECT_LT((m * s.matrixV().col(2)).norm(), 1e-13);
}

}  // namespace
}  // namespace tcpcal
