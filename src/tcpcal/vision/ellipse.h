// An ellipse in the image plane, its conic matrix, and least-squares fits to edge points.
//
// A conic is the symmetric 3x3 matrix C with x^T C x = 0 for the homogeneous points
// x = (u, v, 1) on the curve. An ellipse with centre c, semi-axes a >= b and major-axis angle
// theta is (p - c)^T M (p - c) = 1 with M = R(theta) diag(1/a^2, 1/b^2) R(theta)^T. Coordinates
// are whatever the caller's points are in (pixels, undistorted pixels, normalised coordinates);
// the functions here do not care.
//
// Fits: FitEllipseDirect is Fitzgibbon, Pilu & Fisher's direct least squares (PAMI 21(5), 1999)
// in the numerically stable form of Halir & Flusser ("Numerically stable direct least squares
// fitting of ellipses", WSCG 1998), on Hartley-normalised points. FitEllipseGeometric refines it
// by Levenberg-Marquardt on the Sampson distance (the first-order geometric distance g/|grad g|,
// Sampson 1982; Hartley & Zisserman 2004, sec. 4.2.6) with robust outlier rejection, and
// returns the covariance of the parameters from the Jacobian and the residuals.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "tcpcal/util/status.h"

namespace tcpcal {

struct Ellipse {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double semi_major = 1.0;  // a, same unit as the coordinates; a >= b > 0
  double semi_minor = 1.0;  // b
  // Angle of the major axis from +u towards +v (rad), in (-pi/2, pi/2].
  double angle_rad = 0.0;
};

// The conic of an ellipse, scaled so that x^T C x = -1 at the centre (negative inside).
Eigen::Matrix3d ConicFromEllipse(const Ellipse& ellipse);

// The ellipse of a conic (any scale and sign). kDegenerate when the conic is not a real,
// non-degenerate ellipse (a hyperbola, parabola, point, empty or non-finite conic).
StatusOr<Ellipse> EllipseFromConic(const Eigen::Matrix3d& conic);

// A conic scaled to unit Frobenius norm with negative values inside (C(centre) < 0); CHECKs
// that `conic` is an ellipse.
Eigen::Matrix3d NormalizeConic(const Eigen::Matrix3d& conic);

// Point on the ellipse at parameter t: c + R (a cos t, b sin t).
Eigen::Vector2d EllipsePoint(const Ellipse& ellipse, double t);
// Outward unit normal there.
Eigen::Vector2d EllipseNormal(const Ellipse& ellipse, double t);

// Ellipse parameterisation used by the geometric fit: centre (2) and the three independent
// entries M11, M12, M22 of M. Unlike (a, b, theta) it has no singularity at a circle, so the
// fit and its covariance stay well defined for the fronto-parallel disk.
using EllipseParams = Eigen::Matrix<double, 5, 1>;
EllipseParams ParamsFromEllipse(const Ellipse& ellipse);
// kDegenerate when M is not positive definite.
StatusOr<Ellipse> EllipseFromParams(const EllipseParams& params);

// Sampson distance of p to the ellipse `params`: g / |grad g| with g = (p-c)^T M (p-c) - 1;
// positive outside. The first-order approximation of the signed orthogonal distance (its error
// is O(d^2 curvature)). dr_dparams: derivative w.r.t. params (1x5), nullptr skips it.
double SampsonDistance(const EllipseParams& params, const Eigen::Vector2d& p,
                       Eigen::Matrix<double, 1, 5>* dr_dparams = nullptr);

// Direct least-squares ellipse fit (Halir-Flusser). Needs >= 6 points not on a line or conic
// of another type; kDegenerate otherwise.
StatusOr<Ellipse> FitEllipseDirect(const std::vector<Eigen::Vector2d>& points);

struct EllipseFitOptions {
  int max_iterations = 50;  // Levenberg-Marquardt iterations per refit round
  // Points with |Sampson distance| > max(outlier_sigma * robust sigma, min_outlier_threshold)
  // are dropped and the fit repeated; robust sigma = 1.4826 * median |residual|.
  double outlier_sigma = 3.0;
  double min_outlier_threshold = 0.05;  // same unit as the points
  int max_rounds = 5;                   // refit rounds (1 = no outlier rejection)
  // Levenberg-Marquardt stops when a step lowers the cost by no more than this fraction of it
  // (1e-14: at the minimum to floating-point precision).
  double relative_tolerance = 1e-14;
  void Check() const;
};

struct EllipseFit {
  Ellipse ellipse;
  EllipseParams params;  // the same ellipse as ParamsFromEllipse
  // Covariance of params, sigma^2 (J^T J)^-1 with sigma^2 = sum r^2 / (n - 5) over the inliers.
  // Treats the points as independent with equal isotropic noise.
  Eigen::Matrix<double, 5, 5> covariance = Eigen::Matrix<double, 5, 5>::Zero();
  double rms = 0.0;          // RMS Sampson distance of the inliers
  std::vector<bool> inlier;  // per input point
  int num_inliers = 0;
  int iterations = 0;  // total LM iterations
};

// Geometric (Sampson) refinement from `initial` with outlier rejection. kDegenerate when fewer
// than 6 inliers remain or the ellipse degenerates; kNotConverged when LM does not converge.
StatusOr<EllipseFit> FitEllipseGeometric(const std::vector<Eigen::Vector2d>& points,
                                         const Ellipse& initial,
                                         const EllipseFitOptions& options = {});

}  // namespace tcpcal
