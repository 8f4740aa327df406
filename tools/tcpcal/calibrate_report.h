// The HTML report of a `tcpcal calibrate` run (report/calibration_report.h): the run's poses,
// detections and estimates, with the command's settings, inputs and versions.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "calibrate_output.h"
#include "tcpcal/controller/tool_data.h"
#include "tcpcal/report/calibration_report.h"

namespace tcpcal::cli {

// The report of `run` as calibrate --report writes it: warnings (each once), the quality gate
// and the tool data of every controller.
CalibrationReport BuildReport(const CalibrationRun& run, const CalibrateOptionsCli& cli,
                              const std::vector<std::string>& warnings,
                              const std::optional<QualityGateResult>& gate,
                              const ToolData& tool_data);

}  // namespace tcpcal::cli
