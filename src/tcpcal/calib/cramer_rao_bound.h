// Information matrices of the TCP model and the covariances derived from them.
//
// For independent Gaussian measurements z_i = h_i(x) + e_i, e_i ~ N(0, Sigma_i), the Fisher
// information is F(x) = sum_i J_i^T Sigma_i^-1 J_i with J_i = dh_i/dx; any unbiased estimator
// has covariance >= F(x_true)^-1 (the Cramer-Rao bound), and the ML estimate's covariance is
// F(x_hat)^-1 to first order. Here x = (dtheta, T0, Pe) (tcp_estimate.h), and the robot's pose
// error is folded into Sigma_i = Sigma_own + J_robot Sigma_robot J_robot^T (docs/solvers.md:
// this is exactly the information after marginalising per-pose robot errors with a Gaussian
// prior, to first order). For rotations the bound is on the tangent space (Smith 2005; Boumal
// 2013), which is how the covariance here is parameterised.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tcp_fit.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

// sum_i J_i^T Sigma_i^-1 J_i over pixel measurements at `at`. own_covariance_px2: per pose, or
// empty for noise.sigma_px^2 I. kOutOfRange when a point is behind a camera.
StatusOr<Matrix9d> PixelInformationMatrix(const StereoRig& rig,
                                          const std::vector<Rigid3>& base_from_flange,
                                          const std::vector<Eigen::Matrix4d>& own_covariance_px2,
                                          const CellAndTcp& at, const NoiseModel& noise);

// The same for 3-D point measurements (own_covariance_mm2 per pose, or empty for
// noise.point_sigma_mm^2 I).
Matrix9d PointInformationMatrix(const std::vector<Rigid3>& base_from_flange,
                                const std::vector<Eigen::Matrix3d>& own_covariance_mm2,
                                const CellAndTcp& at, const NoiseModel& noise);

// The covariance of (dtheta, T0, Pe) from an information matrix. With sensor_from_base known,
// only Pe is estimated: its block is the inverse of the Pe information plus, when the known
// cell has a covariance (6x6, dtheta then T0), its effect through dPe/dcell = -F_PP^-1 F_Pc;
// the cell's own block is then that covariance. kDegenerate when the matrix to invert is
// singular (an unobservable direction).
StatusOr<Matrix9d> CovarianceFromInformation(const Matrix9d& information,
                                             bool sensor_from_base_known,
                                             const std::optional<Matrix6d>& cell_covariance = {});

// The Cramer-Rao bound of a design: CovarianceFromInformation at the true parameters with the
// noise model (robot noise included).
StatusOr<Matrix9d> CramerRaoBound(const StereoRig& rig, const std::vector<Rigid3>& base_from_flange,
                                  const CellAndTcp& gt, const NoiseModel& noise,
                                  bool sensor_from_base_known = false);
StatusOr<Matrix9d> CramerRaoBound(const std::vector<Rigid3>& base_from_flange, const CellAndTcp& gt,
                                  const NoiseModel& noise, bool sensor_from_base_known = false);

}  // namespace tcpcal
