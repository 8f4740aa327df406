// The `ml` TCP method: maximum likelihood on the measurements themselves (docs/solvers.md).
//
// Pixels: minimise sum_i r_i^T Sigma_i^-1 r_i, r_i = uv_i - (Project_left(p_i),
// Project_right(right_from_left p_i)), p_i = R0 (R_i Pe + T_i) + T0, over R0 (unit quaternion on
// Ceres' QuaternionManifold), T0 and Pe; Sigma_i (4x4) = the centre's covariance + the robot's
// pose noise propagated through the model, J_robot Sigma_robot J_robot^T, recomputed at the
// estimate between solves (propagated covariance rather than error-in-variables: see the docs).
// Points: the same with r_i = p_i,measured - p_i in mm and Sigma_i 3x3.
//
// Robustness (outlier_rejection.h): the solves run under a Huber loss on the whitened residual;
// then each used pose's chi-square (its whitened squared residual, dof 4 or 3) is tested against
// the (1 - alpha) quantile and the worst offender rejected, one at a time, re-solving after
// each, never below min_poses and never when rejecting would make the design degenerate
// (CheckTcpDesign and AnalyzeObservability without it). The final solve is plain least squares
// on the inliers, so the reported covariance (J^T Sigma^-1 J)^-1 is the ML one.
#pragma once

#include <ceres/cost_function.h>

#include <memory>
#include <optional>
#include <vector>

#include "tcpcal/calib/cramer_rao_bound.h"
#include "tcpcal/calib/linear_method.h"
#include "tcpcal/calib/misfit_statistics.h"
#include "tcpcal/calib/observability.h"
#include "tcpcal/calib/robust_start.h"
#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct MaximumLikelihoodOptions {
  // Huber threshold on the norm of a pose's whitened residual (in sigmas) during rejection.
  double huber_threshold = 3.0;
  bool reject_outliers = true;
  // A pose is an outlier when P(chi-square(dof) > its chi2) < this (dof = 4 pixels, 3 points).
  double outlier_probability = 1e-3;
  // Never reject below this many poses (also the minimum to start): 5 with sensor_from_base
  // unknown (9 parameters, and what the linear initialisation needs), 2 with it known.
  int min_poses = 5;
  int min_poses_known_cell = 2;
  // With sensor_from_base unknown, its rotation is learnt from how the target moves in the
  // sensor frame: over an RMS spread s (across the second axis of the motion) with point noise
  // sigma it is known to about sigma / s rad. Tilts that turn about the tool tip itself move the
  // target by only |Pe - pivot| (a fraction of a millimetre with a good nominal TCP), which
  // leaves the solve wandering along a near-null direction; below this spread (mm) the design
  // is refused with the fix (add pure translations) instead. The paper's +-15 mm moves give
  // about 6 mm.
  double min_point_spread_mm = 1.0;
  // Solve, recompute Sigma_i at the estimate, solve again: at most this many solves per stage.
  int max_reweightings = 4;
  int max_iterations = 100;  // Ceres iterations per solve
  // Re-calibration with a known cell: sensor_from_base held fixed, only Pe estimated. Its
  // covariance (6x6: dtheta rad, T0 mm), when known, is propagated into the TCP's.
  std::optional<Rigid3> known_sensor_from_base;
  std::optional<Matrix6d> known_sensor_from_base_covariance;
  // Initial values; nullopt: the linear method (or, with a known cell, the mean per-pose TCP).
  std::optional<CellAndTcp> initial;
  ObservabilityOptions observability;
  LinearMethodOptions linear;
  // The final misfit test (misfit_statistics.h): the total chi2 and the residuals' trend with the
  // pose's rotation, at this significance. Its trend statistic also runs after the first solve:
  // when it fails there, the outlier test looks only for gross outliers (outlier_rejection.h);
  // and at the end over the used poses with the ones that test rejected but a test for gross
  // outliers alone would keep (docs/solvers.md, "The misfit test and the predicted wander").
  MisfitTestOptions misfit;
  // The outlier test is scaled by the residuals' own chi-square scale (outlier_rejection.h).
  // When the final misfit test fails, multiply the covariance by chi2/dof (at least 1): the sigma
  // the observed scatter supports (the residuals of a robot whose kinematic model is off are
  // systematic and inflate every pose alike; the model's sigma would then claim an accuracy the
  // data contradict). false: keep the model's sigma.
  bool inflate_covariance_on_misfit = true;
  // Gross outliers among the poses found and left out before the first estimate (robust_start.h)
  // when sensor_from_base is unknown and no initial values are given.
  RobustStartOptions robust_start;
  void Check() const;
};

StatusOr<TcpEstimate> EstimateTcpMaximumLikelihood(const StereoRig& rig,
                                                   const std::vector<PixelSample>& pixels,
                                                   const NoiseModel& noise,
                                                   const MaximumLikelihoodOptions& options = {});

// The 3-D variant (a laser tracker, or points triangulated elsewhere).
StatusOr<TcpEstimate> EstimateTcpMaximumLikelihood(const std::vector<PointSample>& points,
                                                   const NoiseModel& noise,
                                                   const MaximumLikelihoodOptions& options = {});

// The cost functions the solvers use for one pose: parameter blocks (q_wxyz[4], T0[3], Pe[3]),
// residuals W (measured - predicted) with W^T W = Sigma^-1 (4 pixel or 3 point residuals).
// Exposed for the test of their automatic derivatives against numeric differences.
std::unique_ptr<ceres::CostFunction> MakePixelCost(const StereoRig& rig, const PixelSample& sample,
                                                   const Eigen::Matrix4d& whitening);
std::unique_ptr<ceres::CostFunction> MakePointCost(const PointSample& sample,
                                                   const Eigen::Matrix3d& whitening);

}  // namespace tcpcal
