// Jacobians of the measurement model (measurement_model.h) w.r.t. the 9 parameters of
// tcp_estimate.h (dtheta right perturbation of R0, T0, Pe) and w.r.t. the 6 robot pose errors
// (d_rot, d_t), by Ceres automatic differentiation of the same templated prediction the solver
// uses. They build the information matrix J^T Sigma^-1 J (covariance and Cramer-Rao bound)
// and propagate robot noise into a measurement's covariance.
#pragma once

#include <Eigen/Core>

#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/calib/tcp_fit.h"
#include "tcpcal/geometry/rigid3.h"

namespace tcpcal {

template <int N>
struct MeasurementJacobians {
  Eigen::Matrix<double, N, 1> prediction;  // uv (px) or p_in_sensor (mm)
  Eigen::Matrix<double, N, 9> d_params;    // w.r.t. (dtheta, T0, Pe)
  Eigen::Matrix<double, N, 6> d_robot;     // w.r.t. (d_rot, d_t)
};

// false when the point is not in front of both cameras.
bool PixelMeasurementJacobians(const StereoRigParams& rig, const Rigid3& base_from_flange,
                               const CellAndTcp& at, MeasurementJacobians<4>* out);
void PointMeasurementJacobians(const Rigid3& base_from_flange, const CellAndTcp& at,
                               MeasurementJacobians<3>* out);

}  // namespace tcpcal
