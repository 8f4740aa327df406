// SO(3): the exponential and logarithm maps between rotation vectors (axis * angle, rad) and
// rotation matrices, with their Jacobians. Conventions follow Sola, Deray & Atchuthan,
// "A micro Lie theory for state estimation in robotics" (arXiv:1812.01537), eqs. 143-146:
//   Exp(w + dw) ~= Exp(w) * Exp(Jr(w) * dw)      (right Jacobian)
//   Exp(w + dw) ~= Exp(Jl(w) * dw) * Exp(w)      (left Jacobian, Jl(w) = Jr(-w))
//   Log(Exp(w) * Exp(d)) ~= w + Jr(w)^-1 * d
// Near theta = 0 every function switches to its Taylor series, so none divides by zero.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tcpcal {

// [w]x, the skew-symmetric matrix with Hat(a) * b = a.cross(b).
Eigen::Matrix3d Hat(const Eigen::Vector3d& w);

// R = Exp(rvec). rvec is a rotation vector in radians.
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& rvec);

// rvec = Log(R) with |rvec| in [0, pi]. At exactly pi the sign of the axis is ambiguous; this
// returns the one Eigen's quaternion conversion gives (vendor I/O canonicalises further).
// R must be a rotation (CHECKed to 1e-6).
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& rotation);

Eigen::Matrix3d SO3RightJacobian(const Eigen::Vector3d& rvec);
Eigen::Matrix3d SO3LeftJacobian(const Eigen::Vector3d& rvec);
Eigen::Matrix3d SO3RightJacobianInverse(const Eigen::Vector3d& rvec);
Eigen::Matrix3d SO3LeftJacobianInverse(const Eigen::Vector3d& rvec);

// Quaternion <-> rotation vector, the same maps in quaternion form.
Eigen::Quaterniond QuaternionFromRotationVector(const Eigen::Vector3d& rvec);
Eigen::Vector3d RotationVectorFromQuaternion(const Eigen::Quaterniond& q);

// The angle (rad, in [0, pi]) of the rotation that takes a to b.
double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

// The quaternion of the same rotation with w >= 0 (and, when w == 0, the first non-zero of
// x, y, z positive), so that equal rotations print equally.
Eigen::Quaterniond CanonicalQuaternion(const Eigen::Quaterniond& q);

// The smallest rotation taking the direction of `from` onto the direction of `to` (both
// non-zero, CHECKed): angle atan2(|a x b|, a.b) about a x b for the unit a, b; for opposite
// directions a half turn about an axis perpendicular to `from`.
Eigen::Quaterniond RotationBetween(const Eigen::Vector3d& from, const Eigen::Vector3d& to);

}  // namespace tcpcal
