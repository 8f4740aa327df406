// `tcpcal plan` as a library call: the planned trajectory (plan/calibration_plan.h), the TCP
// sigma its design predicts (plan/design_sigma.h), and the files that run it: poses.csv and the
// RAPID, KRL and URScript programs (controller/robot_program.h).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/controller/robot_program.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/plan/calibration_plan.h"
#include "tcpcal/plan/design_sigma.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct CalibrationProgram {
  CalibrationPlan plan;
  DesignSigma sigma;
  std::vector<RobotPose> rows;             // poses.csv's rows, in plan order
  std::vector<ProgramPose> program_poses;  // with controller joints when a robot planned it
};

// PlanCalibration then PredictDesignSigma at the nominal TCP. The planner's status when it
// fails (the start pose, rig or design: all the user's); kDegenerate "this design cannot
// calibrate: ..." when the design's sigma cannot be predicted.
StatusOr<CalibrationProgram> PlanCalibrationProgram(const StereoRig& rig, const Rigid3& start,
                                                    const CalibrationPlanOptions& plan_options,
                                                    const DesignSigmaOptions& sigma_options);

// (file name, contents) of poses.csv (ABB convention), NAME.mod, NAME.src and NAME.script,
// NAME = options.name; all generated before any is written.
std::vector<std::pair<std::string, std::string>> CalibrationProgramFiles(
    const CalibrationProgram& program, const RobotProgramOptions& options);

}  // namespace tcpcal
