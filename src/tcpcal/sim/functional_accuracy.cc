#include "tcpcal/sim/functional_accuracy.h"

#include <vector>

namespace tcpcal {

SimulatedControllerOptions SimulatedControllerOptionsOf(const SimulationOptions& options) {
  SimulatedControllerOptions c;
  c.seed = options.seed;
  c.repeatability = options.repeatability;
  if (options.kinematic_errors) {
    c.kinematic_errors = options.kinematic_error_sizes;
  } else {
    c.kinematic_errors.length_sigma_mm = 0.0;
    c.kinematic_errors.twist_sigma_rad = 0.0;
    c.kinematic_errors.joint_zero_sigma_rad = 0.0;
  }
  return c;
}

StatusOr<TipWander> SimulateTipWander(const SimulatedController& robot,
                                      const Rigid3& start_base_from_flange,
                                      const Joints& seed_q_serial,
                                      const Rigid3& told_flange_from_tool,
                                      const Rigid3& gt_flange_from_tool,
                                      const VerificationTrajectoryOptions& options) {
  const SerialChain& nominal = robot.nominal_chain();
  std::vector<TipPosition> tips;
  for (const TrajectoryPose& pose :
       MakeVerificationPoses(start_base_from_flange, told_flange_from_tool, options)) {
    StatusOr<Joints> q_serial = SolveIk(nominal, pose.base_from_flange, seed_q_serial);
    if (!q_serial.ok()) {
      return Status(q_serial.status().code(),
                    "pose " + pose.id + ": " + q_serial.status().message());
    }
    const Rigid3 gt_base_from_flange =
        robot.TrueBaseFromFlangeNoiseFree(nominal.ControllerFromSerialJoints(*q_serial));
    tips.push_back({pose.id, gt_base_from_flange * gt_flange_from_tool.translation, std::nullopt});
  }
  return MeasureTipWander(tips);
}

}  // namespace tcpcal
