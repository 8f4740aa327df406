#include "tcpcal/calib/tool_frame_solver.h"

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "tcpcal/calib/ceres_solve.h"
#include "tcpcal/calib/tool_pose_cost.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/linear_algebra.h"

namespace tcpcal::tool_frame_internal {
namespace {

// Two unit vectors completing `u` to an orthonormal basis (columns).
Eigen::Matrix<double, 3, 2> PerpendicularBasis(const Eigen::Vector3d& u) {
  const Eigen::Vector3d seed =
      std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Matrix<double, 3, 2> b;
  b.col(0) = u.cross(seed).normalized();
  b.col(1) = u.cross(b.col(0)).normalized();
  return b;
}

// Lower-triangular W with W^T W = sigma^-1.
std::optional<Eigen::MatrixXd> Whitening(const Eigen::MatrixXd& sigma) {
  const Eigen::LLT<Eigen::MatrixXd> llt(sigma);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::MatrixXd l = llt.matrixL();
  return Eigen::MatrixXd(l.triangularView<Eigen::Lower>().solve(
      Eigen::MatrixXd::Identity(sigma.rows(), sigma.cols())));
}

std::array<double, 4> Wxyz(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

}  // namespace

bool Linearise(const StereoRigParams& rig, const std::vector<ToolTarget>& targets,
               const PoseData& pose, const Params& at, const NoiseModel& noise,
               PoseLinearisation* out) {
  const int n = 4 * static_cast<int>(pose.sightings.size());
  out->prediction.resize(n);
  out->d_params.setZero(n, 12);
  out->sigma.setZero(n, n);
  Eigen::MatrixXd d_robot(n, 6);
  for (size_t s = 0; s < pose.sightings.size(); ++s) {
    const Sighting& sighting = pose.sightings[s];
    const int row = 4 * static_cast<int>(s);
    Eigen::Vector4d uv;
    Eigen::Matrix<double, 4, 12> d_params;
    Eigen::Matrix<double, 4, 6> d_rob;
    if (!PredictTargetPixels(rig, pose.base_from_flange, at.sensor_from_base, at.flange_from_tool,
                             targets[sighting.target].p_in_tool, &uv, &d_params, &d_rob))
      return false;
    out->prediction.segment<4>(row) = uv;
    out->d_params.middleRows<4>(row) = d_params;
    d_robot.middleRows<4>(row) = d_rob;
    out->sigma.block<4, 4>(row, row) = sighting.own;
  }
  out->sigma += d_robot * RobotPoseCovariance(noise) * d_robot.transpose();
  return true;
}

Eigen::MatrixXd ToolFrameSolver::FreeBasis() const {
  std::vector<Eigen::VectorXd> columns;
  auto unit = [](int i) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(12);
    e(i) = 1.0;
    return e;
  };
  if (!known_cell())
    for (int i = 0; i < 6; ++i) columns.push_back(unit(i));
  if (observability_ == ToolFrameObservability::kFull) {
    for (int i = 0; i < 3; ++i) columns.push_back(unit(kToolRotationIndex + i));
  } else {
    const Eigen::Matrix<double, 3, 2> b = PerpendicularBasis(axis_in_tool_);
    for (int c = 0; c < 2; ++c) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(12);
      e.segment<3>(kToolRotationIndex) = b.col(c);
      columns.push_back(e);
    }
  }
  for (int i = 0; i < 3; ++i) columns.push_back(unit(kToolTranslationIndex + i));
  Eigen::MatrixXd s(12, static_cast<int>(columns.size()));
  for (size_t c = 0; c < columns.size(); ++c) s.col(static_cast<int>(c)) = columns[c];
  return s;
}

double ToolFrameSolver::Chi2Without(int i, size_t s, const Params& at) const {
  PoseData reduced = poses_[i];
  TCPCAL_CHECK(s < reduced.sightings.size() && reduced.sightings.size() >= 2);
  reduced.sightings.erase(reduced.sightings.begin() + static_cast<std::ptrdiff_t>(s));
  return Chi2Of(reduced, at, nullptr);
}

Status ToolFrameSolver::Solve(const std::vector<bool>& used, bool robust, Params* current) const {
  for (int pass = 0; pass < options_.max_reweightings; ++pass) {
    const Params previous = *current;
    std::array<double, 4> q0 = Wxyz(current->sensor_from_base.rotation);
    std::array<double, 4> qft = Wxyz(current->flange_from_tool.rotation);
    Eigen::Vector3d t0 = current->sensor_from_base.translation;
    Eigen::Vector3d tft = current->flange_from_tool.translation;
    ceres::Problem problem;
    for (size_t i = 0; i < poses_.size(); ++i) {
      if (!used[i]) continue;
      PoseLinearisation lin;
      if (!Linearise(rig_params_, targets_, poses_[i], *current, noise_, &lin))
        return OutOfRange("pose " + poses_[i].id + ": a target is predicted behind a camera");
      const std::optional<Eigen::MatrixXd> w = Whitening(lin.sigma);
      if (!w)
        return InvalidArgument("pose " + poses_[i].id +
                               ": its covariance is not positive definite");
      std::vector<Eigen::Vector3d> p_in_tool;
      for (const Sighting& s : poses_[i].sightings)
        p_in_tool.push_back(targets_[s.target].p_in_tool);
      const int n = static_cast<int>(lin.prediction.size());
      ceres::CostFunction* cost =
          MakeToolPoseCost(rig_params_, poses_[i].base_from_flange, std::move(p_in_tool),
                           Measured(static_cast<int>(i)), *w)
              .release();
      // Huber on the pose's whitened norm scale: 3 sigma per residual dimension.
      ceres::LossFunction* loss = robust ? new ceres::HuberLoss(3.0 * std::sqrt(n / 4.0)) : nullptr;
      problem.AddResidualBlock(cost, loss, q0.data(), t0.data(), qft.data(), tft.data());
    }
    problem.SetManifold(q0.data(), new ceres::QuaternionManifold);
    problem.SetManifold(qft.data(), new ceres::QuaternionManifold);
    if (known_cell()) {
      problem.SetParameterBlockConstant(q0.data());
      problem.SetParameterBlockConstant(t0.data());
    }
    // The turn about the axis of collinear targets is a null direction of the Jacobian:
    // Levenberg-Marquardt's damping keeps it where the initialisation put it, and
    // FixTurnAboutAxis() removes what round-off adds.
    const Status solved =
        SolveDenseProblem(&problem, options_.max_iterations, "the tool-frame solve");
    if (!solved.ok()) return solved;
    current->sensor_from_base = Rigid3(QuaternionFromWxyz(q0.data()), t0);
    current->flange_from_tool = Rigid3(QuaternionFromWxyz(qft.data()), tft);
    FixTurnAboutAxis(current);
    if (!t0.allFinite() || !tft.allFinite())
      return NotConverged("the tool-frame solve produced a non-finite result");
    const double step =
        (previous.flange_from_tool.translation - current->flange_from_tool.translation).norm() +
        (previous.sensor_from_base.translation - current->sensor_from_base.translation).norm();
    const double turn =
        previous.flange_from_tool.rotation.angularDistance(current->flange_from_tool.rotation) +
        previous.sensor_from_base.rotation.angularDistance(current->sensor_from_base.rotation);
    if (step < 1e-10 && turn < 1e-13) break;
  }
  return Status::Ok();
}

void ToolFrameSolver::FixTurnAboutAxis(Params* p) const {
  if (observability_ != ToolFrameObservability::kAxis) return;
  const Eigen::Vector3d axis_in_flange = p->flange_from_tool.rotation * axis_in_tool_;
  p->flange_from_tool.rotation = RotationBetween(axis_in_tool_, axis_in_flange).normalized();
}

StatusOr<Matrix12d> ToolFrameSolver::CovarianceAt(const std::vector<bool>& used,
                                                  const Params& at) const {
  Matrix12d info = Matrix12d::Zero();
  for (size_t i = 0; i < poses_.size(); ++i) {
    if (!used[i]) continue;
    PoseLinearisation lin;
    if (!Linearise(rig_params_, targets_, poses_[i], at, noise_, &lin))
      return OutOfRange("pose " + poses_[i].id + ": a target is predicted behind a camera");
    info += lin.d_params.transpose() * lin.sigma.ldlt().solve(lin.d_params);
  }
  return CovarianceFromToolInformation(info);
}

StatusOr<Matrix12d> ToolFrameSolver::CovarianceFromToolInformation(const Matrix12d& info) const {
  const Eigen::MatrixXd s = FreeBasis();
  const Eigen::MatrixXd info_free = s.transpose() * info * s;
  const SymmetricEigen<Eigen::Dynamic> eig(info_free);
  const double largest = eig.eigenvalues().maxCoeff();
  if (!(eig.eigenvalues().minCoeff() > 1e-12 * largest))
    return Degenerate(
        "the tool frame is not determined by these poses and targets (an unobservable "
        "direction): use poses that tilt the tool about at least two different axes");
  const Eigen::MatrixXd cov_free = info_free.inverse();
  Eigen::MatrixXd cov = s * cov_free * s.transpose();
  if (known_cell() && options_.known_sensor_from_base_covariance.has_value()) {
    // y depends on the fixed cell c through dy/dc = -F_yy^-1 S^T F_xc.
    const Eigen::MatrixXd d_y_d_cell = -cov_free * s.transpose() * info.leftCols<6>();
    const Eigen::MatrixXd d_x_d_cell = s * d_y_d_cell;
    cov += d_x_d_cell * (*options_.known_sensor_from_base_covariance) * d_x_d_cell.transpose();
    cov.topLeftCorner<6, 6>().setZero();
    cov.topRightCorner<6, 6>().setZero();
    cov.bottomLeftCorner<6, 6>().setZero();
  }
  return Matrix12d(cov);
}

double ToolFrameSolver::Chi2Of(const PoseData& pose, const Params& at, double* rms_px) const {
  PoseLinearisation lin;
  if (!Linearise(rig_params_, targets_, pose, at, noise_, &lin))
    return std::numeric_limits<double>::infinity();
  const Eigen::VectorXd r = MeasuredOf(pose) - lin.prediction;
  if (rms_px != nullptr) *rms_px = std::sqrt(r.squaredNorm() / static_cast<double>(r.size()));
  return r.dot(lin.sigma.ldlt().solve(r));
}

Eigen::VectorXd ToolFrameSolver::MeasuredOf(const PoseData& pose) {
  Eigen::VectorXd z(4 * pose.sightings.size());
  for (size_t s = 0; s < pose.sightings.size(); ++s)
    z.segment<4>(4 * static_cast<int>(s)) = pose.sightings[s].uv;
  return z;
}

}  // namespace tcpcal::tool_frame_internal
