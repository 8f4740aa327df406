#include "tcpcal/calib/tool_axis_deviation.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/gaussian_statistics.h"
#include "tcpcal/util/linear_algebra.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

std::string Deg(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4f deg", x);
  return buf;
}

}  // namespace

void ToolAxisDeviationOptions::Check() const {
  TCPCAL_CHECK(std::isfinite(tolerance_deg) && tolerance_deg >= 0.0);
  TCPCAL_CHECK(significance > 0.0 && significance < 1.0);
}

ToolAxisDeviation CompareToolAxis(const Rigid3& current, const Matrix6d& current_covariance,
                                  const Rigid3& reference, const Matrix6d& reference_covariance,
                                  const Eigen::Vector3d& axis_in_tool,
                                  const ToolAxisDeviationOptions& options) {
  options.Check();
  TCPCAL_CHECK(std::abs(axis_in_tool.norm() - 1.0) < 1e-9);
  ToolAxisDeviation r;
  r.axis_in_tool = axis_in_tool;
  r.reference_axis_in_flange = reference.rotation * axis_in_tool;
  r.current_axis_in_flange = current.rotation * axis_in_tool;
  const Eigen::Vector3d phi =
      LogSO3(reference.RotationMatrix().transpose() * current.RotationMatrix());
  // Two directions across the axis: the turn of the axis lives in their span.
  const Eigen::Vector3d seed =
      std::abs(axis_in_tool.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Matrix<double, 3, 2> b;
  b.col(0) = axis_in_tool.cross(seed).normalized();
  b.col(1) = axis_in_tool.cross(b.col(0)).normalized();
  const Eigen::Vector2d across = b.transpose() * phi;
  const Eigen::Matrix2d cov =
      b.transpose() *
      (current_covariance.topLeftCorner<3, 3>() + reference_covariance.topLeftCorner<3, 3>()) * b;
  const Eigen::LDLT<Eigen::Matrix2d> ldlt(cov);
  TCPCAL_CHECK(ldlt.info() == Eigen::Success && ldlt.isPositive() && cov.determinant() > 0.0);
  r.angle_deg = std::atan2(r.reference_axis_in_flange.cross(r.current_axis_in_flange).norm(),
                           r.reference_axis_in_flange.dot(r.current_axis_in_flange)) *
                kRadToDeg;
  if (across.norm() > 0.0) {
    const Eigen::Vector2d u = across.normalized();
    r.sigma_along_deviation_deg = std::sqrt(u.dot(cov * u)) * kRadToDeg;
  }
  const double m2 = std::max(across.dot(ldlt.solve(across)), 0.0);
  r.mahalanobis = std::sqrt(m2);
  r.p_value = 1.0 - ChiSquareCdf(m2, 2);
  // The 95 % radius of a 2-D Gaussian: sqrt(chi2_2(0.95)) along the larger axis is an upper
  // bound; use the exact quantile for the isotropic case scaled by the largest sigma.
  const SymmetricEigen<2> eig(cov);
  r.detectable_deg =
      std::sqrt(ChiSquareQuantile(0.95, 2) * eig.eigenvalues().maxCoeff()) * kRadToDeg;
  const bool beyond = r.angle_deg > options.tolerance_deg;
  const bool significant = r.p_value < options.significance;
  r.passed = !(beyond && significant);
  char p[32];
  std::snprintf(p, sizeof(p), "%.2g", r.p_value);
  if (!r.passed) {
    r.verdict = "the tool axis turned " + Deg(r.angle_deg) + " (sigma " +
                Deg(r.sigma_along_deviation_deg) + "), beyond the tolerance " +
                Deg(options.tolerance_deg) + " and beyond noise (p = " + p + ")";
  } else if (!beyond) {
    r.verdict =
        "axis turn " + Deg(r.angle_deg) + " within the tolerance " + Deg(options.tolerance_deg);
  } else {
    r.verdict = "axis turn " + Deg(r.angle_deg) + " exceeds the tolerance " +
                Deg(options.tolerance_deg) + " but not the noise (p = " + p + ")";
  }
  if (r.detectable_deg > options.tolerance_deg)
    r.warning = "the check cannot resolve the angle tolerance: turns up to " +
                Deg(r.detectable_deg) + " (95 %) are noise; add poses or targets farther apart";
  return r;
}

}  // namespace tcpcal
