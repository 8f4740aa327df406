// Pieces every TCP method shares: the (sensor_from_base, Pe) pair a solver produces, residual
// evaluation into a TcpEstimate, and the sandwich covariance of a closed-form estimator.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct CellAndTcp {
  Rigid3 sensor_from_base;
  Eigen::Vector3d tcp_in_flange = Eigen::Vector3d::Zero();  // Pe, mm
};

// The 9-vector (dtheta, dT0, dPe) that takes `from` to `to` in the parameter order of
// tcp_estimate.h: R_to = R_from Exp(dtheta).
Eigen::Matrix<double, 9, 1> ParameterDifference(const CellAndTcp& from, const CellAndTcp& to);

// Residuals (measured - predicted) of point samples at a solution: fills estimate->residuals
// (every sample, rejected = !used[i]), rms, chi2 (whitened by PointSampleCovariance), dof,
// poses_used and residual_unit = "mm". num_free_params: for dof.
void EvaluatePointResiduals(const std::vector<PointSample>& samples, const CellAndTcp& solution,
                            const NoiseModel& noise, const std::vector<bool>& used,
                            int num_free_params, TcpEstimate* estimate);

// The same for pixel samples (residual_unit "px", whitened by PixelSampleCovariance).
// kOutOfRange naming the pose when a predicted point is behind a camera.
Status EvaluatePixelResiduals(const StereoRig& rig, const std::vector<PixelSample>& samples,
                              const CellAndTcp& solution, const NoiseModel& noise,
                              const std::vector<bool>& used, int num_free_params,
                              TcpEstimate* estimate);

// First-order covariance of a closed-form estimator f(points) by the sandwich rule:
// Sigma = G diag(Sigma_i) G^T with G = d f / d p (central differences, step 1 % of each
// coordinate's sigma) and Sigma_i = PointSampleCovariance at the solution. This is the honest
// covariance of *that* estimator (not the ML bound), whatever weighting it uses.
using PointEstimator = std::function<StatusOr<CellAndTcp>(const std::vector<PointSample>&)>;
StatusOr<Matrix9d> SandwichCovariance(const PointEstimator& estimator,
                                      const std::vector<PointSample>& samples,
                                      const CellAndTcp& solution, const NoiseModel& noise);

}  // namespace tcpcal
