#include "tcpcal/geometry/euler.h"

#include <cmath>

#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

// sin and cos of an angle in degrees, reduced to [-45, 45] deg in degrees before converting,
// so that multiples of 90 deg give exact 0 and +-1: a pasted B = 90 is then exactly at gimbal
// lock instead of 6e-17 away from it.
void SinCosDeg(double deg, double* s, double* c) {
  TCPCAL_CHECK_MSG(std::isfinite(deg), "angle " << deg << " deg is not finite");
  const double quadrant = std::round(deg / 90.0);
  const double r = (deg - 90.0 * quadrant) * kDegToRad;
  const double sr = std::sin(r);
  const double cr = std::cos(r);
  double k = std::fmod(quadrant, 4.0);
  if (k < 0.0) k += 4.0;
  if (k == 0.0) {
    *s = sr, *c = cr;
  } else if (k == 1.0) {
    *s = cr, *c = -sr;
  } else if (k == 2.0) {
    *s = -sr, *c = -cr;
  } else {
    *s = -cr, *c = sr;
  }
}

// Radians to degrees in (-180, 180], without negative zeros (they would print as -0.000000).
double ToDegreesHalfOpen(double rad) {
  double deg = rad / kDegToRad;
  if (deg <= -180.0) deg += 360.0;
  return deg + 0.0;
}

}  // namespace

Eigen::Matrix3d RotationFromEulerZyxDeg(const Eigen::Vector3d& abc_deg) {
  double sa, ca, sb, cb, sc, cc;
  SinCosDeg(abc_deg[0], &sa, &ca);
  SinCosDeg(abc_deg[1], &sb, &cb);
  SinCosDeg(abc_deg[2], &sc, &cc);
  Eigen::Matrix3d r;
  r << ca * cb, ca * sb * sc - sa * cc, ca * sb * cc + sa * sc,  //
      sa * cb, sa * sb * sc + ca * cc, sa * sb * cc - ca * sc,   //
      -sb, cb * sc, cb * cc;
  return r;
}

Eigen::Quaterniond QuaternionFromEulerZyxDeg(const Eigen::Vector3d& abc_deg) {
  double sa, ca, sb, cb, sc, cc;
  SinCosDeg(0.5 * abc_deg[0], &sa, &ca);
  SinCosDeg(0.5 * abc_deg[1], &sb, &cb);
  SinCosDeg(0.5 * abc_deg[2], &sc, &cc);
  const Eigen::Quaterniond qz(ca, 0.0, 0.0, sa);
  const Eigen::Quaterniond qy(cb, 0.0, sb, 0.0);
  const Eigen::Quaterniond qx(cc, sc, 0.0, 0.0);
  return (qz * qy * qx).normalized();
}

Eigen::Vector3d EulerZyxDegFromRotation(const Eigen::Matrix3d& r) {
  TCPCAL_CHECK_MSG(r.allFinite() && OrthonormalityError(r) < 1e-6 && r.determinant() > 0.0,
                   "EulerZyxDegFromRotation of a matrix that is not a rotation:\n"
                       << r);
  // The first column is (cos a cos b, sin a cos b, -sin b): its xy length is cos b >= 0.
  const double cos_b = std::hypot(r(0, 0), r(1, 0));
  const bool gimbal_lock = cos_b < kGimbalLockCosine;
  // At gimbal lock with c = 0, column 2 is (-sin a, cos a, 0) for either sign of b.
  const double a = gimbal_lock ? std::atan2(-r(0, 1), r(1, 1)) : std::atan2(r(1, 0), r(0, 0));
  const double b = std::atan2(-r(2, 0), cos_b);
  double c = 0.0;
  if (!gimbal_lock) {
    // Solving c from M = Rz(a)^T R = Ry(b) Rx(c), whose (1,1), (1,2) are (cos c, -sin c), uses
    // entries of size 1 whatever b is, and makes Rz(a) Ry(b) Rx(c) reproduce R even where a
    // itself is poorly conditioned (cos b small).
    const double sa = std::sin(a);
    const double ca = std::cos(a);
    const double m11 = -sa * r(0, 1) + ca * r(1, 1);
    const double m12 = -sa * r(0, 2) + ca * r(1, 2);
    c = std::atan2(-m12, m11);
  }
  return {ToDegreesHalfOpen(a), ToDegreesHalfOpen(b), ToDegreesHalfOpen(c)};
}

Eigen::Vector3d EulerZyxDegFromQuaternion(const Eigen::Quaterniond& q) {
  TCPCAL_CHECK_MSG(q.coeffs().allFinite() && q.norm() > 0.5,
                   "EulerZyxDegFromQuaternion of a non-unit quaternion, norm " << q.norm());
  return EulerZyxDegFromRotation(q.normalized().toRotationMatrix());
}

}  // namespace tcpcal
