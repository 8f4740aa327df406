#include "tcpcal/robot/serial_chain.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

struct Frame {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Frame operator*(const Frame& b) const { return {r * b.r, r * b.p + p}; }
};

Frame FromRigid(const Rigid3& t) { return {t.RotationMatrix(), t.translation}; }

Frame RotX(double angle) {
  return {Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix(),
          Eigen::Vector3d::Zero()};
}
Frame RotZ(double angle) {
  return {Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
          Eigen::Vector3d::Zero()};
}
Frame Trans(double x, double z) { return {Eigen::Matrix3d::Identity(), Eigen::Vector3d(x, 0, z)}; }

// Walks the chain once. Both conventions are "fixed part * Rz(theta) * fixed part", so the
// joint axis is always z of the frame just before Rz(theta).
Frame WalkChain(const SerialChainParameters& params, const Joints& q_serial,
                std::array<Eigen::Vector3d, kNumJoints>* axes,
                std::array<Eigen::Vector3d, kNumJoints>* points) {
  Frame acc = FromRigid(params.base_from_frame0);
  for (int i = 0; i < kNumJoints; ++i) {
    const DhRow& row = params.dh[i];
    const double theta = q_serial[i] + row.theta_offset_rad;
    if (params.convention == DhConvention::kModified) {
      acc = acc * RotX(row.alpha_rad) * Trans(row.a_mm, 0.0);
    }
    if (axes != nullptr) (*axes)[i] = acc.r.col(2);
    if (points != nullptr) (*points)[i] = acc.p;
    if (params.convention == DhConvention::kModified) {
      acc = acc * RotZ(theta) * Trans(0.0, row.d_mm);
    } else {
      acc = acc * RotZ(theta) * Trans(row.a_mm, row.d_mm) * RotX(row.alpha_rad);
    }
  }
  return acc * FromRigid(params.frame6_from_flange);
}

Rigid3 ToRigid(const Frame& f) { return Rigid3(Eigen::Quaterniond(f.r).normalized(), f.p); }

std::string FormatDeg(double rad) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f", rad * kRadToDeg);
  return buf;
}

// How far each controller joint lies outside its limit (0 inside), rad.
double LimitViolation(const SerialChain& chain, const Joints& q_serial) {
  const Joints q_controller = chain.ControllerFromSerialJoints(q_serial);
  double violation = 0.0;
  for (int k = 0; k < kNumJoints; ++k) {
    const JointLimit& lim = chain.params().controller_limits[k];
    violation += std::max(0.0, lim.min_rad - q_controller[k]);
    violation += std::max(0.0, q_controller[k] - lim.max_rad);
  }
  return violation;
}

// A revolute joint repeats every turn, so q_serial_k + 2 pi n is the same pose; pick the turn
// that best satisfies the limits (joints 4 and 6 of most robots span more than one turn, and an
// iteration started elsewhere may end a turn away).
Joints WrapIntoLimits(const SerialChain& chain, Joints q_serial) {
  for (int k = 0; k < kNumJoints; ++k) {
    Joints best = q_serial;
    double best_violation = LimitViolation(chain, q_serial);
    for (int n = -2; n <= 2; ++n) {
      if (n == 0) continue;
      Joints candidate = q_serial;
      candidate[k] += 2.0 * M_PI * n;
      const double violation = LimitViolation(chain, candidate);
      if (violation < best_violation) {
        best_violation = violation;
        best = candidate;
      }
    }
    q_serial = best;
  }
  return q_serial;
}

struct PoseError {
  Vector6d e;  // [dp (mm); weight * dtheta (mm)], target minus current, base frame
  double position_mm = 0.0;
  double rotation_rad = 0.0;
  double cost() const { return e.squaredNorm(); }
};

PoseError ComputePoseError(const SerialChain& chain, const Rigid3& target, const Joints& q_serial,
                           double rotation_weight_mm) {
  const Rigid3 current = chain.BaseFromFlange(q_serial);
  PoseError err;
  const Eigen::Vector3d dp = target.translation - current.translation;
  // Left error, matching the base-frame angular rows of the Jacobian.
  const Eigen::Vector3d dw =
      RotationVectorFromQuaternion(target.rotation * current.rotation.conjugate());
  err.e << dp, rotation_weight_mm * dw;
  err.position_mm = dp.norm();
  err.rotation_rad = dw.norm();
  return err;
}

struct Attempt {
  Joints q_serial;
  PoseError error;
  int iterations = 0;
  bool converged = false;
  bool stalled = false;  // stopped at a stationary point of the cost
};

bool WithinTolerance(const PoseError& err, const IkOptions& options) {
  return err.position_mm <= options.position_tolerance_mm &&
         err.rotation_rad <= options.rotation_tolerance_rad;
}

// One Levenberg-Marquardt run from q0. The unknowns are the CONTROLLER joints, in which the
// limits are a box: joints resting on a limit whose descent direction points outward are held
// fixed for that step (an active set), the others take the damped step and are clamped. Plain
// clamping without the active set stalls in limit corners far more often.
Attempt RunAttempt(const SerialChain& chain, const Rigid3& target, const Joints& q0,
                   const IkOptions& options, bool clamp) {
  const Matrix6d& serial_from_controller = chain.serial_from_controller();
  Attempt out;
  out.q_serial = clamp ? chain.ClampToLimits(q0) : q0;
  out.error = ComputePoseError(chain, target, out.q_serial, options.rotation_weight_mm);
  double mu = -1.0;
  int rejections = 0;
  // Costs of the last kWindow iterations: an attempt that creeps (a stationary point with a
  // non-zero error, approached linearly) is stalled, not short of iterations.
  constexpr int kWindow = 10;
  constexpr double kCreepRelative = 1e-9;
  std::array<double, kWindow> recent_costs;
  for (; out.iterations < options.max_iterations; ++out.iterations) {
    if (WithinTolerance(out.error, options)) {
      out.converged = true;
      return out;
    }
    double& slot = recent_costs[out.iterations % kWindow];
    if (out.iterations >= kWindow && slot - out.error.cost() <= kCreepRelative * slot) {
      out.stalled = true;
      return out;
    }
    slot = out.error.cost();
    const Joints q_controller = chain.ControllerFromSerialJoints(out.q_serial);
    Matrix6d jac = chain.Jacobian(out.q_serial) * serial_from_controller;
    jac.bottomRows<3>() *= options.rotation_weight_mm;
    Matrix6d jtj = jac.transpose() * jac;
    Vector6d g = jac.transpose() * out.error.e;
    const double scale = std::max(jtj.diagonal().maxCoeff(), 1e-300);
    if (mu < 0.0) mu = options.initial_damping * scale;
    if (clamp) {
      for (int k = 0; k < kNumJoints; ++k) {
        const JointLimit& lim = chain.params().controller_limits[k];
        const bool blocked = (q_controller[k] <= lim.min_rad + kJointLimitSlackRad && g[k] < 0.0) ||
                             (q_controller[k] >= lim.max_rad - kJointLimitSlackRad && g[k] > 0.0);
        if (!blocked) continue;
        // Decouple joint k: its row and column become the identity, its gradient zero.
        jtj.row(k).setZero();
        jtj.col(k).setZero();
        jtj(k, k) = scale;
        g[k] = 0.0;
      }
    }
    // Retry with more damping until the cost falls; a rise of mu past any useful size means
    // no nearby joint angles do better: a stationary point (the workspace edge or a limit).
    bool accepted = false;
    while (!accepted) {
      Vector6d step = (jtj + mu * Matrix6d::Identity()).ldlt().solve(g);
      const double step_max = step.cwiseAbs().maxCoeff();
      if (step_max > options.max_step_rad) step *= options.max_step_rad / step_max;
      Joints q_new = chain.SerialFromControllerJoints(q_controller + step);
      if (clamp) q_new = chain.ClampToLimits(q_new);
      const PoseError err_new = ComputePoseError(chain, target, q_new, options.rotation_weight_mm);
      if (err_new.cost() < out.error.cost()) {
        out.q_serial = q_new;
        out.error = err_new;
        mu = std::max(mu * 0.1, 1e-15 * scale);
        accepted = true;
        rejections = 0;
      } else {
        mu *= 10.0;
        if (mu > 1e10 * scale || ++rejections > 40) {
          out.stalled = true;
          return out;
        }
      }
    }
  }
  out.converged = WithinTolerance(out.error, options);
  return out;
}

// Runs every attempt (seed first, then random restarts) and keeps the first success or the
// lowest-cost failure.
Attempt RunAttempts(const SerialChain& chain, const Rigid3& target, const Joints& seed,
                    const IkOptions& options, bool clamp, int* total_iterations,
                    int* total_attempts) {
  std::mt19937_64 rng(options.restart_seed);
  Attempt best;
  bool have_best = false;
  for (int a = 0; a < options.max_attempts; ++a) {
    const Joints q0 = a == 0 ? seed : chain.RandomJointsWithinLimits(rng);
    Attempt attempt = RunAttempt(chain, target, q0, options, clamp);
    *total_iterations += attempt.iterations;
    ++*total_attempts;
    if (attempt.converged) {
      attempt.q_serial = WrapIntoLimits(chain, attempt.q_serial);
      if (!clamp || chain.WithinLimits(attempt.q_serial)) return attempt;
    }
    if (!have_best || attempt.error.cost() < best.error.cost()) {
      best = attempt;
      have_best = true;
    }
  }
  return best;
}

}  // namespace

void SerialChainParameters::Check() const {
  for (int i = 0; i < kNumJoints; ++i) {
    const DhRow& row = dh[i];
    TCPCAL_CHECK_MSG(std::isfinite(row.a_mm) && std::isfinite(row.alpha_rad) &&
                         std::isfinite(row.d_mm) && std::isfinite(row.theta_offset_rad),
                     name << ": DH row " << i + 1 << " not finite");
    const JointLimit& lim = controller_limits[i];
    TCPCAL_CHECK_MSG(
        std::isfinite(lim.min_rad) && std::isfinite(lim.max_rad) && lim.min_rad <= lim.max_rad,
        name << ": joint " << i + 1 << " limits [" << lim.min_rad << ", " << lim.max_rad << "]");
  }
  TCPCAL_CHECK_MSG(
      controller_from_serial.allFinite() && std::abs(controller_from_serial.determinant()) > 1e-9,
      name << ": controller_from_serial is not invertible");
  TCPCAL_CHECK(base_from_frame0.translation.allFinite());
  TCPCAL_CHECK(frame6_from_flange.translation.allFinite());
}

SerialChain::SerialChain(const SerialChainParameters& params) : params_(params) {
  params_.Check();
  serial_from_controller_ = params_.controller_from_serial.inverse();
}

Rigid3 SerialChain::BaseFromFlange(const Joints& q_serial) const {
  return ToRigid(WalkChain(params_, q_serial, nullptr, nullptr));
}

Matrix6d SerialChain::Jacobian(const Joints& q_serial) const {
  std::array<Eigen::Vector3d, kNumJoints> axes, points;
  const Frame flange = WalkChain(params_, q_serial, &axes, &points);
  Matrix6d jac;
  for (int k = 0; k < kNumJoints; ++k) {
    jac.block<3, 1>(0, k) = axes[k].cross(flange.p - points[k]);
    jac.block<3, 1>(3, k) = axes[k];
  }
  return jac;
}

Joints SerialChain::ControllerFromSerialJoints(const Joints& q_serial) const {
  return params_.controller_from_serial * q_serial;
}

Joints SerialChain::SerialFromControllerJoints(const Joints& q_controller) const {
  return serial_from_controller_ * q_controller;
}

Status SerialChain::CheckLimits(const Joints& q_serial, double tolerance_rad) const {
  const Joints q_controller = ControllerFromSerialJoints(q_serial);
  for (int k = 0; k < kNumJoints; ++k) {
    const JointLimit& lim = params_.controller_limits[k];
    if (q_controller[k] < lim.min_rad - tolerance_rad ||
        q_controller[k] > lim.max_rad + tolerance_rad || !std::isfinite(q_controller[k])) {
      std::ostringstream os;
      os << "joint limits: controller joint " << k + 1 << " = " << FormatDeg(q_controller[k])
         << " deg outside [" << FormatDeg(lim.min_rad) << ", " << FormatDeg(lim.max_rad) << "] deg";
      return OutOfRange(os.str());
    }
  }
  return Status::Ok();
}

Joints SerialChain::ClampToLimits(const Joints& q_serial) const {
  Joints q_controller = ControllerFromSerialJoints(q_serial);
  for (int k = 0; k < kNumJoints; ++k) {
    const JointLimit& lim = params_.controller_limits[k];
    q_controller[k] = std::clamp(q_controller[k], lim.min_rad, lim.max_rad);
  }
  return SerialFromControllerJoints(q_controller);
}

void IkOptions::Check() const {
  TCPCAL_CHECK_MSG(position_tolerance_mm > 0.0 && std::isfinite(position_tolerance_mm),
                   "position_tolerance_mm = " << position_tolerance_mm);
  TCPCAL_CHECK_MSG(rotation_tolerance_rad > 0.0 && std::isfinite(rotation_tolerance_rad),
                   "rotation_tolerance_rad = " << rotation_tolerance_rad);
  TCPCAL_CHECK_MSG(max_iterations > 0, "max_iterations = " << max_iterations);
  TCPCAL_CHECK_MSG(max_attempts > 0, "max_attempts = " << max_attempts);
  TCPCAL_CHECK_MSG(rotation_weight_mm > 0.0 && std::isfinite(rotation_weight_mm),
                   "rotation_weight_mm = " << rotation_weight_mm);
  TCPCAL_CHECK_MSG(max_step_rad > 0.0 && std::isfinite(max_step_rad),
                   "max_step_rad = " << max_step_rad);
  TCPCAL_CHECK_MSG(initial_damping > 0.0 && std::isfinite(initial_damping),
                   "initial_damping = " << initial_damping);
}

const char* IkTerminationName(IkTermination termination) {
  switch (termination) {
    case IkTermination::kConverged:
      return "converged";
    case IkTermination::kUnreachable:
      return "unreachable";
    case IkTermination::kJointLimits:
      return "joint limits";
    case IkTermination::kNotConverged:
      return "not converged";
  }
  return "?";
}

std::string IkSummary::BriefReport() const {
  std::ostringstream os;
  os << "IK " << IkTerminationName(termination) << " after " << iterations << " iterations in "
     << attempts << " attempts: position error " << position_error_mm << " mm, rotation error "
     << rotation_error_rad << " rad";
  if (!message.empty()) os << " (" << message << ")";
  return os.str();
}

IkSummary SolveIkWithSummary(const SerialChain& chain, const Rigid3& target_base_from_flange,
                             const Joints& seed_q_serial, const IkOptions& options) {
  options.Check();
  TCPCAL_CHECK_MSG(seed_q_serial.allFinite(), "IK seed not finite");
  IkSummary summary;
  summary.chain_name = chain.name();
  const auto fill = [&summary](const Attempt& attempt) {
    summary.q_serial = attempt.q_serial;
    summary.position_error_mm = attempt.error.position_mm;
    summary.rotation_error_rad = attempt.error.rotation_rad;
  };
  const auto error_text = [](const Attempt& attempt) {
    std::ostringstream os;
    os << "best attempt misses by " << attempt.error.position_mm << " mm and "
       << attempt.error.rotation_rad * kRadToDeg << " deg";
    return os.str();
  };

  const Attempt first = RunAttempts(chain, target_base_from_flange, seed_q_serial, options,
                                    options.honour_limits, &summary.iterations, &summary.attempts);
  fill(first);
  if (first.converged && (!options.honour_limits || chain.WithinLimits(first.q_serial))) {
    summary.termination = IkTermination::kConverged;
    return summary;
  }

  // Without limits: a solution there means the limits are what stopped the constrained run.
  const Attempt free = options.honour_limits
                           ? RunAttempts(chain, target_base_from_flange, seed_q_serial, options,
                                         false, &summary.iterations, &summary.attempts)
                           : first;
  if (free.converged && chain.WithinLimits(free.q_serial)) {
    // A turn of wrapping put the unconstrained answer inside the limits: a valid solution.
    fill(free);
    summary.termination = IkTermination::kConverged;
    return summary;
  }
  if (free.converged) {
    summary.termination = IkTermination::kJointLimits;
    summary.message = chain.CheckLimits(free.q_serial).message() +
                      " (the nearest solution within limits: " + error_text(first) + ")";
    return summary;
  }
  if (free.stalled) {
    summary.termination = IkTermination::kUnreachable;
    summary.message = "unreachable: no joint angles reach the pose; " + error_text(free);
  } else {
    summary.termination = IkTermination::kNotConverged;
    summary.message = "not converged: " + std::to_string(options.max_iterations) +
                      " iterations per attempt were not enough; " + error_text(free);
  }
  return summary;
}

Status IkSummary::status() const {
  switch (termination) {
    case IkTermination::kConverged:
      return Status::Ok();
    case IkTermination::kUnreachable:
    case IkTermination::kJointLimits:
      return OutOfRange(chain_name + ": " + message);
    case IkTermination::kNotConverged:
      break;
  }
  return NotConverged(chain_name + ": " + message);
}

StatusOr<Joints> SolveIk(const SerialChain& chain, const Rigid3& target_base_from_flange,
                         const Joints& seed_q_serial, const IkOptions& options) {
  const IkSummary summary =
      SolveIkWithSummary(chain, target_base_from_flange, seed_q_serial, options);
  if (!summary.converged()) return summary.status();
  return summary.q_serial;
}

}  // namespace tcpcal
