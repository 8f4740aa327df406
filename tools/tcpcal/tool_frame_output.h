// How calibrate and check show a tool frame: the user's convention applied
// (--tool-z-from/--tool-x-toward, calib/tool_frame.h ToolFromUserFrame), the rows of the summary
// and the report, and the `tool_frame` object of tool.json (docs/cli.md).
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <utility>
#include <vector>

#include "tcpcal/calib/tool_frame.h"
#include "tcpcal/report/calibration_report.h"

namespace tcpcal::cli {

// A tool frame as the outputs show it.
struct ToolFrameView {
  ToolFrameObservability observability = ToolFrameObservability::kFull;
  std::vector<ToolTarget> targets;
  std::string z_from, x_toward;      // the convention's target ids (empty: declared)
  ToolFrameInUserAxes user;          // flange_from_tool, covariance, axis sigmas in the user frame
  Rigid3 declared_flange_from_tool;  // in the frame the targets are declared in
  Eigen::Vector3d axis_in_tool = Eigen::Vector3d::UnitZ();  // declared frame
  double axis_sigma_deg = 0.0;
  // (pose id, target id) of the sightings the solve left out (ToolFrameEstimate).
  std::vector<std::pair<std::string, std::string>> excluded_sightings;
};

// Throws InputError (exit 2) for a convention that names an unknown target etc.
// ToolFromUserFrame's message with the field at fault named as its flag (z_from: ->
// --tool-z-from: , x_toward: -> --tool-x-toward: ).
std::string ToolFrameFlagMessage(const Status& status);

ToolFrameView MakeToolFrameView(const ToolFrameEstimate& frame,
                                const std::vector<ToolTarget>& targets, const std::string& z_from,
                                const std::string& x_toward);

// Rows for the summary and the report: frame, rotation (q_wxyz and ABB/KUKA-style ABC), axis
// sigmas, convention.
std::vector<ReportKeyValue> ToolFrameRows(const ToolFrameView& view);

// tool.json's "tool_frame" object.
nlohmann::ordered_json ToolFrameJson(const ToolFrameView& view);

}  // namespace tcpcal::cli
