// Triangulation of one point seen by a calibrated stereo rig: from a left and a right pixel to
// p_in_sensor (mm, left camera frame), with its first-order covariance.
//
// Two estimators (Hartley & Zisserman, "Multiple View Geometry", 2nd ed., sections 12.2 and
// 12.3):
// - TriangulateLinear: the DLT on the undistorted normalised rays, i.e. with the cameras
//   P_left = [I | 0] and P_right = [R | T]; each of its four equations is scaled to the point's
//   distance (mm) from a plane through one camera centre that contains that camera's ray, and
//   solved in least squares (the inhomogeneous form). Closed form, no iteration; not optimal.
// - TriangulateOptimal: starts from the linear point and minimises the reprojection error in
//   both images, sum |Project(p) - uv|^2, by Levenberg-Marquardt with the analytic Jacobians of
//   Camera::Project. With Gaussian pixel noise this is the maximum-likelihood point.
//
// Covariance for both: Sigma = sigma_px^2 (J^T J)^-1, where J (4x3) is the Jacobian of the four
// pixel residuals w.r.t. the point, evaluated at the returned point (first-order propagation of
// independent pixel noise; exact for the optimal estimator to first order).
//
// Status results (data outcomes, never aborts): kNotConverged when a pixel does not undistort or
// the optimisation does not converge; kDegenerate when the rays are nearly parallel (angle below
// options.min_ray_angle_rad) or J^T J is singular; kOutOfRange when the point is behind (or on
// the image plane of) either camera.
#pragma once

#include <Eigen/Core>
#include <string>

#include "tcpcal/camera/camera.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct TriangulationOptions {
  // Standard deviation of each pixel coordinate (u and v, both images, independent), px. Only
  // scales the covariance (linearly in sigma_px^2); does not change the point.
  double sigma_px = 0.5;
  // Rays closer to parallel than this (in the sensor frame) are kDegenerate: the depth error
  // grows like sigma / angle^2, so at 0.01 rad a 0.5 px error already moves the point by ~5%.
  double min_ray_angle_rad = 0.01;
  // Levenberg-Marquardt iterations of TriangulateOptimal.
  int max_iterations = 50;
  // Converged when a step is shorter than parameter_tolerance * (|p| + parameter_tolerance)
  // (relative, as Ceres' parameter_tolerance: far points need no sub-nanometre steps).
  double parameter_tolerance = 1e-12;
  // Undistortion of the two pixels.
  UndistortOptions undistort;
  void Check() const;
};

struct Triangulation {
  Eigen::Vector3d p_in_sensor = Eigen::Vector3d::Zero();        // mm, left camera frame
  Eigen::Matrix3d covariance_mm2 = Eigen::Matrix3d::Zero();     // of p_in_sensor, mm^2
  Eigen::Vector2d residual_left_px = Eigen::Vector2d::Zero();   // Project(p) - uv_left
  Eigen::Vector2d residual_right_px = Eigen::Vector2d::Zero();  // Project(R p + T) - uv_right
  Eigen::Vector2d residual_px = Eigen::Vector2d::Zero();        // norms: (left, right), px
  double ray_angle_rad = 0.0;  // angle between the two rays at the point
  int iterations = 0;          // of the optimisation (0 for the linear estimator)

  // Standard deviations of x, y, z: sqrt of the covariance diagonal, mm.
  Eigen::Vector3d SigmaMm() const { return covariance_mm2.diagonal().cwiseSqrt(); }
};

StatusOr<Triangulation> TriangulateLinear(const StereoRig& rig, const Eigen::Vector2d& uv_left,
                                          const Eigen::Vector2d& uv_right,
                                          const TriangulationOptions& options = {});

StatusOr<Triangulation> TriangulateOptimal(const StereoRig& rig, const Eigen::Vector2d& uv_left,
                                           const Eigen::Vector2d& uv_right,
                                           const TriangulationOptions& options = {});

// The four reprojection residuals (left u, v, right u, v; projected minus observed, px) of a
// point and their 4x3 Jacobian w.r.t. p_in_sensor. nullopt when the point is not in front of
// both cameras. The building block of TriangulateOptimal, exposed for tests and for solvers
// that refine points.
std::optional<Eigen::Vector4d> StereoReprojectionResiduals(
    const StereoRig& rig, const Eigen::Vector3d& p_in_sensor, const Eigen::Vector2d& uv_left,
    const Eigen::Vector2d& uv_right, Eigen::Matrix<double, 4, 3>* dr_dp = nullptr);

}  // namespace tcpcal
