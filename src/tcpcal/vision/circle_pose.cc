#include "tcpcal/vision/circle_pose.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

#include "tcpcal/util/check.h"
#include "tcpcal/util/linear_algebra.h"
#include "tcpcal/vision/ellipse.h"

namespace tcpcal {
namespace {

// Eigen-decomposition of a cone's matrix scaled so that two eigenvalues are positive and one
// negative. Returns false for any other signature.
struct ConeEigen {
  Eigen::Vector3d lambda;   // ascending: lambda[0] < 0 < lambda[1] <= lambda[2]
  Eigen::Matrix3d vectors;  // columns
};

bool DecomposeCone(const Eigen::Matrix3d& conic, ConeEigen* out) {
  if (!conic.allFinite()) return false;
  Eigen::Matrix3d q = 0.5 * (conic + conic.transpose());
  const double scale = q.norm();
  if (!(scale > 0.0)) return false;
  q /= scale;
  SymmetricEigen<3> eig(q);
  Eigen::Vector3d l = eig.eigenvalues();
  Eigen::Matrix3d v = eig.eigenvectors();
  const int num_positive = (l.array() > 0.0).count();
  const int num_negative = (l.array() < 0.0).count();
  if (num_positive == 1 && num_negative == 2) {
    // Flip the sign: ascending order reverses.
    l = -l.reverse().eval();
    v = v.rowwise().reverse().eval();
  } else if (!(num_positive == 2 && num_negative == 1)) {
    return false;
  }
  // A rank-deficient "cone" (a pair of lines or planes) is not a conic of a circle.
  if (!(l[1] > 1e-12)) return false;
  out->lambda = l;
  out->vectors = v;
  return true;
}

Eigen::Vector2d Dehomogenize(const Eigen::Vector3d& x) { return x.head<2>() / x.z(); }

}  // namespace

Eigen::Matrix3d NormalizedConic(const Eigen::Matrix3d& conic_px, const Camera& camera) {
  const Eigen::Matrix3d k = camera.K();
  return k.transpose() * conic_px * k;
}

Eigen::Matrix3d PixelConic(const Eigen::Matrix3d& conic_xn, const Camera& camera) {
  const Eigen::Matrix3d k_inv = camera.K().inverse();
  return k_inv.transpose() * conic_xn * k_inv;
}

StatusOr<Eigen::Matrix3d> ProjectCircle(const Eigen::Vector3d& center_in_cam,
                                        const Eigen::Vector3d& normal_in_cam, double radius_mm) {
  TCPCAL_CHECK_MSG(radius_mm > 0.0, "radius_mm=" << radius_mm);
  TCPCAL_CHECK_MSG(std::abs(normal_in_cam.norm() - 1.0) < 1e-9, "normal not unit");
  // H maps the unit circle's points (cos t, sin t, 1) to the circle's 3-D points, which are also
  // their homogeneous image points: Q = H^-T diag(1, 1, -1) H^-1.
  const Eigen::Vector3d u = normal_in_cam.unitOrthogonal();
  const Eigen::Vector3d v = normal_in_cam.cross(u);
  Eigen::Matrix3d h;
  h << radius_mm * u, radius_mm * v, center_in_cam;
  Eigen::FullPivLU<Eigen::Matrix3d> lu(h);
  if (!(std::abs(normal_in_cam.dot(center_in_cam)) > 1e-9 * center_in_cam.norm()) ||
      !lu.isInvertible()) {
    return Degenerate("the circle's plane passes through the camera centre");
  }
  const Eigen::Matrix3d h_inv = lu.inverse();
  const Eigen::Matrix3d q =
      h_inv.transpose() * Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal() * h_inv;
  return Eigen::Matrix3d(0.5 * (q + q.transpose()));
}

StatusOr<Eigen::Matrix3d> ProjectSphere(const Eigen::Vector3d& center_in_cam, double radius_mm) {
  TCPCAL_CHECK_MSG(radius_mm > 0.0, "radius_mm=" << radius_mm);
  const double dist = center_in_cam.norm();
  if (!(dist > radius_mm)) return OutOfRange("the camera centre is inside the sphere");
  const Eigen::Vector3d s = center_in_cam / dist;
  const double cos2 = 1.0 - (radius_mm / dist) * (radius_mm / dist);
  return Eigen::Matrix3d(s * s.transpose() - cos2 * Eigen::Matrix3d::Identity());
}

StatusOr<std::array<DiskPoseCandidate, 2>> DiskPosesFromConic(const Eigen::Matrix3d& conic_xn,
                                                              double radius_mm) {
  TCPCAL_CHECK_MSG(radius_mm >= 0.0, "radius_mm=" << radius_mm);
  ConeEigen cone;
  if (!DecomposeCone(conic_xn, &cone)) {
    return Degenerate("conic does not have the signature of a circle's cone");
  }
  // Eigenbasis names of the header: l1 >= l2 > 0 > l3.
  const double l1 = cone.lambda[2], l2 = cone.lambda[1], l3 = cone.lambda[0];
  const Eigen::Vector3d e1 = cone.vectors.col(2), e3 = cone.vectors.col(0);
  const double a = std::sqrt(std::max(l1 - l2, 0.0));
  const double b = std::sqrt(l2 - l3);
  Eigen::Matrix3d q = 0.5 * (conic_xn + conic_xn.transpose());
  q /= q.norm();

  std::array<DiskPoseCandidate, 2> out;
  for (int k = 0; k < 2; ++k) {
    const double sign = k == 0 ? 1.0 : -1.0;
    // Plane n_u . P = 1 meets the cone where l2 |P|^2 + (m_u . P) = 0: a sphere of centre
    // S = -m_u / (2 l2); the circle's centre is S projected onto the plane.
    const Eigen::Vector3d n_u = a * e1 + sign * b * e3;
    const Eigen::Vector3d m_u = a * e1 - sign * b * e3;
    const Eigen::Vector3d s = -m_u / (2.0 * l2);
    const double n2 = n_u.squaredNorm();
    const double offset = (1.0 - n_u.dot(s)) / n2;
    Eigen::Vector3d center = s + offset * n_u;
    const double r1_sq = s.squaredNorm() - offset * offset * n2;
    if (!(r1_sq > 0.0) || !(std::abs(center.z()) > 0.0)) {
      return Degenerate("conic gives no real circle (radius^2 " + std::to_string(r1_sq) + ")");
    }
    if (center.z() < 0.0) center = -center;  // k -> -k: the same cone, the circle in front
    DiskPoseCandidate& c = out[k];
    c.normal_in_cam = n_u.normalized();
    if (c.normal_in_cam.dot(center) > 0.0) c.normal_in_cam = -c.normal_in_cam;
    // The pole of the vanishing line: the image of the centre, independent of the radius.
    const Eigen::Vector3d pole = q.inverse() * c.normal_in_cam;
    c.center_xn = Dehomogenize(pole);
    c.center_dir_in_cam = center.normalized();
    if (radius_mm > 0.0) c.center_in_cam = center * (radius_mm / std::sqrt(r1_sq));
  }
  return out;
}

int ChooseDiskPoseByNormal(const std::array<DiskPoseCandidate, 2>& candidates,
                           const Eigen::Vector3d& approx_normal_in_cam) {
  TCPCAL_CHECK_MSG(approx_normal_in_cam.norm() > 0.0, "zero approximate normal");
  const Eigen::Vector3d n = approx_normal_in_cam.normalized();
  return std::abs(candidates[1].normal_in_cam.dot(n)) > std::abs(candidates[0].normal_in_cam.dot(n))
             ? 1
             : 0;
}

StereoDiskChoice ChooseDiskPosesByStereo(const std::array<DiskPoseCandidate, 2>& left,
                                         const std::array<DiskPoseCandidate, 2>& right,
                                         const Rigid3& right_from_left) {
  const Eigen::Matrix3d left_from_right = right_from_left.RotationMatrix().transpose();
  std::array<double, 4> angle;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      const double c =
          std::abs(left[i].normal_in_cam.dot(left_from_right * right[j].normal_in_cam));
      angle[2 * i + j] = std::acos(std::min(c, 1.0));
    }
  }
  int best = 0;
  for (int k = 1; k < 4; ++k) {
    if (angle[k] < angle[best]) best = k;
  }
  double runner_up = M_PI;
  for (int k = 0; k < 4; ++k) {
    if (k != best) runner_up = std::min(runner_up, angle[k]);
  }
  return StereoDiskChoice{best / 2, best % 2, angle[best], runner_up};
}

StatusOr<SphereCentre> SphereCentreFromConic(const Eigen::Matrix3d& conic_xn, double radius_mm) {
  TCPCAL_CHECK_MSG(radius_mm >= 0.0, "radius_mm=" << radius_mm);
  ConeEigen cone;
  if (!DecomposeCone(conic_xn, &cone)) {
    return Degenerate("conic does not have the signature of a sphere's outline cone");
  }
  // Scaled as s s^T - cos^2 I would be after the sign flip of DecomposeCone: -Q has one positive
  // eigenvalue sin^2 (along s) and two at -cos^2. DecomposeCone made the odd one negative.
  const double l_odd = -cone.lambda[0];
  const double l_pair = 0.5 * (cone.lambda[1] + cone.lambda[2]);
  Eigen::Vector3d s = cone.vectors.col(0);
  if (s.z() < 0.0) s = -s;
  if (!(s.z() > 0.0)) return Degenerate("sphere outline axis lies in the image plane");
  SphereCentre out;
  out.center_xn = Dehomogenize(s);
  out.center_dir_in_cam = s.normalized();
  out.half_angle_rad = std::atan(std::sqrt(l_odd / l_pair));
  out.pair_eigenvalue_mismatch = std::abs(cone.lambda[2] - cone.lambda[1]) / l_pair;
  if (radius_mm > 0.0) out.center_in_cam = s * (radius_mm / std::sin(out.half_angle_rad));
  return out;
}

Eigen::Vector3d TiltedNormal(const Eigen::Vector3d& center_in_cam, double tilt_rad) {
  const Eigen::Vector3d dir = center_in_cam.normalized();
  Eigen::Vector3d axis = dir.cross(Eigen::Vector3d::UnitY());
  if (axis.norm() < 1e-9) axis = Eigen::Vector3d::UnitX();
  return Eigen::AngleAxisd(tilt_rad, axis.normalized()) * (-dir);
}

Eigen::Vector2d PixelFromNormalized(const Camera& camera, const Eigen::Vector2d& xn) {
  const Eigen::Vector2d xd = camera.Distort(xn);
  return Eigen::Vector2d(camera.fx * xd.x() + camera.cx, camera.fy * xd.y() + camera.cy);
}

StatusOr<Eigen::Vector2d> DiskBiasPx(const Camera& camera, const Eigen::Vector3d& center_in_cam,
                                     const Eigen::Vector3d& normal_in_cam, double radius_mm) {
  if (!(center_in_cam.z() > 0.0)) return OutOfRange("the disk is behind the camera");
  const StatusOr<Eigen::Matrix3d> q = ProjectCircle(center_in_cam, normal_in_cam, radius_mm);
  if (!q.ok()) return q.status();
  const StatusOr<Ellipse> e = EllipseFromConic(*q);
  if (!e.ok()) return OutOfRange("the disk does not image as an ellipse: " + e.status().message());
  return Eigen::Vector2d(PixelFromNormalized(camera, e->center) -
                         PixelFromNormalized(camera, Dehomogenize(center_in_cam)));
}

StatusOr<Eigen::Vector2d> SphereBiasPx(const Camera& camera, const Eigen::Vector3d& center_in_cam,
                                       double radius_mm) {
  if (!(center_in_cam.z() > 0.0)) return OutOfRange("the sphere is behind the camera");
  const StatusOr<Eigen::Matrix3d> q = ProjectSphere(center_in_cam, radius_mm);
  if (!q.ok()) return q.status();
  const StatusOr<Ellipse> e = EllipseFromConic(*q);
  if (!e.ok()) {
    return OutOfRange("the sphere does not image as an ellipse: " + e.status().message());
  }
  return Eigen::Vector2d(PixelFromNormalized(camera, e->center) -
                         PixelFromNormalized(camera, Dehomogenize(center_in_cam)));
}

}  // namespace tcpcal
