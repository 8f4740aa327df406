#include "tcpcal/geometry/rigid3.h"

#include <cmath>
#include <sstream>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/linear_algebra.h"

namespace tcpcal {

Rigid3::Rigid3(const Eigen::Quaterniond& q, const Eigen::Vector3d& t)
    : rotation(q), translation(t) {
  TCPCAL_CHECK_MSG(std::abs(q.norm() - 1.0) < 1e-6, "quaternion norm " << q.norm());
  rotation.normalize();
}

StatusOr<Rigid3> Rigid3::FromRotationMatrix(const Eigen::Matrix3d& r, const Eigen::Vector3d& t,
                                            double tolerance) {
  if (!r.allFinite() || !t.allFinite())
    return InvalidArgument("rotation or translation not finite");
  const double err = OrthonormalityError(r);
  if (err > tolerance) {
    std::ostringstream os;
    os << "matrix is not orthonormal: max |R^T R - I| = " << err << " > " << tolerance;
    return InvalidArgument(os.str());
  }
  if (r.determinant() < 0.0) return InvalidArgument("matrix is a reflection (det = -1)");
  // Within the tolerance, the quaternion of the fitted rotation is the faithful reading.
  return Rigid3(Eigen::Quaterniond(FitToRotation(r)).normalized(), t);
}

Rigid3 Rigid3::FromRotationVector(const Eigen::Vector3d& rvec, const Eigen::Vector3d& t) {
  return Rigid3(QuaternionFromRotationVector(rvec), t);
}

Eigen::Matrix4d Rigid3::ToMatrix4d() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = RotationMatrix();
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Eigen::Vector3d Rigid3::RotationVector() const { return RotationVectorFromQuaternion(rotation); }

Rigid3 Rigid3::Inverse() const {
  const Eigen::Quaterniond inv = rotation.conjugate();
  return Rigid3(inv, -(inv * translation));
}

Rigid3 Rigid3::operator*(const Rigid3& b_from_a) const {
  Rigid3 out;
  out.rotation = (rotation * b_from_a.rotation).normalized();
  out.translation = rotation * b_from_a.translation + translation;
  return out;
}

Eigen::Matrix3d FitToRotation(const Eigen::Matrix3d& m) {
  TCPCAL_CHECK_MSG(m.allFinite(), "FitToRotation of a non-finite matrix");
  const SingularValues<3, 3> svd(m);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  // Without this the "nearest orthogonal matrix" of a noisy reflection-like input is a
  // reflection, which is no rotation at all.
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

double OrthonormalityError(const Eigen::Matrix3d& m) {
  return (m.transpose() * m - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
}

double RotationDistance(const Rigid3& a, const Rigid3& b) {
  return AngleBetween(a.rotation, b.rotation);
}

double TranslationDistance(const Rigid3& a, const Rigid3& b) {
  return (a.translation - b.translation).norm();
}

}  // namespace tcpcal
