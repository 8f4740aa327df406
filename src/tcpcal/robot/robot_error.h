// A robot as it really is: per-robot kinematic errors (its TRUE chain differs from the nominal
// one the controller computes with) and per-move repeatability noise. The simulated controller
// reports the NOMINAL forward kinematics of its joint values, as a real controller does; the
// flange really is at the true chain's pose times the repeatability noise of that move.
//
// Error model (all independent, zero-mean Gaussian, drawn from the caller's seeded RNG):
//   - every DH a_mm and d_mm of the nominal table gets an error of sigma length_sigma_mm,
//   - every DH alpha_rad gets an error of sigma twist_sigma_rad,
//   - every controller joint gets a zero (encoder) offset of sigma joint_zero_sigma_rad: the
//     true controller angle is q_controller + offset, i.e. the true chain's theta offsets move
//     by serial_from_controller * offset (a parallel-linkage robot's axis 2 offset moves both
//     serial joints 2 and 3).
//   - each move's flange pose is multiplied on the right (in the flange frame) by
//     Rigid3(Exp(w), t) with t ~ N(0, position_sigma_mm^2 I3) and w ~ N(0, rotation_sigma_rad^2
//     I3): sigma per axis, so the 3-D RMS is sqrt(3) sigma.
// Standard DH cannot express a small tilt of a joint axis about an axis parallel to the
// previous one (IRB 2400 joints 2 and 3; Hayati 1985 adds a beta angle for it): this model
// leaves that error out, and perturbs neither base_from_frame0 nor frame6_from_flange.
//
// Gaussian draws use NormalDraw() below, not std::normal_distribution, so that a seed gives the
// same robot on every standard library (datasets must be byte-identical per seed).
#pragma once

#include <cstdint>
#include <random>

#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/robot/serial_chain.h"
#include "tcpcal/util/units.h"

namespace tcpcal {

// A standard normal draw from the engine by Box-Muller, independent of the standard library's
// distribution implementation.
double NormalDraw(std::mt19937_64& rng);

struct KinematicErrorOptions {
  // Sigma of each DH link length a and offset d, mm.
  double length_sigma_mm = 0.1;
  // Sigma of each DH twist alpha, rad (default 0.01 deg).
  double twist_sigma_rad = 0.01 * kDegToRad;
  // Sigma of each controller joint's zero offset, rad (default 0.01 deg).
  double joint_zero_sigma_rad = 0.01 * kDegToRad;
  void Check() const;  // all sigmas finite and >= 0
};

// One robot's errors, so that the truth can be recorded.
struct KinematicErrors {
  std::array<DhRow, kNumJoints> dh_delta;  // added to the nominal rows (theta offsets stay 0)
  Joints joint_zero_offset_controller_rad = Joints::Zero();  // true = reported + offset
};

KinematicErrors DrawKinematicErrors(const KinematicErrorOptions& options, std::mt19937_64& rng);

// The true chain: the nominal parameters with the errors applied (see the file comment).
SerialChain ApplyKinematicErrors(const SerialChain& nominal, const KinematicErrors& errors);

struct RepeatabilityOptions {
  // Sigma per axis of the flange position scatter of one move, mm.
  double position_sigma_mm = 0.02;
  // Sigma per axis of the flange rotation scatter of one move, rad (default 0.002 deg).
  double rotation_sigma_rad = 0.002 * kDegToRad;
  void Check() const;  // finite and >= 0
};

// true_flange_from_commanded_flange of one move: Rigid3(Exp(w), t) as in the file comment.
Rigid3 DrawRepeatabilityNoise(const RepeatabilityOptions& options, std::mt19937_64& rng);

struct SimulatedControllerOptions {
  KinematicErrorOptions kinematic_errors;
  RepeatabilityOptions repeatability;
  // Seeds the robot's kinematic errors and then the per-move noise sequence.
  std::uint64_t seed = 1;
  void Check() const;
};

// What one move produces: what the controller says, and where the flange really is.
struct ControllerMove {
  Joints q_controller = Joints::Zero();  // the commanded (and reported) controller joints, rad
  Rigid3 reported_base_from_flange;      // nominal FK: what CRobT(\Tool:=tool0) prints
  Rigid3 gt_base_from_flange;            // true chain FK * this move's repeatability noise
  // This move's repeatability noise: gt_base_from_flange = true chain FK * gt_noise.
  Rigid3 gt_noise;
};

// A simulated robot controller with ground truth. Deterministic per seed: the same sequence of
// Move() calls gives the same poses.
class SimulatedController {
 public:
  // Draws the kinematic errors from options.seed. CHECKs options.Check().
  SimulatedController(const SerialChain& nominal, const SimulatedControllerOptions& options);

  const SerialChain& nominal_chain() const { return nominal_; }
  const SerialChain& true_chain() const { return true_; }
  const KinematicErrors& kinematic_errors() const { return errors_; }

  // The controller's report for controller joints (nominal FK; no noise, no RNG use).
  Rigid3 ReportedBaseFromFlange(const Joints& q_controller) const;
  // The true chain's pose for controller joints, without repeatability noise.
  Rigid3 TrueBaseFromFlangeNoiseFree(const Joints& q_controller) const;

  // Moves to controller joints: draws one repeatability noise. The caller checks limits
  // (a real controller would refuse the move); this CHECKs nothing about them.
  ControllerMove Move(const Joints& q_controller);

 private:
  SerialChain nominal_;
  SerialChain true_;
  KinematicErrors errors_;
  RepeatabilityOptions repeatability_;
  std::mt19937_64 rng_;
};

}  // namespace tcpcal
