#include "tcpcal/geometry/so3.h"

#include <cmath>

#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

// Below this angle the closed forms lose digits to cancellation; the series to the shown order
// are exact to double precision there (next term ~ theta^4 / 720 < 1e-30).
constexpr double kSmallAngle = 1e-6;

}  // namespace

Eigen::Matrix3d Hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0.0, -w.z(), w.y(),  //
      w.z(), 0.0, -w.x(),   //
      -w.y(), w.x(), 0.0;
  return m;
}

Eigen::Quaterniond QuaternionFromRotationVector(const Eigen::Vector3d& rvec) {
  const double theta = rvec.norm();
  if (theta < kSmallAngle) {
    // sin(t/2)/t ~= 1/2 - t^2/48
    const Eigen::Vector3d v = rvec * (0.5 - theta * theta / 48.0);
    return Eigen::Quaterniond(1.0 - theta * theta / 8.0, v.x(), v.y(), v.z()).normalized();
  }
  const Eigen::Vector3d v = rvec * (std::sin(0.5 * theta) / theta);
  return Eigen::Quaterniond(std::cos(0.5 * theta), v.x(), v.y(), v.z());
}

Eigen::Vector3d RotationVectorFromQuaternion(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // the short way round: theta in [0, pi]
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < kSmallAngle) {
    // theta / sin(theta/2) ~= 2 (1 + s^2/6) for s = sin(theta/2) small; w ~= 1.
    return v * (2.0 / q.w()) * (1.0 + s * s / 6.0);
  }
  // atan2 of (sin, cos) keeps full precision near theta = pi where acos(w) would not.
  const double theta = 2.0 * std::atan2(s, q.w());
  return v * (theta / s);
}

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& rvec) {
  return QuaternionFromRotationVector(rvec).toRotationMatrix();
}

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& rotation) {
  TCPCAL_CHECK_MSG(
      (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <
              1e-6 &&
          rotation.determinant() > 0.0,
      "LogSO3 of a matrix that is not a rotation:\n"
          << rotation);
  return RotationVectorFromQuaternion(Eigen::Quaterniond(rotation));
}

Eigen::Matrix3d SO3RightJacobian(const Eigen::Vector3d& rvec) {
  const double theta = rvec.norm();
  const Eigen::Matrix3d w = Hat(rvec);
  if (theta < kSmallAngle) return Eigen::Matrix3d::Identity() - 0.5 * w + w * w / 6.0;
  const double t2 = theta * theta;
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(theta)) / t2 * w +
         (theta - std::sin(theta)) / (t2 * theta) * w * w;
}

Eigen::Matrix3d SO3LeftJacobian(const Eigen::Vector3d& rvec) { return SO3RightJacobian(-rvec); }

Eigen::Matrix3d SO3RightJacobianInverse(const Eigen::Vector3d& rvec) {
  const double theta = rvec.norm();
  const Eigen::Matrix3d w = Hat(rvec);
  if (theta < kSmallAngle) return Eigen::Matrix3d::Identity() + 0.5 * w + w * w / 12.0;
  const double t2 = theta * theta;
  // (1 + cos t) / sin t = cot(t/2), written so that it stays finite at t = pi.
  const double coeff = 1.0 / t2 - 1.0 / (2.0 * theta * std::tan(0.5 * theta));
  return Eigen::Matrix3d::Identity() + 0.5 * w + coeff * w * w;
}

Eigen::Matrix3d SO3LeftJacobianInverse(const Eigen::Vector3d& rvec) {
  return SO3RightJacobianInverse(-rvec);
}

double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return RotationVectorFromQuaternion(a.conjugate() * b).norm();
}

Eigen::Quaterniond CanonicalQuaternion(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  bool flip = q.w() < 0.0;
  if (q.w() == 0.0) {
    for (int i = 0; i < 3; ++i) {
      if (q.vec()[i] != 0.0) {
        flip = q.vec()[i] < 0.0;
        break;
      }
    }
  }
  if (flip) q.coeffs() = -q.coeffs();
  return q;
}

Eigen::Quaterniond RotationBetween(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  TCPCAL_CHECK_MSG(from.norm() > 0.0 && to.norm() > 0.0, "RotationBetween of a zero vector");
  const Eigen::Vector3d a = from.normalized(), b = to.normalized();
  const Eigen::Vector3d axis = a.cross(b);
  const double sin_angle = axis.norm(), cos_angle = a.dot(b);
  if (sin_angle > 1e-12) {
    return Eigen::Quaterniond(
        Eigen::AngleAxisd(std::atan2(sin_angle, cos_angle), axis / sin_angle));
  }
  if (cos_angle > 0.0) return Eigen::Quaterniond::Identity();
  // Opposite: about the unit axis most perpendicular to a.
  Eigen::Vector3d other = Eigen::Vector3d::Zero();
  Eigen::Index smallest = 0;
  a.cwiseAbs().minCoeff(&smallest);
  other[smallest] = 1.0;
  return Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, a.cross(other).normalized()));
}

}  // namespace tcpcal
