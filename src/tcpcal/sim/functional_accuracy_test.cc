#include "tcpcal/sim/functional_accuracy.h"

#include <gtest/gtest.h>

#include "tcpcal/sim/testing/ik_tolerance.h"
#include "tcpcal/sim/testing/simulate_or_die.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using testing::kIkToleranceMm;
using testing::SimulateOrDie;

SimulationOptions Options(bool kinematic_errors) {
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
  const SimulationOptions o = Options(true);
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
  const SimulationOptions o = Options(false);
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
  const SimulationOptions o = Options(true);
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

}  // namespace
}  // namespace tcpcal
