#include "tcpcal/calib/tool_pose_cost.h"

#include <cmath>
#include <utility>

#include "tcpcal/calib/measurement_jacobian.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

// d(dtheta)/d(q) for a rotation R(q / |q|) = R(q_hat) Exp(dtheta): dq = q_hat (0, dtheta / 2)
// to first order, so dtheta = 2 vec(conj(q_hat) dq) = 2 [-v | w I - [v]x] dq, divided by |q|
// for the normalisation (whose radial direction it annihilates). 3 x 4, columns (w, x, y, z).
Eigen::Matrix<double, 3, 4> TangentFromQuaternion(const double* q_wxyz) {
  const double norm = std::sqrt(q_wxyz[0] * q_wxyz[0] + q_wxyz[1] * q_wxyz[1] +
                                q_wxyz[2] * q_wxyz[2] + q_wxyz[3] * q_wxyz[3]);
  const double w = q_wxyz[0] / norm;
  const Eigen::Vector3d v = Eigen::Vector3d(q_wxyz[1], q_wxyz[2], q_wxyz[3]) / norm;
  Eigen::Matrix<double, 3, 4> m;
  m.col(0) = -v;
  m.rightCols<3>() = w * Eigen::Matrix3d::Identity() - Hat(v);
  return (2.0 / norm) * m;
}

// Whitened residuals of one pose, W (measured - predicted), over the blocks (q0_wxyz[4], T0[3],
// q_ft_wxyz[4], T_ft[3]), with the analytic Jacobians of PredictTargetPixels: the tangent
// columns (right perturbations of R0 and R_ft) times TangentFromQuaternion for the quaternion
// blocks. The quaternions are normalised here, so the Jacobians' radial direction is zero.
class ToolPoseCost final : public ceres::CostFunction {
 public:
  ToolPoseCost(const StereoRigParams& rig, const Rigid3& base_from_flange,
               std::vector<Eigen::Vector3d> p_in_tool, Eigen::VectorXd measured_px,
               Eigen::MatrixXd whitening)
      : rig_(rig),
        base_from_flange_(base_from_flange),
        p_in_tool_(std::move(p_in_tool)),
        measured_px_(std::move(measured_px)),
        whitening_(std::move(whitening)) {
    TCPCAL_CHECK(measured_px_.size() == 4 * static_cast<int>(p_in_tool_.size()));
    TCPCAL_CHECK(whitening_.rows() == measured_px_.size() &&
                 whitening_.cols() == measured_px_.size());
    set_num_residuals(static_cast<int>(measured_px_.size()));
    *mutable_parameter_block_sizes() = {4, 3, 4, 3};
  }

  bool Evaluate(double const* const* blocks, double* residuals, double** jacobians) const override {
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const int n = num_residuals();
    // A step Ceres tries may be non-finite: an invalid step, not a programmer error.
    for (int b = 0; b < 4; ++b)
      for (int k = 0; k < parameter_block_sizes()[b]; ++k)
        if (!std::isfinite(blocks[b][k])) return false;
    const Rigid3 sensor_from_base(QuaternionFromWxyz(blocks[0]),
                                  Eigen::Vector3d(blocks[1][0], blocks[1][1], blocks[1][2]));
    const Rigid3 flange_from_tool(QuaternionFromWxyz(blocks[2]),
                                  Eigen::Vector3d(blocks[3][0], blocks[3][1], blocks[3][2]));
    const bool want_jacobians = jacobians != nullptr;
    Eigen::VectorXd error(n);
    Eigen::MatrixXd d_params(want_jacobians ? n : 0, 12);
    for (size_t s = 0; s < p_in_tool_.size(); ++s) {
      const int row = 4 * static_cast<int>(s);
      Eigen::Vector4d uv;
      Eigen::Matrix<double, 4, 12> d;
      if (!PredictTargetPixels(rig_, base_from_flange_, sensor_from_base, flange_from_tool,
                               p_in_tool_[s], &uv, want_jacobians ? &d : nullptr, nullptr))
        return false;
      error.segment<4>(row) = measured_px_.segment<4>(row) - uv;
      if (want_jacobians) d_params.middleRows<4>(row) = d;
    }
    Eigen::Map<Eigen::VectorXd>(residuals, n) = whitening_ * error;
    if (!want_jacobians) return true;
    // residual = W (z - h): d residual = -W dh.
    const Eigen::MatrixXd d_residual = -whitening_ * d_params;
    if (jacobians[0] != nullptr)
      Eigen::Map<RowMajor>(jacobians[0], n, 4) =
          d_residual.leftCols<3>() * TangentFromQuaternion(blocks[0]);
    if (jacobians[1] != nullptr)
      Eigen::Map<RowMajor>(jacobians[1], n, 3) = d_residual.middleCols<3>(3);
    if (jacobians[2] != nullptr)
      Eigen::Map<RowMajor>(jacobians[2], n, 4) =
          d_residual.middleCols<3>(kToolRotationIndex) * TangentFromQuaternion(blocks[2]);
    if (jacobians[3] != nullptr)
      Eigen::Map<RowMajor>(jacobians[3], n, 3) = d_residual.middleCols<3>(kToolTranslationIndex);
    return true;
  }

 private:
  StereoRigParams rig_;
  Rigid3 base_from_flange_;
  std::vector<Eigen::Vector3d> p_in_tool_;  // per sighting
  Eigen::VectorXd measured_px_;             // 4 per sighting
  Eigen::MatrixXd whitening_;               // lower triangular
};

}  // namespace

bool PredictTargetPixels(const StereoRigParams& rig, const Rigid3& base_from_flange,
                         const Rigid3& sensor_from_base, const Rigid3& flange_from_tool,
                         const Eigen::Vector3d& p_in_tool, Eigen::Vector4d* uv,
                         Eigen::Matrix<double, 4, 12>* d_params,
                         Eigen::Matrix<double, 4, 6>* d_robot) {
  const CellAndTcp point{sensor_from_base, flange_from_tool * p_in_tool};
  MeasurementJacobians<4> j;
  if (!PixelMeasurementJacobians(rig, base_from_flange, point, &j)) return false;
  *uv = j.prediction;
  if (d_params != nullptr) {
    d_params->leftCols<6>() = j.d_params.leftCols<6>();
    const Eigen::Matrix<double, 4, 3> d_point = j.d_params.rightCols<3>();
    // P = R_ft Exp(phi) p + T_ft: dP/dphi = -R_ft [p]x, dP/dT_ft = I.
    d_params->middleCols<3>(kToolRotationIndex) =
        -d_point * flange_from_tool.RotationMatrix() * Hat(p_in_tool);
    d_params->middleCols<3>(kToolTranslationIndex) = d_point;
  }
  if (d_robot != nullptr) *d_robot = j.d_robot;
  return true;
}

Eigen::Quaterniond QuaternionFromWxyz(const double* q_wxyz) {
  return Eigen::Quaterniond(q_wxyz[0], q_wxyz[1], q_wxyz[2], q_wxyz[3]).normalized();
}

std::unique_ptr<ceres::CostFunction> MakeToolPoseCost(const StereoRigParams& rig,
                                                      const Rigid3& base_from_flange,
                                                      std::vector<Eigen::Vector3d> p_in_tool,
                                                      Eigen::VectorXd measured_px,
                                                      Eigen::MatrixXd whitening) {
  return std::make_unique<ToolPoseCost>(rig, base_from_flange, std::move(p_in_tool),
                                        std::move(measured_px), std::move(whitening));
}

}  // namespace tcpcal
