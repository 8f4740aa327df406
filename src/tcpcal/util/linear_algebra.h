// The two dense decompositions tcpcal's estimators use, compiled once. Eigen's
// SelfAdjointEigenSolver and JacobiSVD are templates that every translation unit using them
// instantiates again, for each size, through their Householder sequences: ~8-10 s of compile
// time per file and size, even for a 2x2 matrix (docs/architecture.md, "Build time"). Here each
// is instantiated once, for dynamic sizes, in linear_algebra.cc, behind small fixed-size
// wrappers with the accessors of Eigen's own classes.
#pragma once

#include <Eigen/Core>

namespace tcpcal {

// Eigen's SelfAdjointEigenSolver on a square matrix (its lower triangle is read): eigenvalues
// ascending, unit eigenvectors as the columns of `vectors`. False when it does not converge.
bool DecomposeSymmetric(const Eigen::MatrixXd& m, Eigen::VectorXd* values,
                        Eigen::MatrixXd* vectors);

// Eigen's JacobiSVD of an R x C matrix: singular values descending, thin U (R x k) and thin V
// (C x k), k = min(R, C).
void DecomposeSingularValues(const Eigen::MatrixXd& m, Eigen::VectorXd* singular_values,
                             Eigen::MatrixXd* u, Eigen::MatrixXd* v);

// The eigen-decomposition of a symmetric N x N matrix (N may be Eigen::Dynamic), read from its
// lower triangle: eigenvalues() ascending, eigenvectors() their unit columns, info()
// Eigen::NoConvergence when the iteration failed.
template <int N>
class SymmetricEigen {
 public:
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;

  explicit SymmetricEigen(const Matrix& m) {
    Eigen::VectorXd values;
    Eigen::MatrixXd vectors;
    ok_ = DecomposeSymmetric(m, &values, &vectors);
    values_ = values;
    vectors_ = vectors;
  }
  const Vector& eigenvalues() const { return values_; }
  const Matrix& eigenvectors() const { return vectors_; }
  Eigen::ComputationInfo info() const { return ok_ ? Eigen::Success : Eigen::NoConvergence; }

 private:
  Vector values_;
  Matrix vectors_;
  bool ok_ = false;
};

// The thin singular value decomposition m = U diag(s) V^T of an R x C matrix (either may be
// Eigen::Dynamic), s descending.
template <int R, int C>
class SingularValues {
 public:
  static constexpr int K = (R == Eigen::Dynamic || C == Eigen::Dynamic) ? Eigen::Dynamic
                           : R < C                                      ? R
                                                                        : C;
  using Input = Eigen::Matrix<double, R, C>;

  explicit SingularValues(const Input& m) {
    Eigen::VectorXd s;
    Eigen::MatrixXd u, v;
    DecomposeSingularValues(m, &s, &u, &v);
    s_ = s;
    u_ = u;
    v_ = v;
  }
  const Eigen::Matrix<double, K, 1>& singularValues() const { return s_; }
  const Eigen::Matrix<double, R, K>& matrixU() const { return u_; }
  const Eigen::Matrix<double, C, K>& matrixV() const { return v_; }

  // The least-squares, minimum-norm solution of m x = b: V diag(1/s) U^T b, with the singular
  // values below k * machine epsilon * s_max taken as zero (Eigen's JacobiSVD::solve default).
  Eigen::Matrix<double, C, 1> solve(const Eigen::Matrix<double, R, 1>& b) const {
    const double threshold = static_cast<double>(s_.size()) * Eigen::NumTraits<double>::epsilon() *
                             (s_.size() > 0 ? s_[0] : 0.0);
    Eigen::Matrix<double, K, 1> y = u_.transpose() * b;
    for (Eigen::Index i = 0; i < s_.size(); ++i) y[i] = s_[i] > threshold ? y[i] / s_[i] : 0.0;
    return v_ * y;
  }

 private:
  Eigen::Matrix<double, K, 1> s_;
  Eigen::Matrix<double, R, K> u_;
  Eigen::Matrix<double, C, K> v_;
};

}  // namespace tcpcal
