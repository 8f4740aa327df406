#include "tcpcal/sim/functional_accuracy.h"

#include <string>

#include <gtest/gtest.h>

#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/calib/tip_wander.h"
#include "tcpcal/robot/robot_error.h"
#include "tcpcal/sim/simulation_request.h"
#include "tcpcal/sim/testing/ik_tolerance.h"
#include "tcpcal/sim/testing/kinematic_errors.h"
#include "tcpcal/sim/testing/simulate_or_die.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using testing::kIkToleranceMm;
using testing::SimulateOrDie;

SimulationOptions KinematicOptions(bool kinematic_errors) {
  SimulationOptions o;
  o.seed = 9;
  o.render_images = false;
  o.kinematic_errors = kinematic_errors;
  o.kinematic_error_sizes.length_sigma_mm = 0.3;
  o.kinematic_error_sizes.twist_sigma_rad = 0.03 * kDegToRad;
  o.kinematic_error_sizes.joint_zero_sigma_rad = 0.03 * kDegToRad;
  return o;
}

TEST(FunctionalAccuracy, TheControllerIsTheSimulators) {
  const SimulationOptions o = KinematicOptions(true);
  const SimulatedDataset ds = SimulateOrDie(o);
  const SimulatedController robot(ds.cell.nominal_robot, SimulatedControllerOptionsOf(o));
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(robot.kinematic_errors().dh_delta[j].a_mm, ds.gt_kinematic_errors.dh_delta[j].a_mm);
    EXPECT_EQ(robot.kinematic_errors().joint_zero_offset_controller_rad[j],
              ds.gt_kinematic_errors.joint_zero_offset_controller_rad[j]);
  }
}

TEST(FunctionalAccuracy, ATcpErrorOnAPerfectRobotWandersAsTheRotatedError) {
  // No kinematic errors: told t while the tool is at g = t + e, pose j puts the tip at
  // start * (t + R_j e), so its deviations are start.rotation * (R_j e - mean R_j e).
  const SimulationOptions o = KinematicOptions(false);
  const SimulatedDataset ds = SimulateOrDie(o);
  const SimulatedController robot(ds.cell.nominal_robot, SimulatedControllerOptionsOf(o));
  const Rigid3& gt = ds.cell.gt_flange_from_tool;
  const Eigen::Vector3d e(0.3, -0.2, 0.4);
  const Rigid3 told = Rigid3::Translation(gt.translation - e);
  const VerificationTrajectoryOptions reorient;
  const StatusOr<TipWander> w = SimulateTipWander(robot, ds.cell.start_base_from_flange,
                                                  ds.cell.start_q_serial, told, gt, reorient);
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  std::vector<TipPosition> expected;
  for (const TrajectoryPose& pose :
       MakeVerificationPoses(ds.cell.start_base_from_flange, told, reorient)) {
    const Eigen::Quaterniond r_j =
        (ds.cell.start_base_from_flange.rotation.inverse() * pose.base_from_flange.rotation);
    expected.push_back(
        {pose.id, ds.cell.start_base_from_flange.rotation * (r_j * e), std::nullopt});
  }
  const TipWander analytic = MeasureTipWander(expected).value();
  EXPECT_NEAR(w->rms_mm, analytic.rms_mm, kIkToleranceMm);
  EXPECT_NEAR(w->max_mm, analytic.max_mm, kIkToleranceMm);
  EXPECT_GT(w->rms_mm, 0.1);
  // The right TCP on a perfect robot: the tip stays put.
  const StatusOr<TipWander> right = SimulateTipWander(robot, ds.cell.start_base_from_flange,
                                                      ds.cell.start_q_serial, gt, gt, reorient);
  ASSERT_TRUE(right.ok());
  EXPECT_LT(right->max_mm, kIkToleranceMm);
}

TEST(FunctionalAccuracy, KinematicErrorsMakeEvenThePhysicalTcpWander) {
  const SimulationOptions o = KinematicOptions(true);
  const SimulatedDataset ds = SimulateOrDie(o);
  const SimulatedController robot(ds.cell.nominal_robot, SimulatedControllerOptionsOf(o));
  const StatusOr<TipWander> w =
      SimulateTipWander(robot, ds.cell.start_base_from_flange, ds.cell.start_q_serial,
                        ds.cell.gt_flange_from_tool, ds.cell.gt_flange_from_tool, {});
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  // 0.3 mm / 0.03 deg errors move the tip by tenths of a millimetre over 30 deg (an independent
  // study of the paper's design: 0.196 mm RMS with the physical TCP, median over robots); a
  // tenth of that is far outside what IK leaves.
  EXPECT_GT(w->rms_mm, 0.02);
}

TEST(FunctionalAccuracy, TheSimulatorTakesAnUncalibratedArm) {
  // Kinematic errors of 1 mm / 0.1 deg (an uncalibrated arm) as a user asks for them: every one
  // of 50 robots gives the calibration and the verification poses (IK on the nominal chain, the
  // target in view).
  for (int verify = 0; verify < 2; ++verify) {
    for (std::uint64_t seed = 1; seed <= 50; ++seed) {
      SimulationRequest r;
      r.seed = seed;
      r.kinematic_errors = true;
      r.kinematic_error_mm = 1.0;
      r.kinematic_error_deg = 0.1;
      r.verify = verify == 1;
      SimulationOptions o = ToSimulationOptions(r, [](const std::string& f) { return f; });
      o.render_images = false;
      const StatusOr<SimulatedDataset> ds = Simulate(o);
      ASSERT_TRUE(ds.ok()) << "seed " << seed << ": " << ds.status().ToString();
      EXPECT_EQ(ds->poses.size(), verify == 1 ? 8u : 12u);
    }
  }
}

// The misfit test of `ml` and the tip wander it predicts (calib/tip_wander.h
// PredictTipWanderMm), against the wander the calibrated TCP really shows.
// The centres' scatter on the simulated images (docs/formats.md), declared as it is.
constexpr double kCentreSigmaPx = 0.03;

struct CalibratedRun {
  TcpEstimate estimate;
  double simulated_wander_mm = 0.0;  // RMS, 30 reorientations within 30 deg about the estimate
};

// The paper's 6 + 6 calibration of a robot with kinematic errors of the given sizes (0: none),
// centres exact plus their scatter, `ml` with the noise model that produced them.
CalibratedRun CalibrateSimulatedRobot(std::uint64_t seed, double length_mm, double angle_deg) {
  SimulationOptions o;
  o.seed = seed;
  o.render_images = false;
  testing::SetKinematicErrors(length_mm, angle_deg, &o);
  const SimulatedDataset ds = SimulateOrDie(o);
  std::mt19937_64 rng(seed + 77);
  const std::vector<PixelSample> pixels = MeasuredCentres(ds, kCentreSigmaPx, rng);
  NoiseModel noise;
  noise.sigma_px = kCentreSigmaPx;
  noise.robot_sigma_mm = o.repeatability.position_sigma_mm;
  noise.robot_sigma_deg = o.repeatability.rotation_sigma_rad * kRadToDeg;
  CalibratedRun run;
  run.estimate = EstimateTcpMaximumLikelihood(ds.cell.rig, pixels, noise).value();
  const SimulatedController robot(ds.cell.nominal_robot, SimulatedControllerOptionsOf(o));
  VerificationTrajectoryOptions reorient;
  reorient.num_poses = 30;
  run.simulated_wander_mm =
      SimulateTipWander(robot, ds.cell.start_base_from_flange, ds.cell.start_q_serial,
                        Rigid3::Translation(run.estimate.tcp_in_flange),
                        ds.cell.gt_flange_from_tool, reorient)
          .value()
          .rms_mm;
  return run;
}

TEST(PredictedWander, FlagsKinematicErrorsAndPredictsTheWanderWithinAFactorOfOnePointFive) {
  // 40 robots with 0.3 mm / 0.03 deg kinematic errors: the misfit test fails for at least 90 %
  // (bench/functional_accuracy: 100 of 100), and where it does the predicted wander is within a
  // factor 1.5 of the simulated one in at least 90 % (the bench: 100 of 100).
  int flagged = 0, within = 0;
  for (int k = 0; k < 40; ++k) {
    const CalibratedRun run = CalibrateSimulatedRobot(500 + k, 0.3, 0.03);
    if (run.estimate.misfit_factor == 0.0) {
      EXPECT_FALSE(run.estimate.predicted_wander_mm.has_value());
      continue;
    }
    ++flagged;
    ASSERT_TRUE(run.estimate.predicted_wander_mm.has_value());
    const double ratio = *run.estimate.predicted_wander_mm / run.simulated_wander_mm;
    within += ratio >= 1.0 / 1.5 && ratio <= 1.5 ? 1 : 0;
    EXPECT_NE(run.estimate.warnings.back().find("predicted tip wander"), std::string::npos);
  }
  EXPECT_GE(flagged, 36);
  EXPECT_GE(within, 0.9 * flagged);
}

TEST(PredictedWander, APerfectRobotIsRarelyFlagged) {
  // The test's significance is 1 %: over 40 exact robots at most 2 false alarms (the bench: 0
  // of 100), and none without a predicted wander.
  int flagged = 0;
  for (int k = 0; k < 40; ++k) {
    const CalibratedRun run = CalibrateSimulatedRobot(900 + k, 0.0, 0.0);
    flagged += run.estimate.misfit_factor > 0.0 ? 1 : 0;
    EXPECT_EQ(run.estimate.predicted_wander_mm.has_value(), run.estimate.misfit_factor > 0.0);
  }
  EXPECT_LE(flagged, 2);
}

TEST(MisfitTest, ExactRobotsRaiseFalseAlarmsInAtMostTwoPercent) {
  // The misfit test (calib/misfit_statistics.h) at its 1 % significance: over 300 exact robots at
  // most 6 false alarms (bench/functional_accuracy measures 100 more).
  int flagged = 0;
  for (int k = 0; k < 300; ++k)
    flagged += CalibrateSimulatedRobot(2000 + k, 0.0, 0.0).estimate.misfit_factor > 0.0 ? 1 : 0;
  EXPECT_LE(flagged, 6);
}

TEST(MisfitTest, SmallKinematicErrorsAreFlaggedInMostRobots) {
  // 0.1 mm / 0.01 deg per joint parameter: the systematic residual is about the size of the
  // repeatability's (docs/solvers.md); the total chi2 at 1e-3 alone flagged 62 of 100. The test
  // flags 91.4 % of 1000 other such robots (docs/solvers.md), these 100: 88; at 91.4 % fewer
  // than 85 of 100 has probability 1.1 %.
  int flagged = 0;
  for (int k = 0; k < 100; ++k)
    flagged += CalibrateSimulatedRobot(3000 + k, 0.1, 0.01).estimate.misfit_factor > 0.0 ? 1 : 0;
  EXPECT_GE(flagged, 85);
}

TEST(MisfitTest, ATiltRejectedAsAnOutlierStillCountsInTheTrend) {
  // A kinematic error that concentrates in one tilt makes that tilt fail the per-pose outlier
  // test, and the fit without it passes; the trend over the used poses and the rejected ones
  // (not gross) still flags the robot. 0.1 mm / 0.01 deg robots whose calibration rejects a tilt
  // (seeds 4000-4299: 12 of 300 reject a pose, 11 of them are then flagged; before the rejected
  // poses counted, 1 of 43 such robots among 1000 others was).
  for (const std::uint64_t seed : {4012u, 4022u}) {
    const CalibratedRun run = CalibrateSimulatedRobot(seed, 0.1, 0.01);
    EXPECT_EQ(run.estimate.rejected_poses.size(), 1u) << seed;
    EXPECT_GT(run.estimate.misfit_factor, 0.0) << seed;
    // The warning says what was seen, both causes, and not that the residuals of the poses
    // used exceed the noise model (they fit it).
    bool named = false;
    for (const std::string& w : run.estimate.warnings)
      named = named || (w.starts_with("the poses rejected as outliers (" +
                                      run.estimate.rejected_poses.front() +
                                      ") follow a trend with the pose's rotation") &&
                        w.find("while the poses used fit the noise model") != std::string::npos &&
                        w.find("or those poses are bad") != std::string::npos);
    EXPECT_TRUE(named) << seed;
  }
}

}  // namespace
}  // namespace tcpcal
