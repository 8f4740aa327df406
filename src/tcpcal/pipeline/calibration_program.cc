#include "tcpcal/pipeline/calibration_program.h"

namespace tcpcal {

StatusOr<CalibrationProgram> PlanCalibrationProgram(const StereoRig& rig, const Rigid3& start,
                                                    const CalibrationPlanOptions& plan_options,
                                                    const DesignSigmaOptions& sigma_options) {
  StatusOr<CalibrationPlan> plan = PlanCalibration(rig, start, plan_options);
  if (!plan.ok()) return plan.status();
  CalibrationProgram out;
  out.plan = std::move(plan).value();
  std::vector<Rigid3> flanges;
  for (const TrajectoryPose& pose : out.plan.poses) flanges.push_back(pose.base_from_flange);
  StatusOr<DesignSigma> sigma = PredictDesignSigma(
      rig, flanges, out.plan.assumed_sensor_from_base,
      plan_options.trajectory.nominal_flange_from_tool.translation, sigma_options);
  if (!sigma.ok())
    return Status(StatusCode::kDegenerate,
                  "this design cannot calibrate: " + sigma.status().message());
  out.sigma = *sigma;
  for (const TrajectoryPose& pose : out.plan.poses) {
    RobotPose row;
    row.id = pose.id;
    row.base_from_flange = pose.base_from_flange;
    row.kind = pose.kind;
    out.rows.push_back(row);
    std::optional<Joints> q_controller;
    if (plan_options.robot)
      q_controller = plan_options.robot->ControllerFromSerialJoints(pose.q_serial);
    out.program_poses.push_back({pose.id, pose.base_from_flange, q_controller});
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> CalibrationProgramFiles(
    const CalibrationProgram& program, const RobotProgramOptions& options) {
  const Rigid3& start = program.plan.start_base_from_flange;
  return {{"poses.csv", FormatPoseCsv(program.rows, PoseConvention::kAbb)},
          {options.name + ".mod", FormatRapidModule(start, program.program_poses, options)},
          {options.name + ".src", FormatKrlProgram(start, program.program_poses, options)},
          {options.name + ".script", FormatUrScript(start, program.program_poses, options)}};
}

}  // namespace tcpcal
