#include "tcpcal/camera/triangulation.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <sstream>

#include "tcpcal/util/check.h"
#include "tcpcal/util/linear_algebra.h"

namespace tcpcal {
namespace {

struct UndistortedPair {
  Eigen::Vector2d xn_left;
  Eigen::Vector2d xn_right;
};

Status Prefixed(const std::string& prefix, const Status& status) {
  return Status(status.code(), prefix + status.message());
}

double AngleBetweenVectors(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

StatusOr<UndistortedPair> UndistortPair(const StereoRig& rig, const Eigen::Vector2d& uv_left,
                                        const Eigen::Vector2d& uv_right,
                                        const TriangulationOptions& options) {
  const StatusOr<Eigen::Vector2d> left = rig.left.Undistort(uv_left, options.undistort);
  if (!left.ok()) return Prefixed("left camera: ", left.status());
  const StatusOr<Eigen::Vector2d> right = rig.right.Undistort(uv_right, options.undistort);
  if (!right.ok()) return Prefixed("right camera: ", right.status());
  UndistortedPair pair{*left, *right};
  // Parallel rays are decided on the rays themselves, before any intersection is attempted:
  // their "intersection" is pure noise, and may land anywhere, in front or behind.
  const Eigen::Vector3d ray_left(left->x(), left->y(), 1.0);
  const Eigen::Vector3d ray_right_in_sensor =
      rig.right_from_left.rotation.conjugate() * Eigen::Vector3d(right->x(), right->y(), 1.0);
  const double angle = AngleBetweenVectors(ray_left, ray_right_in_sensor);
  if (angle < options.min_ray_angle_rad) {
    std::ostringstream os;
    os << "rays are nearly parallel: " << angle << " rad < min_ray_angle_rad "
       << options.min_ray_angle_rad << " (the point is too far away for this baseline)";
    return Degenerate(os.str());
  }
  return pair;
}

Status CheckInFront(const StereoRig& rig, const Eigen::Vector3d& p_in_sensor) {
  const double z_right = (rig.right_from_left * p_in_sensor).z();
  std::ostringstream os;
  if (!(p_in_sensor.z() > 0.0)) {
    os << "the rays meet behind the left camera (z = " << p_in_sensor.z() << " mm)";
    return OutOfRange(os.str());
  }
  if (!(z_right > 0.0)) {
    os << "the rays meet behind the right camera (z = " << z_right << " mm)";
    return OutOfRange(os.str());
  }
  return Status::Ok();
}

// Residuals, covariance and the ray angle at a point already known to be in front.
StatusOr<Triangulation> Finish(const StereoRig& rig, const Eigen::Vector3d& p_in_sensor,
                               const Eigen::Vector2d& uv_left, const Eigen::Vector2d& uv_right,
                               const TriangulationOptions& options, int iterations) {
  Eigen::Matrix<double, 4, 3> j;
  const std::optional<Eigen::Vector4d> r =
      StereoReprojectionResiduals(rig, p_in_sensor, uv_left, uv_right, &j);
  TCPCAL_CHECK(r.has_value());  // CheckInFront passed
  const Eigen::Matrix3d information = j.transpose() * j;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(information);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
      !(ldlt.vectorD().minCoeff() > 1e-12 * ldlt.vectorD().maxCoeff())) {
    return Degenerate("the point is not determined by the two pixels (J^T J is singular)");
  }
  Triangulation t;
  t.p_in_sensor = p_in_sensor;
  t.covariance_mm2 = options.sigma_px * options.sigma_px * ldlt.solve(Eigen::Matrix3d::Identity());
  t.residual_left_px = r->head<2>();
  t.residual_right_px = r->tail<2>();
  t.residual_px = Eigen::Vector2d(t.residual_left_px.norm(), t.residual_right_px.norm());
  t.ray_angle_rad =
      AngleBetweenVectors(p_in_sensor, p_in_sensor - rig.right_from_left.Inverse().translation);
  t.iterations = iterations;
  return t;
}

StatusOr<Eigen::Vector3d> LinearPoint(const StereoRig& rig, const UndistortedPair& pair) {
  Eigen::Matrix<double, 3, 4> p_left = Eigen::Matrix<double, 3, 4>::Zero();
  p_left.leftCols<3>().setIdentity();
  Eigen::Matrix<double, 3, 4> p_right;
  p_right << rig.right_from_left.RotationMatrix(), rig.right_from_left.translation;
  Eigen::Matrix4d a;
  a.row(0) = pair.xn_left.x() * p_left.row(2) - p_left.row(0);
  a.row(1) = pair.xn_left.y() * p_left.row(2) - p_left.row(1);
  a.row(2) = pair.xn_right.x() * p_right.row(2) - p_right.row(0);
  a.row(3) = pair.xn_right.y() * p_right.row(2) - p_right.row(1);
  // Each row is a plane through one camera centre that contains that camera's ray. Scaled to a
  // unit normal, its residual is the point's distance from the plane in mm, so both cameras
  // weigh alike. (Normalising whole rows instead lets the mm-sized T entries of the right
  // camera's rows shrink its weight ~100x: the point then follows the left ray alone.)
  for (int i = 0; i < 4; ++i) a.row(i) /= a.row(i).head<3>().norm();
  // The inhomogeneous form (w = 1) of the DLT minimises the sum of squared distances exactly;
  // points at infinity, which would need the homogeneous form, were rejected as parallel rays.
  const SingularValues<4, 3> svd(a.leftCols<3>());
  const Eigen::Vector3d sv = svd.singularValues();
  if (!(sv(2) > 1e-12 * sv(0))) return Degenerate("the rays do not determine a point");
  return Eigen::Vector3d(svd.solve(-a.col(3)));
}

}  // namespace

void TriangulationOptions::Check() const {
  TCPCAL_CHECK_MSG(std::isfinite(sigma_px) && sigma_px > 0.0, "sigma_px=" << sigma_px);
  TCPCAL_CHECK_MSG(min_ray_angle_rad >= 0.0 && min_ray_angle_rad < M_PI / 2,
                   "min_ray_angle_rad=" << min_ray_angle_rad);
  TCPCAL_CHECK_MSG(max_iterations > 0, "max_iterations=" << max_iterations);
  TCPCAL_CHECK_MSG(std::isfinite(parameter_tolerance) && parameter_tolerance > 0.0,
                   "parameter_tolerance=" << parameter_tolerance);
  undistort.Check();
}

std::optional<Eigen::Vector4d> StereoReprojectionResiduals(const StereoRig& rig,
                                                           const Eigen::Vector3d& p_in_sensor,
                                                           const Eigen::Vector2d& uv_left,
                                                           const Eigen::Vector2d& uv_right,
                                                           Eigen::Matrix<double, 4, 3>* dr_dp) {
  Eigen::Matrix<double, 2, 3> duv_left_dp, duv_right_dp_right;
  const bool jacobians = dr_dp != nullptr;
  const std::optional<Eigen::Vector2d> left =
      rig.left.Project(p_in_sensor, jacobians ? &duv_left_dp : nullptr);
  const std::optional<Eigen::Vector2d> right = rig.right.Project(
      rig.right_from_left * p_in_sensor, jacobians ? &duv_right_dp_right : nullptr);
  if (!left.has_value() || !right.has_value()) return std::nullopt;
  if (jacobians) {
    dr_dp->topRows<2>() = duv_left_dp;
    // p_in_right = R p_in_sensor + T, so d/dp_in_sensor = d/dp_in_right * R.
    dr_dp->bottomRows<2>() = duv_right_dp_right * rig.right_from_left.RotationMatrix();
  }
  Eigen::Vector4d r;
  r << *left - uv_left, *right - uv_right;
  return r;
}

StatusOr<Triangulation> TriangulateLinear(const StereoRig& rig, const Eigen::Vector2d& uv_left,
                                          const Eigen::Vector2d& uv_right,
                                          const TriangulationOptions& options) {
  options.Check();
  const StatusOr<UndistortedPair> pair = UndistortPair(rig, uv_left, uv_right, options);
  if (!pair.ok()) return pair.status();
  const StatusOr<Eigen::Vector3d> p = LinearPoint(rig, *pair);
  if (!p.ok()) return p.status();
  if (Status s = CheckInFront(rig, *p); !s.ok()) return s;
  return Finish(rig, *p, uv_left, uv_right, options, 0);
}

StatusOr<Triangulation> TriangulateOptimal(const StereoRig& rig, const Eigen::Vector2d& uv_left,
                                           const Eigen::Vector2d& uv_right,
                                           const TriangulationOptions& options) {
  options.Check();
  const StatusOr<UndistortedPair> pair = UndistortPair(rig, uv_left, uv_right, options);
  if (!pair.ok()) return pair.status();
  const StatusOr<Eigen::Vector3d> linear = LinearPoint(rig, *pair);
  if (!linear.ok()) return linear.status();
  if (Status s = CheckInFront(rig, *linear); !s.ok()) return s;

  // Levenberg-Marquardt with Marquardt's diagonal scaling: three unknowns, so each iteration
  // is a 3x3 solve. The linear start is close, so it usually takes Gauss-Newton steps.
  Eigen::Vector3d p = *linear;
  Eigen::Matrix<double, 4, 3> j;
  Eigen::Vector4d r = *StereoReprojectionResiduals(rig, p, uv_left, uv_right, &j);
  double cost = r.squaredNorm();
  double lambda = 1e-4;
  bool converged = false;
  int iteration = 0;
  while (iteration < options.max_iterations && !converged) {
    ++iteration;
    Eigen::Matrix3d h = j.transpose() * j;
    h.diagonal() *= 1.0 + lambda;
    const Eigen::Vector3d step = -h.ldlt().solve(j.transpose() * r);
    if (!step.allFinite()) break;
    // A step this small is convergence whether or not it lowers the cost: at the floor of
    // floating-point noise the cost no longer decreases monotonically.
    if (step.norm() <= options.parameter_tolerance * (p.norm() + options.parameter_tolerance)) {
      converged = true;
    }
    const Eigen::Vector3d candidate = p + step;
    Eigen::Matrix<double, 4, 3> candidate_j;
    const std::optional<Eigen::Vector4d> candidate_r =
        StereoReprojectionResiduals(rig, candidate, uv_left, uv_right, &candidate_j);
    if (candidate_r.has_value() && candidate_r->squaredNorm() <= cost) {
      p = candidate;
      r = *candidate_r;
      j = candidate_j;
      cost = r.squaredNorm();
      lambda = std::max(lambda / 10.0, 1e-12);
    } else {
      // Behind a camera or uphill: a shorter, more gradient-like step.
      lambda *= 10.0;
    }
  }
  if (!converged) {
    std::ostringstream os;
    os << "the reprojection-error minimisation did not converge in " << iteration
       << " iterations (cost " << cost << " px^2)";
    return NotConverged(os.str());
  }
  if (Status s = CheckInFront(rig, p); !s.ok()) return s;
  return Finish(rig, p, uv_left, uv_right, options, iteration);
}

}  // namespace tcpcal
