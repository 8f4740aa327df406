#include "tcpcal/robot/robot_error.h"

#include <cmath>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

// Uniform in (0, 1], from 53 random bits, so that log() below never sees 0.
double UniformOpenClosed(std::mt19937_64& rng) {
  return (static_cast<double>(rng() >> 11) + 1.0) * 0x1.0p-53;
}

void CheckSigma(double sigma, const char* name) {
  TCPCAL_CHECK_MSG(std::isfinite(sigma) && sigma >= 0.0, name << " = " << sigma);
}

Eigen::Vector3d NormalVector(double sigma, std::mt19937_64& rng) {
  const double x = NormalDraw(rng);
  const double y = NormalDraw(rng);
  const double z = NormalDraw(rng);
  return sigma * Eigen::Vector3d(x, y, z);
}

}  // namespace

double NormalDraw(std::mt19937_64& rng) {
  // Box-Muller, using one of its pair: simpler than caching, and speed is irrelevant here.
  const double u1 = UniformOpenClosed(rng);
  const double u2 = UniformOpenClosed(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

void KinematicErrorOptions::Check() const {
  CheckSigma(length_sigma_mm, "length_sigma_mm");
  CheckSigma(twist_sigma_rad, "twist_sigma_rad");
  CheckSigma(joint_zero_sigma_rad, "joint_zero_sigma_rad");
}

KinematicErrors DrawKinematicErrors(const KinematicErrorOptions& options, std::mt19937_64& rng) {
  options.Check();
  KinematicErrors errors;
  // A fixed draw order (row by row, then the joint zeros), so that a seed names one robot.
  for (DhRow& row : errors.dh_delta) {
    row.a_mm = options.length_sigma_mm * NormalDraw(rng);
    row.alpha_rad = options.twist_sigma_rad * NormalDraw(rng);
    row.d_mm = options.length_sigma_mm * NormalDraw(rng);
    row.theta_offset_rad = 0.0;
  }
  for (int k = 0; k < kNumJoints; ++k) {
    errors.joint_zero_offset_controller_rad[k] = options.joint_zero_sigma_rad * NormalDraw(rng);
  }
  return errors;
}

SerialChain ApplyKinematicErrors(const SerialChain& nominal, const KinematicErrors& errors) {
  SerialChainParameters params = nominal.params();
  params.name += " (true)";
  // An encoder offset acts on the controller's axis; through the coupling it moves the serial
  // angles by serial_from_controller * offset, which the DH theta offsets absorb.
  const Joints serial_offset =
      nominal.SerialFromControllerJoints(errors.joint_zero_offset_controller_rad);
  for (int i = 0; i < kNumJoints; ++i) {
    params.dh[i].a_mm += errors.dh_delta[i].a_mm;
    params.dh[i].alpha_rad += errors.dh_delta[i].alpha_rad;
    params.dh[i].d_mm += errors.dh_delta[i].d_mm;
    params.dh[i].theta_offset_rad += errors.dh_delta[i].theta_offset_rad + serial_offset[i];
  }
  return SerialChain(params);
}

void RepeatabilityOptions::Check() const {
  CheckSigma(position_sigma_mm, "position_sigma_mm");
  CheckSigma(rotation_sigma_rad, "rotation_sigma_rad");
}

Rigid3 DrawRepeatabilityNoise(const RepeatabilityOptions& options, std::mt19937_64& rng) {
  options.Check();
  const Eigen::Vector3d w = NormalVector(options.rotation_sigma_rad, rng);
  const Eigen::Vector3d t = NormalVector(options.position_sigma_mm, rng);
  return Rigid3::FromRotationVector(w, t);
}

void SimulatedControllerOptions::Check() const {
  kinematic_errors.Check();
  repeatability.Check();
}

SimulatedController::SimulatedController(const SerialChain& nominal,
                                         const SimulatedControllerOptions& options)
    : nominal_(nominal), true_(nominal), repeatability_(options.repeatability), rng_(options.seed) {
  options.Check();
  errors_ = DrawKinematicErrors(options.kinematic_errors, rng_);
  true_ = ApplyKinematicErrors(nominal_, errors_);
}

Rigid3 SimulatedController::ReportedBaseFromFlange(const Joints& q_controller) const {
  return nominal_.BaseFromFlange(nominal_.SerialFromControllerJoints(q_controller));
}

Rigid3 SimulatedController::TrueBaseFromFlangeNoiseFree(const Joints& q_controller) const {
  // The same serial vector as the nominal chain: the joint zero offsets live in true_'s DH
  // theta offsets.
  return true_.BaseFromFlange(nominal_.SerialFromControllerJoints(q_controller));
}

ControllerMove SimulatedController::Move(const Joints& q_controller) {
  TCPCAL_CHECK_MSG(q_controller.allFinite(), "Move to non-finite joints");
  ControllerMove move;
  move.q_controller = q_controller;
  move.reported_base_from_flange = ReportedBaseFromFlange(q_controller);
  move.gt_noise = DrawRepeatabilityNoise(repeatability_, rng_);
  move.gt_base_from_flange = TrueBaseFromFlangeNoiseFree(q_controller) * move.gt_noise;
  return move;
}

}  // namespace tcpcal
