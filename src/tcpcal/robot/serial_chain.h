// A serial chain of six revolute joints described by a Denavit-Hartenberg table: forward
// kinematics, the geometric Jacobian, joint limits, and numerical inverse kinematics by damped
// least squares. Units: millimetres and radians.
//
// Two joint vectors exist for robots with a parallel linkage (ABB IRB 2400, see irb2400.h):
//   q_serial     the angles of the serial DH model, each about its own joint axis. FK, the
//                Jacobian and IK take and return these.
//   q_controller what the robot controller shows and the joint limits bound:
//                q_controller = controller_from_serial * q_serial (a constant 6x6 matrix,
//                the identity for ordinary serial robots).
// Every function below names the vector it takes.
//
// DH conventions (theta_i = q_serial_i + theta_offset_rad of row i):
//   kStandard (Denavit & Hartenberg 1955; Spong, Robot Modeling and Control, sec. 3.2):
//     frame(i-1)_from_frame(i) = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i);
//     row i holds a_i, alpha_i, d_i; joint i turns about z of frame i-1.
//   kModified (Craig, Introduction to Robotics, sec. 3.4):
//     frame(i-1)_from_frame(i) = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i);
//     row i holds a_{i-1}, alpha_{i-1} (the preceding link's), d_i; joint i turns about z of
//     frame i.
// Then base_from_flange(q) = base_from_frame0 * prod_i frame(i-1)_from_frame(i) *
// frame6_from_flange. The flange is ABB's tool0.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>

#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

inline constexpr int kNumJoints = 6;
// Joint angles in radians. Which vector (serial or controller) a variable holds is in its name.
using Joints = Eigen::Matrix<double, kNumJoints, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// Limit checks allow this much, rad: mapping clamped controller joints to serial ones and back
// through the coupling matrix rounds by ~1e-16, which must not count as a violation.
inline constexpr double kJointLimitSlackRad = 1e-12;

enum class DhConvention { kStandard, kModified };

// One row of a DH table. Which link a and alpha belong to depends on the convention (above).
struct DhRow {
  double a_mm = 0.0;              // link length along x (standard a_i, modified a_{i-1})
  double alpha_rad = 0.0;         // link twist about x (standard alpha_i, modified alpha_{i-1})
  double d_mm = 0.0;              // link offset along the joint axis z (d_i in both)
  double theta_offset_rad = 0.0;  // theta_i = q_serial_i + theta_offset_rad
};

// A closed interval of one controller joint, radians.
struct JointLimit {
  double min_rad = -M_PI;
  double max_rad = M_PI;
};

// Everything that defines a chain; plain data so that an error model can perturb it.
struct SerialChainParameters {
  std::string name;  // e.g. "ABB IRB 2400", for messages
  DhConvention convention = DhConvention::kStandard;
  std::array<DhRow, kNumJoints> dh;
  Rigid3 base_from_frame0;    // where DH frame 0 sits in the robot base frame
  Rigid3 frame6_from_flange;  // the flange (tool0) in the last DH frame
  // Limits on q_controller (not q_serial): index k bounds controller joint k+1.
  std::array<JointLimit, kNumJoints> controller_limits;
  // q_controller = controller_from_serial * q_serial. Must be invertible.
  Matrix6d controller_from_serial = Matrix6d::Identity();

  // CHECKs finite values, min <= max for every limit, and an invertible coupling matrix.
  void Check() const;
};

class SerialChain {
 public:
  // CHECKs params.Check().
  explicit SerialChain(const SerialChainParameters& params);

  const SerialChainParameters& params() const { return params_; }
  const std::string& name() const { return params_.name; }

  // Forward kinematics: the flange (tool0) pose in the base frame for serial joint angles.
  Rigid3 BaseFromFlange(const Joints& q_serial) const;

  // The geometric Jacobian of the flange at q_serial, in the BASE frame:
  //   [v; w] = J * dq_serial, with v the velocity of the flange origin (mm per rad, rows 0-2)
  //   and w the angular velocity (rad per rad, rows 3-5), i.e. for a small dq
  //   R(q + dq) ~= Exp(w) * R(q) (a LEFT perturbation, unlike the right-hand default of so3.h).
  // Column k = [z_k x (p_flange - p_k); z_k] with z_k, p_k the axis and a point of joint k.
  Matrix6d Jacobian(const Joints& q_serial) const;

  const Matrix6d& serial_from_controller() const { return serial_from_controller_; }
  Joints ControllerFromSerialJoints(const Joints& q_serial) const;
  Joints SerialFromControllerJoints(const Joints& q_controller) const;

  // OK when every controller joint of q_serial lies within its limit widened by
  // tolerance_rad (default kJointLimitSlackRad); otherwise kOutOfRange naming the first joint
  // outside, in degrees, e.g. "joint limits: controller joint 3 = 70.000 deg outside
  // [-60.000, 65.000] deg".
  Status CheckLimits(const Joints& q_serial, double tolerance_rad = kJointLimitSlackRad) const;
  bool WithinLimits(const Joints& q_serial, double tolerance_rad = kJointLimitSlackRad) const {
    return CheckLimits(q_serial, tolerance_rad).ok();
  }

  // The nearest q_serial whose controller joints lie within the limits: each controller joint
  // is clamped into its interval (a box projection in controller coordinates).
  Joints ClampToLimits(const Joints& q_serial) const;

  // Random joints whose controller joints are independent and uniform within the limits;
  // returns the corresponding q_serial.
  template <typename Rng>
  Joints RandomJointsWithinLimits(Rng& rng) const;

 private:
  SerialChainParameters params_;
  Matrix6d serial_from_controller_;
};

struct IkOptions {
  // Converged when the flange position is within this of the target, mm.
  double position_tolerance_mm = 1e-10;
  // ... and the flange rotation within this angle of the target, rad.
  double rotation_tolerance_rad = 1e-12;
  // Damped-least-squares iterations per attempt.
  int max_iterations = 100;
  // Attempts: the first starts at the seed, the others at random joints within the limits
  // (drawn from restart_seed, so IK is deterministic). Restarts matter only for far seeds:
  // from the zero seed, poses near the IRB 2400's limits needed up to ~40 (measured over 2000
  // random poses); an attempt that fails costs well under a millisecond.
  int max_attempts = 64;
  std::uint64_t restart_seed = 1;
  // Weight of rotation error against position error in the least-squares cost, mm per rad:
  // the cost is |dp|^2 + (weight * |dtheta|)^2. About the arm's reach balances the two.
  double rotation_weight_mm = 1000.0;
  // Largest joint step per iteration (max-norm), rad; a step beyond it is scaled down.
  double max_step_rad = 0.5;
  // Initial Levenberg-Marquardt damping, relative to the largest diagonal entry of J^T J.
  double initial_damping = 1e-3;
  // When true, every iterate is kept within the joint limits (see SolveIkWithSummary) and a
  // result outside them is never returned; when false the limits are ignored.
  bool honour_limits = true;

  void Check() const;
};

enum class IkTermination {
  kConverged,     // within both tolerances (and the limits when honoured)
  kUnreachable,   // no joint angles reach the pose, limits or not: the best attempt stalled
                  // (or crept by < 1e-9 of its cost per 10 iterations) at a local minimum of
                  // the pose error, the edge of the workspace
  kJointLimits,   // reachable only with some controller joint outside its limit
  kNotConverged,  // iterations ran out while the error was still falling
};

const char* IkTerminationName(IkTermination termination);

struct IkSummary {
  IkTermination termination = IkTermination::kNotConverged;
  Joints q_serial = Joints::Zero();  // the solution, or the best iterate found on failure
  double position_error_mm = 0.0;    // |p(q_serial) - p_target|
  double rotation_error_rad = 0.0;   // angle between R(q_serial) and R_target
  int iterations = 0;                // summed over all attempts
  int attempts = 0;
  std::string message;     // why it failed (empty on success)
  std::string chain_name;  // for status()

  bool converged() const { return termination == IkTermination::kConverged; }
  // OK when converged; else kOutOfRange ("unreachable: ...", "joint limits: ...") or
  // kNotConverged ("not converged: ..."), prefixed by the chain's name.
  Status status() const;
  std::string BriefReport() const;
};

// Inverse kinematics by damped least squares (Levenberg-Marquardt on the 6-vector
// [dp; rotation_weight_mm * Log(R_target R^T)], Wampler 1986; Buss, "Introduction to inverse
// kinematics with Jacobian transpose, pseudoinverse and damped least squares", 2004).
// seed_q_serial is the starting guess (the current joints for a nearby move). The iteration
// runs in controller joints, where the limits are a box: joints resting on a limit that the
// step would push outward are held for that step (an active set), the others are clamped
// (ClampToLimits), so no iterate leaves the limits. When all constrained attempts fail, the
// same attempts are repeated without limits to tell kJointLimits from kUnreachable. Each
// answer is wrapped by multiples of 2 pi into the limits when that helps (joints 4 and 6 span
// more than a turn). Cost, IRB 2400, seeds ~6 deg per joint away: 5.5 iterations and ~40 us per
// solve on average (measured on a loaded 2-core machine, Release).
IkSummary SolveIkWithSummary(const SerialChain& chain, const Rigid3& target_base_from_flange,
                             const Joints& seed_q_serial, const IkOptions& options = {});

// The same, as a StatusOr of q_serial: kOutOfRange with "unreachable: ..." or
// "joint limits: ...", kNotConverged with "not converged: ...".
StatusOr<Joints> SolveIk(const SerialChain& chain, const Rigid3& target_base_from_flange,
                         const Joints& seed_q_serial, const IkOptions& options = {});

// ---------------------------------------------------------------------------------------------

template <typename Rng>
Joints SerialChain::RandomJointsWithinLimits(Rng& rng) const {
  Joints q_controller;
  for (int k = 0; k < kNumJoints; ++k) {
    // A uniform double from the raw engine, so that the draw does not depend on the standard
    // library's distribution implementation.
    const double u = static_cast<double>(rng() - Rng::min()) /
                     (static_cast<double>(Rng::max() - Rng::min()) + 1.0);
    const JointLimit& lim = params_.controller_limits[k];
    q_controller[k] = lim.min_rad + u * (lim.max_rad - lim.min_rad);
  }
  return SerialFromControllerJoints(q_controller);
}

}  // namespace tcpcal
