// The design `tcpcal plan` writes by default (pipeline/calibration_program.h,
// kDefaultPlannedOrientations) is the one whose calibration tells a robot's kinematic error from
// the noise: `ml`'s misfit test (docs/solvers.md, "The misfit test and the predicted wander") on
// simulated robots calibrated with the default plan's counts, step and tilt.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>

#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/pipeline/calibration_program.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/sim/testing/kinematic_errors.h"
#include "tcpcal/sim/testing/simulate_or_die.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

// The centres' scatter on the simulated images (docs/formats.md), declared as it is.
constexpr double kDesignCentreSigmaPx = 0.03;

std::string AsGivenField(const std::string& field) { return field; }

// Whether `ml` flags the robot of `seed` (kinematic errors of the given sizes; 0: none),
// calibrated with the default plan's trajectory; `poses` receives the number of poses.
bool MisfitFlagged(std::uint64_t seed, double length_mm, double angle_deg, int* poses) {
  CalibrationProgramRequest request;
  request.tcp_mm = {0.0, 0.0, 165.0};
  SimulationOptions o;
  o.trajectory = ToCalibrationPlanOptions(request, AsGivenField).trajectory;
  o.seed = seed;
  o.render_images = false;
  testing::SetKinematicErrors(length_mm, angle_deg, &o);
  const SimulatedDataset ds = testing::SimulateOrDie(o);
  *poses = static_cast<int>(ds.poses.size());
  std::mt19937_64 rng(seed + 77);
  NoiseModel noise;
  noise.sigma_px = kDesignCentreSigmaPx;
  noise.robot_sigma_mm = o.repeatability.position_sigma_mm;
  noise.robot_sigma_deg = o.repeatability.rotation_sigma_rad * kRadToDeg;
  const StatusOr<TcpEstimate> estimate = EstimateTcpMaximumLikelihood(
      ds.cell.rig, MeasuredCentres(ds, kDesignCentreSigmaPx, rng), noise);
  EXPECT_TRUE(estimate.ok()) << seed << ": " << estimate.status().ToString();
  return estimate.ok() && estimate->misfit_factor > 0.0;
}

TEST(PlannedDesign, TheDefaultPlanHasTwelveTilts) {
  CalibrationProgramRequest request;
  request.tcp_mm = {0.0, 0.0, 165.0};
  const CalibrationPlanOptions plan = ToCalibrationPlanOptions(request, AsGivenField);
  EXPECT_EQ(plan.trajectory.num_translations, 6);
  EXPECT_EQ(plan.trajectory.num_orientations, 12);
  EXPECT_DOUBLE_EQ(plan.trajectory.tilt_rad, 25.0 * kDegToRad);
}

TEST(PlannedDesign, FlagsASmallKinematicErrorInNineteenOfTwentyRobots) {
  // 0.1 mm / 0.01 deg per joint parameter. The bench flags 1927 of 2000 such robots (96.4 %,
  // BENCHMARKS.md "The design decides the misfit test's power"); at that rate fewer than 90 of
  // 100 has probability 0.1 %. The paper's 6 tilts flag 89.5 %: at that rate 90 or more of 100
  // has probability 52 %, so this bounds the default design's power, it does not rank designs.
  int flagged = 0;
  for (int k = 0; k < 100; ++k) {
    int poses = 0;
    flagged += MisfitFlagged(7000 + k, 0.1, 0.01, &poses) ? 1 : 0;
    ASSERT_EQ(poses, 18) << 7000 + k;
  }
  EXPECT_GE(flagged, 90);
}

TEST(PlannedDesign, RaisesFewFalseAlarmsOnAnExactRobot) {
  // The test's significance is 1 % (21 of 2000 exact robots in the bench); more than 5 of 100
  // has probability 0.07 % at 1.05 %.
  int flagged = 0;
  for (int k = 0; k < 100; ++k) {
    int poses = 0;
    flagged += MisfitFlagged(8000 + k, 0.0, 0.0, &poses) ? 1 : 0;
  }
  EXPECT_LE(flagged, 5);
}

}  // namespace
}  // namespace tcpcal
