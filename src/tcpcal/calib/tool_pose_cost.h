// One robot pose in the tool-frame solve (tool_frame.h, docs/solvers.md "Tool frame"): the
// pixels of a target on the tool, with their Jacobians, and the pose's whitened cost.
//
// Parameter order of the Jacobians (12), as tool_frame.h's covariances:
//   [0:3) dtheta of sensor_from_base (R0 Exp(dtheta), rad), [3:6) T0 (mm),
//   [6:9) phi of flange_from_tool (R_ft Exp(phi): a rotation in the TOOL frame, rad),
//   [9:12) T_ft (mm).
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/geometry/rigid3.h"

namespace tcpcal {

inline constexpr int kToolRotationIndex = 6;
inline constexpr int kToolTranslationIndex = 9;

// The pixels (u_l, v_l, u_r, v_r) of the target at p_in_tool seen at a pose, with their
// Jacobians w.r.t. the 12 parameters (order above) and the robot's pose error (d_rot, d_t of
// measurement_model.h). false when the target is behind a camera. The rig comes as its
// numbers (StereoRigParams(rig)), unpacked once for the solver's inner loop.
bool PredictTargetPixels(const StereoRigParams& rig, const Rigid3& base_from_flange,
                         const Rigid3& sensor_from_base, const Rigid3& flange_from_tool,
                         const Eigen::Vector3d& p_in_tool, Eigen::Vector4d* uv,
                         Eigen::Matrix<double, 4, 12>* d_params = nullptr,
                         Eigen::Matrix<double, 4, 6>* d_robot = nullptr);

// The cost of one pose in the solve: parameter blocks (q0_wxyz[4], T0[3], q_ft_wxyz[4],
// T_ft[3]) for sensor_from_base and flange_from_tool (the quaternions on Ceres'
// QuaternionManifold), residuals W (measured_px - predicted) for the targets at p_in_tool in
// order, 4 each (u_l, v_l, u_r, v_r), with W (4K x 4K, lower triangular) whitening the pose's
// covariance. Analytic Jacobians from PredictTargetPixels; Evaluate returns false when a
// target is behind a camera.
std::unique_ptr<ceres::CostFunction> MakeToolPoseCost(const StereoRigParams& rig,
                                                      const Rigid3& base_from_flange,
                                                      std::vector<Eigen::Vector3d> p_in_tool,
                                                      Eigen::VectorXd measured_px,
                                                      Eigen::MatrixXd whitening);

// The unit quaternion of a parameter block (w, x, y, z), normalised.
Eigen::Quaterniond QuaternionFromWxyz(const double* q_wxyz);

}  // namespace tcpcal
