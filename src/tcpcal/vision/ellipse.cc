#include "tcpcal/vision/ellipse.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "tcpcal/util/check.h"
#include "tcpcal/util/linear_algebra.h"
#include "tcpcal/util/robust_statistics.h"

namespace tcpcal {
namespace {

Eigen::Matrix2d Rotation2(double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r;
}

// Wraps an axis angle into (-pi/2, pi/2]: an axis has no direction.
double WrapAxisAngle(double angle_rad) {
  double a = std::remainder(angle_rad, M_PI);
  if (a <= -M_PI / 2) a += M_PI;
  return a;
}

// The real eigenvalues of a 3x3 matrix, from its characteristic cubic (trigonometric form for
// three real roots, Cardano's for one), each polished by two Newton steps. Eigen's general
// EigenSolver would do, but the direct fit is its only use, and its Schur and Hessenberg
// templates cost seconds of compile time wherever it is instantiated.
std::vector<double> RealEigenvalues3(const Eigen::Matrix3d& a) {
  // det(lambda I - A) = lambda^3 + c2 lambda^2 + c1 lambda + c0.
  const double c2 = -a.trace();
  const double c1 = a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0) + a(0, 0) * a(2, 2) - a(0, 2) * a(2, 0) +
                    a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1);
  const double c0 = -a.determinant();
  // lambda = t - c2 / 3: t^3 + p t + q = 0.
  const double p = c1 - c2 * c2 / 3.0;
  const double q = 2.0 * c2 * c2 * c2 / 27.0 - c2 * c1 / 3.0 + c0;
  std::vector<double> t;
  const double disc = q * q / 4.0 + p * p * p / 27.0;
  if (p < 0.0 && disc <= 0.0) {
    const double r = 2.0 * std::sqrt(-p / 3.0);
    const double cos_arg = std::clamp(3.0 * q / (p * r), -1.0, 1.0);
    const double phi = std::acos(cos_arg) / 3.0;
    for (int k = 0; k < 3; ++k) t.push_back(r * std::cos(phi - 2.0 * M_PI * k / 3.0));
  } else {
    const double sq = std::sqrt(std::max(disc, 0.0));
    t.push_back(std::cbrt(-q / 2.0 + sq) + std::cbrt(-q / 2.0 - sq));
  }
  std::vector<double> lambdas;
  for (double ti : t) {
    double x = ti - c2 / 3.0;
    for (int it = 0; it < 2; ++it) {
      const double f = ((x + c2) * x + c1) * x + c0;
      const double df = (3.0 * x + 2.0 * c2) * x + c1;
      if (df != 0.0) x -= f / df;
    }
    lambdas.push_back(x);
  }
  return lambdas;
}

// A unit null vector of the 3x3 matrix b of rank 2: orthogonal to every row, so the largest
// cross product of two rows. Zero when b has rank < 2.
Eigen::Vector3d NullVector3(const Eigen::Matrix3d& b) {
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  for (const auto& [i, j] : {std::pair{0, 1}, std::pair{0, 2}, std::pair{1, 2}}) {
    const Eigen::Vector3d v = b.row(i).transpose().cross(b.row(j).transpose());
    if (v.squaredNorm() > best.squaredNorm()) best = v;
  }
  return best.squaredNorm() > 0.0 ? Eigen::Vector3d(best.normalized()) : best;
}

// SampsonDistance, with its derivative when kJacobian: the expressions written out in scalars,
// in the order of the matrix form (m d, d^T m d, |m d|, dg and d|grad g| w.r.t. the five
// parameters), so that the fits' loops over the points inline it.
template <bool kJacobian>
inline double Sampson(const EllipseParams& p, const Eigen::Vector2d& point,
                      Eigen::Matrix<double, 1, 5>* dr_dparams) {
  const double m11 = p[2], m12 = p[3], m22 = p[4];
  const double dx = point.x() - p[0], dy = point.y() - p[1];
  const double mdx = m11 * dx + m12 * dy, mdy = m12 * dx + m22 * dy;
  const double g = (dx * mdx + dy * mdy) - 1.0;
  const double md_norm = std::sqrt(mdx * mdx + mdy * mdy);
  TCPCAL_CHECK_MSG(md_norm > 0.0, "Sampson distance at the ellipse centre");
  const double n = 2.0 * md_norm;  // |grad g|
  const double r = g / n;
  if constexpr (kJacobian) {
    // g = d^T M d - 1 and N = 2 |M d|, so dN = 2 (M d)^T d(M d) / |M d|, with d(M d) the
    // columns (-M11, -M12), (-M12, -M22), (dx, 0), (dy, dx), (0, dy).
    const double tx = 2.0 * mdx, ty = 2.0 * mdy;
    const double dn[5] = {(tx * -m11 + ty * -m12) / md_norm, (tx * -m12 + ty * -m22) / md_norm,
                          (tx * dx) / md_norm, (tx * dy + ty * dx) / md_norm, (ty * dy) / md_norm};
    const double dg[5] = {-2.0 * mdx, -2.0 * mdy, dx * dx, 2.0 * dx * dy, dy * dy};
    const double g_nn = g / (n * n);
    for (int k = 0; k < 5; ++k) (*dr_dparams)[k] = dg[k] / n - g_nn * dn[k];
  }
  return r;
}

struct LmResult {
  EllipseParams params;
  int iterations = 0;
  bool converged = false;
};

bool IsPositiveDefinite(const EllipseParams& p) {
  return p[2] > 0.0 && p[4] > 0.0 && p[2] * p[4] - p[3] * p[3] > 0.0;
}

// jtj += j^T j on the upper triangle only (CompleteSymmetric copies it down): the same
// products, each computed once.
void AddOuterProduct(const Eigen::Matrix<double, 1, 5>& j, Eigen::Matrix<double, 5, 5>* jtj) {
  for (int b = 0; b < 5; ++b) {
    for (int a = 0; a <= b; ++a) (*jtj)(a, b) += j[a] * j[b];
  }
}

void CompleteSymmetric(Eigen::Matrix<double, 5, 5>* jtj) {
  for (int b = 0; b < 5; ++b) {
    for (int a = 0; a < b; ++a) (*jtj)(b, a) = (*jtj)(a, b);
  }
}

double Cost(const std::vector<Eigen::Vector2d>& points, const std::vector<int>& idx,
            const EllipseParams& p) {
  double cost = 0.0;
  for (int i : idx) {
    const double r = Sampson<false>(p, points[i], nullptr);
    cost += r * r;
  }
  return cost;
}

// Levenberg-Marquardt with Marquardt's diagonal scaling: the centre (hundreds of px) and M
// (1e-4 px^-2) differ by orders of magnitude, which plain damping would not survive.
// initial_cost: the cost at `initial`, or NaN to compute it.
LmResult RunLm(const std::vector<Eigen::Vector2d>& points, const std::vector<int>& idx,
               const EllipseParams& initial, double initial_cost, int max_iterations,
               double relative_tolerance) {
  LmResult result{initial, 0, false};
  EllipseParams& p = result.params;
  double cost = std::isnan(initial_cost) ? Cost(points, idx, p) : initial_cost;
  double lambda = 1e-4;
  for (int it = 0; it < max_iterations; ++it) {
    ++result.iterations;
    Eigen::Matrix<double, 5, 5> jtj = Eigen::Matrix<double, 5, 5>::Zero();
    EllipseParams jtr = EllipseParams::Zero();
    for (int i : idx) {
      Eigen::Matrix<double, 1, 5> j;
      const double r = Sampson<true>(p, points[i], &j);
      AddOuterProduct(j, &jtj);
      jtr.noalias() += j.transpose() * r;
    }
    CompleteSymmetric(&jtj);
    bool improved = false;
    for (int attempt = 0; attempt < 20 && !improved; ++attempt) {
      Eigen::Matrix<double, 5, 5> a = jtj;
      a.diagonal() += lambda * jtj.diagonal();
      const EllipseParams delta = a.ldlt().solve(-jtr);
      const EllipseParams candidate = p + delta;
      if (delta.allFinite() && IsPositiveDefinite(candidate)) {
        const double candidate_cost = Cost(points, idx, candidate);
        if (candidate_cost <= cost) {
          const double decrease = cost - candidate_cost;
          p = candidate;
          lambda = std::max(lambda / 10.0, 1e-12);
          improved = true;
          if (decrease <= relative_tolerance * cost + 1e-300) {
            result.converged = true;
            return result;
          }
          cost = candidate_cost;
          break;
        }
      }
      lambda *= 10.0;
    }
    // No step reduces the cost: at the minimum to floating-point precision.
    if (!improved) {
      result.converged = true;
      return result;
    }
  }
  return result;
}

}  // namespace

Eigen::Matrix3d ConicFromEllipse(const Ellipse& e) {
  TCPCAL_CHECK_MSG(e.semi_major > 0.0 && e.semi_minor > 0.0,
                   "semi-axes " << e.semi_major << ", " << e.semi_minor);
  const Eigen::Matrix2d r = Rotation2(e.angle_rad);
  const Eigen::Matrix2d m =
      r *
      Eigen::Vector2d(1.0 / (e.semi_major * e.semi_major), 1.0 / (e.semi_minor * e.semi_minor))
          .asDiagonal() *
      r.transpose();
  Eigen::Matrix3d c;
  c.topLeftCorner<2, 2>() = m;
  c.topRightCorner<2, 1>() = -m * e.center;
  c.bottomLeftCorner<1, 2>() = (-m * e.center).transpose();
  c(2, 2) = e.center.dot(m * e.center) - 1.0;
  return c;
}

StatusOr<Ellipse> EllipseFromConic(const Eigen::Matrix3d& conic) {
  if (!conic.allFinite()) return Degenerate("conic is not finite");
  const Eigen::Matrix3d c = 0.5 * (conic + conic.transpose());
  const Eigen::Matrix2d m = c.topLeftCorner<2, 2>();
  const double det = m.determinant();
  // The quadratic part must be definite; compare against its own scale.
  if (!(det > 1e-14 * m.squaredNorm())) return Degenerate("conic is not an ellipse (det <= 0)");
  const Eigen::Vector2d center = -m.inverse() * c.topRightCorner<2, 1>();
  // x^T C x = (p - c)^T m (p - c) + f0 with f0 the value at the centre.
  const double f0 = c(2, 2) + c.topRightCorner<2, 1>().dot(center);
  const double trace = m.trace();
  if (!(f0 * trace < 0.0)) return Degenerate("conic has no real points (an imaginary ellipse)");
  const Eigen::Matrix2d mn = m / (-f0);
  SymmetricEigen<2> eig(mn);
  const Eigen::Vector2d lambda = eig.eigenvalues();  // ascending: 1/a^2 <= 1/b^2
  if (!(lambda[0] > 0.0)) return Degenerate("conic is not an ellipse");
  Ellipse e;
  e.center = center;
  e.semi_major = 1.0 / std::sqrt(lambda[0]);
  e.semi_minor = 1.0 / std::sqrt(lambda[1]);
  const Eigen::Vector2d major = eig.eigenvectors().col(0);
  e.angle_rad = WrapAxisAngle(std::atan2(major.y(), major.x()));
  return e;
}

Eigen::Matrix3d NormalizeConic(const Eigen::Matrix3d& conic) {
  const StatusOr<Ellipse> e = EllipseFromConic(conic);
  TCPCAL_CHECK_MSG(e.ok(), e.status().ToString());
  Eigen::Matrix3d c = 0.5 * (conic + conic.transpose());
  const Eigen::Vector3d x(e->center.x(), e->center.y(), 1.0);
  if (x.dot(c * x) > 0.0) c = -c;
  return c / c.norm();
}

Eigen::Vector2d EllipsePoint(const Ellipse& e, double t) {
  return e.center + Rotation2(e.angle_rad) *
                        Eigen::Vector2d(e.semi_major * std::cos(t), e.semi_minor * std::sin(t));
}

Eigen::Vector2d EllipseNormal(const Ellipse& e, double t) {
  // Gradient of (x/a)^2 + (y/b)^2 at (a cos t, b sin t), up to a positive factor.
  return (Rotation2(e.angle_rad) *
          Eigen::Vector2d(e.semi_minor * std::cos(t), e.semi_major * std::sin(t)))
      .normalized();
}

EllipseParams ParamsFromEllipse(const Ellipse& e) {
  const Eigen::Matrix3d c = ConicFromEllipse(e);
  EllipseParams p;
  p << e.center, c(0, 0), c(0, 1), c(1, 1);
  return p;
}

StatusOr<Ellipse> EllipseFromParams(const EllipseParams& p) {
  if (!p.allFinite() || !IsPositiveDefinite(p)) {
    return Degenerate("ellipse parameters do not define an ellipse (M not positive definite)");
  }
  Eigen::Matrix2d m;
  m << p[2], p[3], p[3], p[4];
  Eigen::Matrix3d c;
  c.topLeftCorner<2, 2>() = m;
  c.topRightCorner<2, 1>() = -m * p.head<2>();
  c.bottomLeftCorner<1, 2>() = (-m * p.head<2>()).transpose();
  c(2, 2) = p.head<2>().dot(m * p.head<2>()) - 1.0;
  return EllipseFromConic(c);
}

double SampsonDistance(const EllipseParams& p, const Eigen::Vector2d& point,
                       Eigen::Matrix<double, 1, 5>* dr_dparams) {
  return dr_dparams != nullptr ? Sampson<true>(p, point, dr_dparams)
                               : Sampson<false>(p, point, nullptr);
}

StatusOr<Ellipse> FitEllipseDirect(const std::vector<Eigen::Vector2d>& points) {
  const int n = static_cast<int>(points.size());
  if (n < 6) return Degenerate("direct ellipse fit needs >= 6 points, got " + std::to_string(n));
  // Hartley normalisation: centroid to the origin, mean distance sqrt(2). Without it the
  // scatter matrices of 1000-px coordinates span 12 orders of magnitude.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= n;
  double mean_dist = 0.0;
  for (const auto& p : points) mean_dist += (p - mean).norm();
  mean_dist /= n;
  if (!(mean_dist > 0.0)) return Degenerate("direct ellipse fit: all points coincide");
  const double s = std::sqrt(2.0) / mean_dist;

  Eigen::Matrix3d s1 = Eigen::Matrix3d::Zero(), s2 = Eigen::Matrix3d::Zero(),
                  s3 = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector2d q = s * (p - mean);
    const Eigen::Vector3d d1(q.x() * q.x(), q.x() * q.y(), q.y() * q.y());
    const Eigen::Vector3d d2(q.x(), q.y(), 1.0);
    s1.noalias() += d1 * d1.transpose();
    s2.noalias() += d1 * d2.transpose();
    s3.noalias() += d2 * d2.transpose();
  }
  Eigen::FullPivLU<Eigen::Matrix3d> s3_lu(s3);
  if (!s3_lu.isInvertible()) return Degenerate("direct ellipse fit: points are collinear");
  const Eigen::Matrix3d t = -s3_lu.inverse() * s2.transpose();
  const Eigen::Matrix3d m = s1 + s2 * t;
  // Premultiply by the inverse of Fitzgibbon's constraint matrix C1 = [0 0 2; 0 -1 0; 2 0 0].
  Eigen::Matrix3d mc;
  mc.row(0) = m.row(2) / 2.0;
  mc.row(1) = -m.row(1);
  mc.row(2) = m.row(0) / 2.0;
  // Scaled to unit size, so the cubic's coefficients neither overflow nor underflow; the
  // eigenvectors do not change.
  const double mc_scale = mc.cwiseAbs().maxCoeff();
  if (!(mc_scale > 0.0) || !std::isfinite(mc_scale))
    return Degenerate("direct ellipse fit: degenerate scatter matrix");
  const Eigen::Matrix3d mc_unit = mc / mc_scale;
  // The elliptic solution is the eigenvector with 4ac - b^2 > 0 (Fitzgibbon et al. 1999).
  Eigen::Vector3d a1 = Eigen::Vector3d::Zero();
  double best_cond = 0.0;
  for (double lambda : RealEigenvalues3(mc_unit)) {
    const Eigen::Vector3d v = NullVector3(mc_unit - lambda * Eigen::Matrix3d::Identity());
    const double cond = 4.0 * v[0] * v[2] - v[1] * v[1];
    if (cond > best_cond) {
      best_cond = cond;
      a1 = v;
    }
  }
  if (!(best_cond > 0.0)) return Degenerate("direct ellipse fit: no elliptic solution");
  const Eigen::Vector3d a2 = t * a1;
  Eigen::Matrix3d cn;
  cn << a1[0], a1[1] / 2, a2[0] / 2, a1[1] / 2, a1[2], a2[1] / 2, a2[0] / 2, a2[1] / 2, a2[2];
  // Back to the input coordinates: q = h p with h = [s 0 -s mx; 0 s -s my; 0 0 1].
  Eigen::Matrix3d h;
  h << s, 0.0, -s * mean.x(), 0.0, s, -s * mean.y(), 0.0, 0.0, 1.0;
  return EllipseFromConic(h.transpose() * cn * h);
}

void EllipseFitOptions::Check() const {
  TCPCAL_CHECK_MSG(max_iterations > 0, "max_iterations=" << max_iterations);
  TCPCAL_CHECK_MSG(outlier_sigma > 0.0, "outlier_sigma=" << outlier_sigma);
  TCPCAL_CHECK_MSG(min_outlier_threshold >= 0.0, "min_outlier_threshold=" << min_outlier_threshold);
  TCPCAL_CHECK_MSG(max_rounds >= 1, "max_rounds=" << max_rounds);
  TCPCAL_CHECK_MSG(relative_tolerance >= 0.0 && relative_tolerance < 1.0,
                   "relative_tolerance=" << relative_tolerance);
}

StatusOr<EllipseFit> FitEllipseGeometric(const std::vector<Eigen::Vector2d>& points,
                                         const Ellipse& initial, const EllipseFitOptions& options) {
  options.Check();
  const int n = static_cast<int>(points.size());
  if (n < 6) return Degenerate("ellipse fit needs >= 6 points, got " + std::to_string(n));
  EllipseFit fit;
  fit.inlier.assign(n, true);
  EllipseParams p = ParamsFromEllipse(initial);
  bool converged = false;
  // The cost of the next round's inliers at p, from this round's residuals (the same sum in the
  // same order as RunLm's); NaN: RunLm computes it.
  double next_cost = std::numeric_limits<double>::quiet_NaN();
  for (int round = 0; round < options.max_rounds; ++round) {
    std::vector<int> idx;
    for (int i = 0; i < n; ++i) {
      if (fit.inlier[i]) idx.push_back(i);
    }
    if (idx.size() < 6) {
      return Degenerate("ellipse fit: only " + std::to_string(idx.size()) + " inliers left of " +
                        std::to_string(n) + " points");
    }
    const LmResult lm =
        RunLm(points, idx, p, next_cost, options.max_iterations, options.relative_tolerance);
    p = lm.params;
    fit.iterations += lm.iterations;
    converged = lm.converged;

    std::vector<double> abs_r(n);
    for (int i = 0; i < n; ++i) abs_r[i] = std::abs(Sampson<false>(p, points[i], nullptr));
    std::vector<double> inlier_abs_r;
    for (int i : idx) inlier_abs_r.push_back(abs_r[i]);
    const double sigma = 1.4826 * Median(inlier_abs_r);
    const double threshold = std::max(options.outlier_sigma * sigma, options.min_outlier_threshold);
    std::vector<bool> next(n);
    for (int i = 0; i < n; ++i) next[i] = abs_r[i] <= threshold;
    if (next == fit.inlier) break;
    if (round + 1 < options.max_rounds) fit.inlier = next;
    next_cost = 0.0;
    for (int i = 0; i < n; ++i) {
      if (fit.inlier[i]) next_cost += abs_r[i] * abs_r[i];
    }
  }
  if (!converged) return NotConverged("ellipse fit did not converge");

  std::vector<int> idx;
  for (int i = 0; i < n; ++i) {
    if (fit.inlier[i]) idx.push_back(i);
  }
  fit.num_inliers = static_cast<int>(idx.size());
  if (fit.num_inliers < 6) return Degenerate("ellipse fit: fewer than 6 inliers");
  Eigen::Matrix<double, 5, 5> jtj = Eigen::Matrix<double, 5, 5>::Zero();
  double sum_r2 = 0.0;
  for (int i : idx) {
    Eigen::Matrix<double, 1, 5> j;
    const double r = Sampson<true>(p, points[i], &j);
    AddOuterProduct(j, &jtj);
    sum_r2 += r * r;
  }
  CompleteSymmetric(&jtj);
  Eigen::FullPivLU<Eigen::Matrix<double, 5, 5>> lu(jtj);
  if (!lu.isInvertible()) return Degenerate("ellipse fit: normal equations are singular");
  const double sigma2 = fit.num_inliers > 5 ? sum_r2 / (fit.num_inliers - 5) : 0.0;
  fit.covariance = sigma2 * lu.inverse();
  fit.rms = std::sqrt(sum_r2 / fit.num_inliers);
  fit.params = p;
  const StatusOr<Ellipse> e = EllipseFromParams(p);
  if (!e.ok()) return e.status();
  fit.ellipse = *e;
  return fit;
}

}  // namespace tcpcal
