// The pose table of `tcpcal plan` (plan.cc): the planned poses with their kind, ABB pose and
// predicted pixels, as text and as the "poses" array of --json (docs/cli.md).
#pragma once

#include <nlohmann/json_fwd.hpp>

#include "tcpcal/plan/calibration_plan.h"

namespace tcpcal::cli {

nlohmann::ordered_json PlanPosesJson(const CalibrationPlan& plan);

// The header line and one line per pose on stdout.
void PrintPlanPoses(const CalibrationPlan& plan);

}  // namespace tcpcal::cli
