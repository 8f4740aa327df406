// The pose table of `tcpcal plan` (plan.cc): the planned poses with their kind, ABB pose and
// predicted pixels, as text and as the "poses" array of --json (docs/cli.md).
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <utility>
#include <vector>

#include "tcpcal/pipeline/calibration_program.h"
#include "tcpcal/plan/calibration_plan.h"

namespace tcpcal::cli {

nlohmann::ordered_json PlanPosesJson(const CalibrationPlan& plan);

// The header line and one line per pose on stdout.
void PrintPlanPoses(const CalibrationPlan& plan);

// Creates `dir` and writes each (file name, contents) atomically; all were generated before.
void WritePlanFiles(const std::string& dir,
                    const std::vector<std::pair<std::string, std::string>>& files);

// plan --verify: PlanVerificationProgram from the starts, the files written into out_dir when
// given, the poses printed (or the JSON of docs/cli.md). Exit code 0; InputError when a pose
// fails.
int RunPlanVerification(const StereoRig& rig, const std::vector<Rigid3>& starts,
                        const CalibrationPlanOptions& plan_options,
                        const CalibrationProgramRequest& request, const FieldName& flag_of,
                        const std::string& out_dir, bool json);

}  // namespace tcpcal::cli
