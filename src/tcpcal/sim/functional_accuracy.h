// Functional accuracy in the simulator: what a TCP gives a user of the simulated robot. The
// controller, told a TCP, reorients the tool about it (MakeVerificationPoses, trajectory.h),
// computing the flange poses with its NOMINAL chain; the flange really is where the TRUE chain
// puts those joints, so the physical tip (the true tool's origin) wanders by what the told
// TCP's error and the robot's kinematic errors make it. The wander (calib/tip_wander.h) is taken
// of the true tip in the base frame, without repeatability noise: the TCP's and the model's
// share, not the robot's scatter.
#pragma once

#include "tcpcal/calib/tip_wander.h"
#include "tcpcal/robot/robot_error.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/sim/trajectory.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

// The simulated controller Simulate(options) moves: same seed, same kinematic errors (none
// when options.kinematic_errors is false), same repeatability.
SimulatedControllerOptions SimulatedControllerOptionsOf(const SimulationOptions& options);

// The true tip's wander over the reorientations about told_flange_from_tool at the work point
// start_base_from_flange (a flange pose), each pose solved by IK on robot's nominal chain
// seeded at seed_q_serial. The IK's status naming the pose when a pose is out of reach.
StatusOr<TipWander> SimulateTipWander(const SimulatedController& robot,
                                      const Rigid3& start_base_from_flange,
                                      const Joints& seed_q_serial,
                                      const Rigid3& told_flange_from_tool,
                                      const Rigid3& gt_flange_from_tool,
                                      const VerificationTrajectoryOptions& options);

}  // namespace tcpcal
