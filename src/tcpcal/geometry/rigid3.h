// A rigid transform target_from_source: p_in_target = target_from_source * p_in_source
// = R * p_in_source + t. Names cancel left to right:
//   p_in_base = base_from_flange * flange_from_tool * p_in_tool.
// Translations are in millimetres throughout tcpcal (docs/conventions.md).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tcpcal/util/status.h"

namespace tcpcal {

// How far from orthonormal a matrix read from a file may be and still count as a rotation.
// Robot and calibration files print six decimals, so |R^T R - I| reaches a few 1e-6.
inline constexpr double kRotationFileTolerance = 1e-5;

struct Rigid3 {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // unit, any sign
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();         // mm

  Rigid3() = default;
  // CHECKs that |q| is 1 to 1e-6 (a programmer error otherwise), then normalises it exactly.
  Rigid3(const Eigen::Quaterniond& q, const Eigen::Vector3d& t);

  // Checking constructor for data: fails (kInvalidArgument) unless `r` is orthonormal with
  // det +1 within `tolerance` (max abs entry of R^T R - I). Use FitToRotation() first for
  // rounded matrices when projecting them is what the user wants.
  static StatusOr<Rigid3> FromRotationMatrix(const Eigen::Matrix3d& r, const Eigen::Vector3d& t,
                                             double tolerance = kRotationFileTolerance);
  // From a rotation vector (rad) and a translation (mm).
  static Rigid3 FromRotationVector(const Eigen::Vector3d& rvec, const Eigen::Vector3d& t);
  static Rigid3 Translation(const Eigen::Vector3d& t) {
    return Rigid3(Eigen::Quaterniond::Identity(), t);
  }

  Eigen::Matrix3d RotationMatrix() const { return rotation.toRotationMatrix(); }
  Eigen::Matrix4d ToMatrix4d() const;
  Eigen::Vector3d RotationVector() const;

  Rigid3 Inverse() const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& p_in_source) const {
    return rotation * p_in_source + translation;
  }
  // (c_from_b * b_from_a) = c_from_a
  Rigid3 operator*(const Rigid3& b_from_a) const;
};

// The nearest rotation matrix (Frobenius norm) to m, by SVD with the det = +1 fix
// (Umeyama 1991, eq. 39; Sophus fitToSO3). CHECKs m is finite.
Eigen::Matrix3d FitToRotation(const Eigen::Matrix3d& m);

// max |R^T R - I| entry: how far m is from orthonormal.
double OrthonormalityError(const Eigen::Matrix3d& m);

// Rotation angle (rad) and translation distance (mm) between two transforms: the two separate
// tolerances every comparison with ground truth uses.
double RotationDistance(const Rigid3& a, const Rigid3& b);
double TranslationDistance(const Rigid3& a, const Rigid3& b);

}  // namespace tcpcal
