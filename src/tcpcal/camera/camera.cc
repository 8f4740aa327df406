#include "tcpcal/camera/camera.h"

#include <Eigen/LU>
#include <cmath>
#include <sstream>

#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

// A distortion Jacobian with a determinant below this is treated as singular: the polynomial
// has folded over (or is about to), and Gauss-Newton steps would be meaningless.
constexpr double kMinDistortionJacobianDet = 1e-12;

// The residual of distorting xn against the measured distorted point xd, in pixels.
double ResidualPx(const Camera& camera, const Eigen::Vector2d& xn, const Eigen::Vector2d& xd) {
  const Eigen::Vector2d e = camera.Distort(xn) - xd;
  return std::hypot(camera.fx * e.x(), camera.fy * e.y());
}

std::string FormatPixel(const Eigen::Vector2d& uv) {
  std::ostringstream os;
  os << "(" << uv.x() << ", " << uv.y() << ")";
  return os.str();
}

}  // namespace

void UndistortOptions::Check() const {
  TCPCAL_CHECK_MSG(max_iterations > 0, "max_iterations=" << max_iterations);
  TCPCAL_CHECK_MSG(std::isfinite(tolerance_px) && tolerance_px > 0.0,
                   "tolerance_px=" << tolerance_px);
}

Camera::Params Camera::GetParams() const {
  Params params;
  params << fx, fy, cx, cy, dist;
  return params;
}

void Camera::SetParams(const Params& params) {
  TCPCAL_CHECK_MSG(params.allFinite(), "camera parameters not finite: " << params.transpose());
  fx = params[0];
  fy = params[1];
  cx = params[2];
  cy = params[3];
  dist = params.tail<5>();
}

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k;
  k << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
  return k;
}

Eigen::Matrix2d Camera::DistortionJacobianPx(const Eigen::Vector2d& undistorted_px) const {
  const Eigen::Vector2d xn((undistorted_px.x() - cx) / fx, (undistorted_px.y() - cy) / fy);
  Eigen::Matrix2d dxd_dxn;
  Distort(xn, &dxd_dxn);
  const Eigen::Matrix2d f = Eigen::Vector2d(fx, fy).asDiagonal();
  return f * dxd_dxn * f.inverse();
}

Eigen::Vector2d Camera::Distort(const Eigen::Vector2d& xn, Eigen::Matrix2d* dxd_dxn) const {
  const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  const double a = xn.x(), b = xn.y();
  const double r2 = a * a + b * b;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const Eigen::Vector2d xd(a * radial + 2.0 * p1 * a * b + p2 * (r2 + 2.0 * a * a),
                           b * radial + p1 * (r2 + 2.0 * b * b) + 2.0 * p2 * a * b);
  if (dxd_dxn != nullptr) {
    // d(radial)/d(r2), then the chain rule through r2 = a^2 + b^2.
    const double dradial_dr2 = k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3);
    const double dradial_da = 2.0 * a * dradial_dr2;
    const double dradial_db = 2.0 * b * dradial_dr2;
    (*dxd_dxn)(0, 0) = radial + a * dradial_da + 2.0 * p1 * b + 6.0 * p2 * a;
    (*dxd_dxn)(0, 1) = a * dradial_db + 2.0 * p1 * a + 2.0 * p2 * b;
    (*dxd_dxn)(1, 0) = b * dradial_da + 2.0 * p1 * a + 2.0 * p2 * b;
    (*dxd_dxn)(1, 1) = radial + b * dradial_db + 6.0 * p1 * b + 2.0 * p2 * a;
  }
  return xd;
}

std::optional<Eigen::Vector2d> Camera::Project(
    const Eigen::Vector3d& p_in_cam, Eigen::Matrix<double, 2, 3>* duv_dp,
    Eigen::Matrix<double, 2, kNumParams>* duv_dparams) const {
  const double z = p_in_cam.z();
  if (!(z > 0.0)) return std::nullopt;
  const Eigen::Vector2d xn = p_in_cam.head<2>() / z;
  Eigen::Matrix2d dxd_dxn;
  const Eigen::Vector2d xd = Distort(xn, duv_dp != nullptr ? &dxd_dxn : nullptr);
  const Eigen::Vector2d uv(fx * xd.x() + cx, fy * xd.y() + cy);

  if (duv_dp != nullptr) {
    Eigen::Matrix<double, 2, 3> dxn_dp;
    dxn_dp << 1.0 / z, 0.0, -xn.x() / z, 0.0, 1.0 / z, -xn.y() / z;
    *duv_dp = Eigen::DiagonalMatrix<double, 2>(fx, fy) * dxd_dxn * dxn_dp;
  }
  if (duv_dparams != nullptr) {
    const double a = xn.x(), b = xn.y();
    const double r2 = a * a + b * b, r4 = r2 * r2, r6 = r4 * r2;
    duv_dparams->setZero();
    // fx fy cx cy
    (*duv_dparams)(0, 0) = xd.x();
    (*duv_dparams)(1, 1) = xd.y();
    (*duv_dparams)(0, 2) = 1.0;
    (*duv_dparams)(1, 3) = 1.0;
    // k1 k2 p1 p2 k3
    (*duv_dparams)(0, 4) = fx * a * r2;
    (*duv_dparams)(1, 4) = fy * b * r2;
    (*duv_dparams)(0, 5) = fx * a * r4;
    (*duv_dparams)(1, 5) = fy * b * r4;
    (*duv_dparams)(0, 6) = fx * 2.0 * a * b;
    (*duv_dparams)(1, 6) = fy * (r2 + 2.0 * b * b);
    (*duv_dparams)(0, 7) = fx * (r2 + 2.0 * a * a);
    (*duv_dparams)(1, 7) = fy * 2.0 * a * b;
    (*duv_dparams)(0, 8) = fx * a * r6;
    (*duv_dparams)(1, 8) = fy * b * r6;
  }
  return uv;
}

StatusOr<Eigen::Vector2d> Camera::Undistort(const Eigen::Vector2d& uv,
                                            const UndistortOptions& options) const {
  options.Check();
  TCPCAL_CHECK_MSG(fx != 0.0 && fy != 0.0, "zero focal length");
  if (!uv.allFinite()) return InvalidArgument("pixel " + FormatPixel(uv) + " is not finite");
  const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  const Eigen::Vector2d xd((uv.x() - cx) / fx, (uv.y() - cy) / fy);

  // OpenCV's fixed point (cvUndistortPointsInternal): x = (xd - tangential(x)) / radial(x).
  // It is robust from the distorted start but converges only linearly, so it runs while it
  // improves and Gauss-Newton finishes the job quadratically.
  Eigen::Vector2d x = xd;
  double residual_px = ResidualPx(*this, x, xd);
  for (int i = 0; i < options.max_iterations && residual_px > options.tolerance_px; ++i) {
    const double a = x.x(), b = x.y();
    const double r2 = a * a + b * b;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    if (!(radial > 0.0)) break;  // past the radial fold: the fixed point has no meaning there
    const Eigen::Vector2d tangential(2.0 * p1 * a * b + p2 * (r2 + 2.0 * a * a),
                                     p1 * (r2 + 2.0 * b * b) + 2.0 * p2 * a * b);
    const Eigen::Vector2d next = (xd - tangential) / radial;
    const double next_residual_px = ResidualPx(*this, next, xd);
    if (!(next_residual_px < residual_px)) break;  // diverging or stalled
    x = next;
    residual_px = next_residual_px;
  }

  // Gauss-Newton on Distort(x) = xd with the analytic 2x2 Jacobian (a square system, so each
  // step is a Newton step).
  for (int i = 0; i < options.max_iterations && residual_px > options.tolerance_px; ++i) {
    Eigen::Matrix2d j;
    const Eigen::Vector2d e = Distort(x, &j) - xd;
    if (!(std::abs(j.determinant()) > kMinDistortionJacobianDet)) break;
    const Eigen::Vector2d next = x - j.inverse() * e;
    if (!next.allFinite()) break;
    const double next_residual_px = ResidualPx(*this, next, xd);
    if (!(next_residual_px < residual_px)) break;  // at the floor of floating-point noise
    x = next;
    residual_px = next_residual_px;
  }

  if (!(residual_px <= options.tolerance_px)) {
    std::ostringstream os;
    os << "undistortion of pixel " << FormatPixel(uv) << " did not converge: residual "
       << residual_px << " px > tolerance " << options.tolerance_px
       << " px (no preimage: the distortion polynomial folds back this far out)";
    return NotConverged(os.str());
  }
  // A preimage beyond the fold (where the map reverses orientation) is not the physical ray.
  Eigen::Matrix2d j;
  Distort(x, &j);
  if (!(j.determinant() > 0.0)) {
    return NotConverged("undistortion of pixel " + FormatPixel(uv) +
                        " found a preimage beyond the fold of the distortion polynomial, not "
                        "the physical ray");
  }
  return x;
}

StatusOr<Eigen::Vector3d> Camera::RayFromPixel(const Eigen::Vector2d& uv,
                                               const UndistortOptions& options) const {
  const StatusOr<Eigen::Vector2d> xn = Undistort(uv, options);
  if (!xn.ok()) return xn.status();
  return Eigen::Vector3d(xn->x(), xn->y(), 1.0).normalized();
}

bool Camera::IsInImage(const Eigen::Vector2d& uv, double margin_px) const {
  TCPCAL_CHECK_MSG(HasImageSize(), "IsInImage on a camera without image size");
  // Integer coordinates are pixel centres, so the image covers [-0.5, width - 0.5].
  return uv.x() >= -0.5 + margin_px && uv.x() <= width - 0.5 - margin_px &&
         uv.y() >= -0.5 + margin_px && uv.y() <= height - 0.5 - margin_px;
}

}  // namespace tcpcal
