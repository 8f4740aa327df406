#include "tcpcal/robot/serial_chain.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/robot/irb2400.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

// The acceptance bar for FK o IK (issue 3): 1e-9 mm. The IK's own tolerance is 1e-10 mm.
constexpr double kRoundTripTolMm = 1e-9;
// 1e-11 rad moves a point 1.5 m away by 1.5e-8 mm; the IK's tolerance is 1e-12 rad.
constexpr double kRoundTripTolRad = 1e-11;

Joints Perturbed(const Joints& q, double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, sigma);
  Joints out = q;
  for (int k = 0; k < kNumJoints; ++k) out[k] += n(rng);
  return out;
}

// A random standard-DH chain with generic (non-zero, non-right-angle) parameters, so that
// tests do not rely on the IRB 2400's special geometry.
SerialChainParameters RandomStandardChain(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> len(-300.0, 300.0), ang(-M_PI, M_PI);
  SerialChainParameters p;
  p.name = "random";
  for (DhRow& row : p.dh) row = {len(rng), ang(rng), len(rng), ang(rng)};
  p.base_from_frame0 =
      Rigid3::FromRotationVector(Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(10, 20, 30));
  p.frame6_from_flange =
      Rigid3::FromRotationVector(Eigen::Vector3d(-0.3, 0.5, 0.2), Eigen::Vector3d(1, -2, 40));
  return p;
}

// The modified-DH table of the same chain. Tx(a) and Rx(alpha) commute, so
//   prod_i Rz(th_i) Tz(d_i) Tx(a_i) Rx(al_i) = Rz(th_1) Tz(d_1) prod_{i>=2} [Rx(al_{i-1})
//   Tx(a_{i-1}) Rz(th_i) Tz(d_i)] Tx(a_6) Rx(al_6),
// i.e. the standard rows shift down one and the last link's a, alpha move into the flange.
SerialChainParameters ToModified(const SerialChainParameters& standard) {
  SerialChainParameters m = standard;
  m.convention = DhConvention::kModified;
  for (int i = 0; i < kNumJoints; ++i) {
    m.dh[i].d_mm = standard.dh[i].d_mm;
    m.dh[i].theta_offset_rad = standard.dh[i].theta_offset_rad;
    m.dh[i].a_mm = i == 0 ? 0.0 : standard.dh[i - 1].a_mm;
    m.dh[i].alpha_rad = i == 0 ? 0.0 : standard.dh[i - 1].alpha_rad;
  }
  const Rigid3 last_link = Rigid3::FromRotationVector(
      Eigen::Vector3d(standard.dh[5].alpha_rad, 0, 0), Eigen::Vector3d(standard.dh[5].a_mm, 0, 0));
  m.frame6_from_flange = last_link * standard.frame6_from_flange;
  return m;
}

// Central differences of FK: translation and the left (base-frame) rotation increment.
Matrix6d NumericalJacobian(const SerialChain& chain, const Joints& q, double h) {
  Matrix6d jac;
  for (int k = 0; k < kNumJoints; ++k) {
    Joints qp = q, qm = q;
    qp[k] += h;
    qm[k] -= h;
    const Rigid3 tp = chain.BaseFromFlange(qp), tm = chain.BaseFromFlange(qm);
    jac.block<3, 1>(0, k) = (tp.translation - tm.translation) / (2 * h);
    jac.block<3, 1>(3, k) = LogSO3(tp.RotationMatrix() * tm.RotationMatrix().transpose()) / (2 * h);
  }
  return jac;
}

TEST(SerialChainTest, ModifiedDhTableGivesTheSameChain) {
  std::mt19937_64 rng(5);
  for (int c = 0; c < 20; ++c) {
    const SerialChain standard(RandomStandardChain(rng));
    const SerialChain modified(ToModified(standard.params()));
    std::uniform_real_distribution<double> u(-M_PI, M_PI);
    for (int i = 0; i < 50; ++i) {
      Joints q;
      for (int k = 0; k < kNumJoints; ++k) q[k] = u(rng);
      const Rigid3 a = standard.BaseFromFlange(q), b = modified.BaseFromFlange(q);
      EXPECT_LT(TranslationDistance(a, b), 1e-10);
      EXPECT_LT(RotationDistance(a, b), 1e-13);
      EXPECT_LT((standard.Jacobian(q) - modified.Jacobian(q)).cwiseAbs().maxCoeff(), 1e-10);
    }
  }
}

TEST(SerialChainTest, JacobianMatchesNumericalDerivative) {
  // h = 1e-5 rad: truncation ~ h^2 |p'''| / 6 ~ 2e-8 mm/rad on a 1.5 m arm, rounding
  // ~ eps |p| / h = 2.2e-16 * 1500 / 1e-5 ~ 3e-8 mm/rad; rotation rows are 1000x smaller.
  const double h = 1e-5;
  const double tol_mm_per_rad = 1e-6;
  const double tol_rad_per_rad = 1e-9;
  std::mt19937_64 rng(9);
  const SerialChain irb = Irb2400();
  const SerialChain standard(RandomStandardChain(rng));
  const SerialChain modified(ToModified(RandomStandardChain(rng)));
  for (const SerialChain* chain : {&irb, &standard, &modified}) {
    std::uniform_real_distribution<double> u(-M_PI, M_PI);
    for (int i = 0; i < 200; ++i) {
      Joints q;
      for (int k = 0; k < kNumJoints; ++k) q[k] = u(rng);
      const Matrix6d analytic = chain->Jacobian(q);
      const Matrix6d numeric = NumericalJacobian(*chain, q, h);
      EXPECT_LT((analytic.topRows<3>() - numeric.topRows<3>()).cwiseAbs().maxCoeff(),
                tol_mm_per_rad)
          << chain->name() << " q = " << q.transpose();
      EXPECT_LT((analytic.bottomRows<3>() - numeric.bottomRows<3>()).cwiseAbs().maxCoeff(),
                tol_rad_per_rad)
          << chain->name() << " q = " << q.transpose();
    }
  }
}

TEST(SerialChainTest, ClampToLimitsWorksInControllerJoints) {
  const SerialChain robot = Irb2400();
  Joints q_controller;
  q_controller << 4.0, -2.0, 1.5, 0.0, -3.0, 7.5;
  const Joints clamped = robot.ClampToLimits(robot.SerialFromControllerJoints(q_controller));
  const Joints c = robot.ControllerFromSerialJoints(clamped);
  EXPECT_NEAR(c[0], 3.1416, 1e-15);
  EXPECT_NEAR(c[1], -1.7453, 1e-15);
  EXPECT_NEAR(c[2], 1.1345, 1e-15);
  EXPECT_NEAR(c[3], 0.0, 1e-15);
  EXPECT_NEAR(c[4], -2.0944, 1e-15);
  EXPECT_NEAR(c[5], 6.9813, 1e-15);
  EXPECT_TRUE(robot.WithinLimits(clamped));
}

TEST(SerialChainTest, RandomJointsAreWithinLimitsAndCoverThem) {
  const SerialChain robot = Irb2400();
  std::mt19937_64 rng(1);
  Joints lo = Joints::Constant(1e9), hi = Joints::Constant(-1e9);
  for (int i = 0; i < 5000; ++i) {
    const Joints q_serial = robot.RandomJointsWithinLimits(rng);
    ASSERT_TRUE(robot.WithinLimits(q_serial));
    const Joints c = robot.ControllerFromSerialJoints(q_serial);
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  for (int k = 0; k < kNumJoints; ++k) {
    const JointLimit& lim = robot.params().controller_limits[k];
    // 5000 uniform draws leave a gap of ~1/5000 of the range at each end.
    EXPECT_LT(lo[k] - lim.min_rad, 2e-3 * (lim.max_rad - lim.min_rad));
    EXPECT_LT(lim.max_rad - hi[k], 2e-3 * (lim.max_rad - lim.min_rad));
  }
}

TEST(SerialChainTest, IkRoundTripFromNearbySeeds) {
  const SerialChain robot = Irb2400();
  std::mt19937_64 rng(2026);
  int restarts = 0;
  double worst_mm = 0.0, worst_rad = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const Joints gt_q_serial = robot.RandomJointsWithinLimits(rng);
    const Rigid3 target = robot.BaseFromFlange(gt_q_serial);
    // A seed ~6 deg per joint away, as from the previous pose of a trajectory.
    const Joints seed = robot.ClampToLimits(Perturbed(gt_q_serial, 0.1, rng));
    const IkSummary summary = SolveIkWithSummary(robot, target, seed);
    ASSERT_TRUE(summary.converged()) << i << ": " << summary.BriefReport();
    restarts += summary.attempts - 1;
    const Rigid3 reached = robot.BaseFromFlange(summary.q_serial);
    worst_mm = std::max(worst_mm, TranslationDistance(reached, target));
    worst_rad = std::max(worst_rad, RotationDistance(reached, target));
    EXPECT_TRUE(robot.WithinLimits(summary.q_serial)) << summary.q_serial.transpose();
  }
  EXPECT_LE(worst_mm, kRoundTripTolMm);
  EXPECT_LE(worst_rad, kRoundTripTolRad);
  // Nearby seeds should almost never need a restart.
  EXPECT_LT(restarts, 20);
  std::ostringstream worst;
  worst << worst_mm << " mm, " << worst_rad << " rad";
  RecordProperty("worst_round_trip", worst.str());
  RecordProperty("restarts", restarts);
}

TEST(SerialChainTest, IkRoundTripFromTheZeroSeedUsesRestarts) {
  // Far seeds: the first attempt may end in a limit corner; restarts must rescue it.
  const SerialChain robot = Irb2400();
  std::mt19937_64 rng(77);
  const IkOptions options;
  int failures = 0;
  for (int i = 0; i < 400; ++i) {
    const Joints gt_q_serial = robot.RandomJointsWithinLimits(rng);
    const Rigid3 target = robot.BaseFromFlange(gt_q_serial);
    const StatusOr<Joints> q = SolveIk(robot, target, Joints::Zero(), options);
    if (!q.ok()) {
      ++failures;
      continue;
    }
    const Rigid3 reached = robot.BaseFromFlange(*q);
    EXPECT_LE(TranslationDistance(reached, target), kRoundTripTolMm);
    EXPECT_LE(RotationDistance(reached, target), kRoundTripTolRad);
  }
  EXPECT_EQ(failures, 0);
}

TEST(SerialChainTest, IkReportsUnreachablePoses) {
  const SerialChain robot = Irb2400();
  // 3 m from the base: the arm reaches about 1.7 m from joint 2.
  const Rigid3 target(Eigen::Quaterniond::Identity(), Eigen::Vector3d(3000, 0, 1000));
  const IkSummary summary = SolveIkWithSummary(robot, target, Joints::Zero());
  EXPECT_EQ(summary.termination, IkTermination::kUnreachable) << summary.BriefReport();
  EXPECT_GT(summary.position_error_mm, 1000.0);
  const Status status = summary.status();
  EXPECT_EQ(status.code(), StatusCode::kOutOfRange);
  EXPECT_NE(status.message().find("unreachable"), std::string::npos) << status.message();
}

TEST(SerialChainTest, IkReportsPosesOnlyReachableOutsideLimits) {
  // Joint 1 limited to +-10 deg: a pose at q1 = 90 deg can be reached only with q1 = 90 deg or
  // (shoulder flipped) -90 deg, both outside.
  SerialChainParameters params = Irb2400Parameters();
  params.controller_limits[0] = {-10 * kDegToRad, 10 * kDegToRad};
  const SerialChain robot(params);
  Joints gt_q_serial;
  gt_q_serial << 90 * kDegToRad, 10 * kDegToRad, -20 * kDegToRad, 30 * kDegToRad, 40 * kDegToRad,
      50 * kDegToRad;
  const Rigid3 target = robot.BaseFromFlange(gt_q_serial);
  const IkSummary summary = SolveIkWithSummary(robot, target, Joints::Zero());
  EXPECT_EQ(summary.termination, IkTermination::kJointLimits) << summary.BriefReport();
  EXPECT_NE(summary.message.find("controller joint 1"), std::string::npos) << summary.message;
  // The returned best iterate respects the limits even though it misses.
  EXPECT_TRUE(robot.WithinLimits(summary.q_serial));
  EXPECT_EQ(summary.status().code(), StatusCode::kOutOfRange);
  // Without limits the same pose is solved.
  IkOptions free;
  free.honour_limits = false;
  const StatusOr<Joints> q_free = SolveIk(robot, target, Joints::Zero(), free);
  ASSERT_TRUE(q_free.ok()) << q_free.status().ToString();
  EXPECT_LE(TranslationDistance(robot.BaseFromFlange(*q_free), target), kRoundTripTolMm);
}

TEST(SerialChainTest, IkHonoursTheCoupledJoint3Limit) {
  // Serial q3 inside the URDF's +-60/65 deg box but controller joint 3 = q2 + q3 outside it:
  // IK must not return it, and a solution within the controller limits is found instead or
  // the failure is a limit one.
  const SerialChain robot = Irb2400();
  Joints q_serial;
  q_serial << 0.0, 60 * kDegToRad, 50 * kDegToRad, 0.0, 30 * kDegToRad,
      0.0;  // controller joint 3 = 110 deg
  ASSERT_FALSE(robot.WithinLimits(q_serial));
  const Rigid3 target = robot.BaseFromFlange(q_serial);
  const IkSummary summary = SolveIkWithSummary(robot, target, q_serial);
  if (summary.converged()) {
    EXPECT_TRUE(robot.WithinLimits(summary.q_serial));
  } else {
    EXPECT_EQ(summary.termination, IkTermination::kJointLimits) << summary.BriefReport();
  }
}

TEST(SerialChainTest, IkReportsNotConvergedWhenIterationsRunOut) {
  const SerialChain robot = Irb2400();
  Joints gt_q_serial;
  gt_q_serial << 1.0, 0.5, -0.4, 1.0, 1.0, 1.0;
  const Rigid3 target = robot.BaseFromFlange(gt_q_serial);
  IkOptions options;
  options.max_iterations = 2;
  options.max_attempts = 1;
  const StatusOr<Joints> q = SolveIk(robot, target, Joints::Zero(), options);
  ASSERT_FALSE(q.ok());
  EXPECT_EQ(q.status().code(), StatusCode::kNotConverged) << q.status().ToString();
}

TEST(SerialChainTest, IkWrapsJointsThatSpanMoreThanATurn) {
  // Controller joint 6 spans +-400 deg. A seed a full turn away from the limits' centre must
  // still give a solution within limits.
  const SerialChain robot = Irb2400();
  Joints gt_q_serial;
  gt_q_serial << 0.3, 0.2, 0.1, 0.5, 0.6, 390 * kDegToRad;
  const Rigid3 target = robot.BaseFromFlange(gt_q_serial);
  Joints seed = gt_q_serial;
  seed[5] = 380 * kDegToRad;
  const StatusOr<Joints> q = SolveIk(robot, target, seed);
  ASSERT_TRUE(q.ok()) << q.status().ToString();
  EXPECT_TRUE(robot.WithinLimits(*q));
  EXPECT_LE(TranslationDistance(robot.BaseFromFlange(*q), target), kRoundTripTolMm);
}

TEST(SerialChainDeathTest, OptionsAndParametersAreChecked) {
  IkOptions options;
  options.max_iterations = 0;
  EXPECT_DEATH(options.Check(), "max_iterations");
  SerialChainParameters params = Irb2400Parameters();
  params.controller_limits[2] = {1.0, -1.0};
  EXPECT_DEATH(SerialChain{params}, "limits");
}

}  // namespace
}  // namespace tcpcal
