// Z-Y-X Euler angles, the one Euler convention of the robot vendors tcpcal talks to:
//
//   R = Rz(a) * Ry(b) * Rx(c)        (rotating axes: a about z, then b about the new y, then c
//                                     about the newest x; equivalently c about the fixed x,
//                                     then b about the fixed y, then a about the fixed z)
//
// with Rz, Ry, Rx the elementary right-handed rotations. The vendors spell (a, b, c) as
//   KUKA      A, B, C       R = Rz(A) * Ry(B) * Rx(C)
//   Fanuc     W, P, R       R = Rz(R) * Ry(P) * Rx(W)    (the same matrix, letters reversed)
//   Yaskawa   Rx, Ry, Rz    R = Rz(Rz) * Ry(Ry) * Rx(Rx)
// (docs/conventions.md, docs/vendor-poses.md). Euler angles exist only at vendor I/O, so these
// functions take and return DEGREES; everything inside tcpcal is quaternions and radians.
//
// Ranges returned: a in (-180, 180], b in [-90, 90], c in (-180, 180].
//
// Gimbal lock (b = +-90 deg): only a - c (b = +90) or a + c (b = -90) is defined. We return
// c = 0 and put the whole rotation into a, so that nearby rotations give nearby angles instead
// of an arbitrary split. "At gimbal lock" means cos(b) < kGimbalLockCosine; the rotation this
// drops, 2 cos(b) |sin(c/2)|, is below twice that many radians (see the constant).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tcpcal {

// Below this cos(b) the (a, c) split is treated as undetermined. Two errors balance here: above
// it, a and c individually come from atan2 of entries of size cos(b), so a 1e-16 rounding in R
// moves each by ~1e-16 / cos(b) <= 1e-8 rad (while R itself stays exact, since c is solved
// after a); below it, forcing c = 0 changes the rotation by 2 cos(b) |sin(c/2)| <= 2e-8 rad
// (1e-6 deg, the last of the six decimals vendors print).
inline constexpr double kGimbalLockCosine = 1e-8;

// R = Rz(a) * Ry(b) * Rx(c) for abc_deg = (a, b, c) in degrees. Exact at multiples of 90 deg
// (the sines and cosines are reduced in degrees first, so cos(90 deg) is 0, not 6e-17).
Eigen::Matrix3d RotationFromEulerZyxDeg(const Eigen::Vector3d& abc_deg);
Eigen::Quaterniond QuaternionFromEulerZyxDeg(const Eigen::Vector3d& abc_deg);

// The inverse: (a, b, c) in degrees with the ranges and the gimbal-lock rule above.
// `rotation` must be a rotation matrix (CHECKed to 1e-6); a quaternion is normalised first.
// Method: a from the first column, then b and c from Rz(a)^T R = Ry(b) Rx(c) (the approach of
// Eigen's eulerAngles), so R is reproduced to rounding even close to gimbal lock.
Eigen::Vector3d EulerZyxDegFromRotation(const Eigen::Matrix3d& rotation);
Eigen::Vector3d EulerZyxDegFromQuaternion(const Eigen::Quaterniond& q);

}  // namespace tcpcal
