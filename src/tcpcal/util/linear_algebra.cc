#include "tcpcal/util/linear_algebra.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <limits>

#include "tcpcal/util/check.h"

namespace tcpcal {

bool DecomposeSymmetric(const Eigen::MatrixXd& m, Eigen::VectorXd* values,
                        Eigen::MatrixXd* vectors) {
  TCPCAL_CHECK(m.rows() == m.cols());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(m);
  if (eig.info() != Eigen::Success) {
    values->setConstant(m.rows(), std::numeric_limits<double>::quiet_NaN());
    vectors->setConstant(m.rows(), m.cols(), std::numeric_limits<double>::quiet_NaN());
    return false;
  }
  *values = eig.eigenvalues();
  *vectors = eig.eigenvectors();
  return true;
}

void DecomposeSingularValues(const Eigen::MatrixXd& m, Eigen::VectorXd* singular_values,
                             Eigen::MatrixXd* u, Eigen::MatrixXd* v) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeThinU | Eigen::ComputeThinV);
  *singular_values = svd.singularValues();
  *u = svd.matrixU();
  *v = svd.matrixV();
}

}  // namespace tcpcal
