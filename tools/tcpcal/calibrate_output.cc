#include "calibrate_output.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "calibrate_json.h"
#include "calibrate_report.h"
#include "calibrate_verdict.h"
#include "cli_format.h"
#include "history_flags.h"
#include "tcpcal/controller/tool_data.h"
#include "tcpcal/dataset/json_values.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/pipeline/calibration_methods.h"
#include "tcpcal/pipeline/detection_summary.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/message_list.h"
#include "tool_frame_output.h"

namespace tcpcal::cli {
namespace {

nlohmann::ordered_json ResultJson(const CalibrationRun& run, const TcpEstimate& e,
                                  const std::vector<std::string>& warnings,
                                  const std::optional<QualityGateResult>& gate,
                                  const ToolData& tool_data) {
  nlohmann::ordered_json j = EstimateJson(e);
  j["warnings"] = warnings;
  j["status"] = gate && !gate->passed ? "failed" : "ok";
  if (gate) {
    j["quality_gate"] = {
        {"passed", gate->passed}, {"criterion", gate->criterion}, {"detail", gate->detail}};
  }
  j["flange_from_tool"] = {{"translation_mm", j["tcp_mm"]}, {"rotation_wxyz", {1, 0, 0, 0}}};
  j["tool_data"] = ToolDataJson(tool_data);
  nlohmann::ordered_json skipped = nlohmann::ordered_json::array();
  for (const auto& [id, reason] : run.skipped) skipped.push_back({{"id", id}, {"reason", reason}});
  j["skipped_poses"] = skipped;
  if (run.images) {
    j["detection"] = DetectionJson(run.images->dataset);
    j["detection_summary"] = DetectionSummaryJson(SummariseDetection(run.images->dataset));
    j["robot_prediction"] = RobotPredictionJson(run.images->robot_prediction);
  }
  if (run.results.size() > 1) j["compare"] = CompareJson(run.results);
  j["input"] = run.source;
  j["created_utc"] = UtcTimestamp();
  j["tcpcal_version"] = TCPCAL_VERSION;
  // tool.json's format version: tcpcal writes the file and never reads it back, but a program
  // that reads it can tell a layout it knows (docs/formats.md).
  j["format_version"] = 1;
  return j;
}

void PrintSummary(const CalibrationRun& run, const TcpEstimate& e,
                  const std::vector<std::string>& warnings,
                  const std::optional<QualityGateResult>& gate, const ToolData& tool_data,
                  const std::optional<ToolFrameView>& frame, const std::string& heading) {
  const Eigen::Quaterniond q = CanonicalQuaternion(e.sensor_from_base.rotation);
  const Eigen::Vector3d& t = e.sensor_from_base.translation;
  if (run.results.size() > 1) {
    std::cout << "method   tcp_mm (flange frame)              sigma_mm                    "
                 "95% radius  rms      poses\n";
    for (const MethodResult& r : run.results) {
      std::printf("%-8s ", TcpMethodName(r.method));
      if (!r.estimate.ok()) {
        std::printf("no result: %s\n", r.estimate.status().message().c_str());
        continue;
      }
      const TcpEstimate& m = *r.estimate;
      std::printf("%-34s %-27s %-11s %s %-4s %zu\n", Vec(m.tcp_in_flange, 4).c_str(),
                  Vec(m.tcp_sigma_mm, 4).c_str(), FormatFixed(m.tcp_95_radius_mm, 4).c_str(),
                  FormatFixed(m.rms, 4).c_str(), m.residual_unit.c_str(), m.poses_used.size());
    }
    std::cout << "\nresult (" << TcpMethodName(e.method) << "):\n";
  } else {
    std::cout << "method " << TcpMethodName(e.method) << "\n";
  }
  std::cout << "tcp_mm (flange frame):      " << Vec(e.tcp_in_flange, 4) << "\n"
            << "tcp_sigma_mm:               " << Vec(e.tcp_sigma_mm, 4) << "\n"
            << "tcp_95_radius_mm:           " << FormatFixed(e.tcp_95_radius_mm, 4)
            << "  (sphere holding 95 % of the 3-D error)\n"
            << "sensor_from_base q_wxyz:    [" << FormatFixed(q.w(), 6) << ", "
            << FormatFixed(q.x(), 6) << ", " << FormatFixed(q.y(), 6) << ", "
            << FormatFixed(q.z(), 6) << "]\n"
            << "sensor_from_base t_mm:      " << Vec(t, 3) << "\n"
            << "rms_" << e.residual_unit << ":                     " << FormatFixed(e.rms, 4)
            << " over " << e.poses_used.size() << " poses\n";
  if (e.predicted_wander_mm) {
    std::cout << "predicted_wander_mm:        " << FormatFixed(*e.predicted_wander_mm, 4)
              << "  (RMS, reorienting about this TCP: the residuals "
              << (e.misfit_factor > 1.0
                      ? "exceed the noise model " + FormatFixed(e.misfit_factor, 2) + " x"
                      : "show a trend with the pose's rotation")
              << "; measure it with tcpcal verify)\n";
  }
  if (run.images) {
    const std::vector<std::string> lines =
        DescribeDetection(SummariseDetection(run.images->dataset));
    for (size_t k = 0; k < lines.size(); ++k) {
      std::cout << (k == 0 ? "detection:                  " : "                            ")
                << lines[k] << "\n";
    }
  }
  if (!e.rejected_poses.empty()) {
    std::cout << "rejected poses:            ";
    for (const std::string& id : e.rejected_poses) std::cout << " " << id;
    std::cout << "\n";
  }
  if (frame) {
    std::cout << "\ntool frame (all targets in one fit):\n";
    for (const ReportKeyValue& row : ToolFrameRows(*frame))
      std::printf("  %-34s %s\n", (row.key + ":").c_str(), row.value.c_str());
  }
  // Many skipped or rejected poses in a few lines; --json and the report list every one.
  for (const std::string& w : CompactPoseMessages(warnings)) std::cout << "warning: " << w << "\n";
  std::cout << "\n" << heading << "\n" << ToolDataText(tool_data);
  if (gate) {
    std::cout << "\nquality gate " << (gate->passed ? "PASSED" : "FAILED") << ": "
              << gate->criterion << "; " << gate->detail << "\n";
  }
}

// The tool frame as the outputs show it, when several targets gave one; the convention flags,
// or the cell file's, applied. InputError for convention flags without a tool frame.
std::optional<ToolFrameView> FrameView(const CalibrationRun& run, const CalibrateOptionsCli& cli) {
  std::string z_from = cli.tool_z_from, x_toward = cli.tool_x_toward;
  if (z_from.empty() && x_toward.empty() && cli.cell) {
    z_from = cli.cell->tool.z_from;
    x_toward = cli.cell->tool.x_toward;
  }
  const bool have = RunToolFrame(run) != nullptr;
  if (!have) {
    if (!cli.tool_z_from.empty() || !cli.tool_x_toward.empty())
      throw InputError(
          "--tool-z-from/--tool-x-toward: need a tool frame, i.e. a dataset folder whose "
          "dataset.json declares two or more targets" +
          std::string(
              run.images && run.images->tool_frame
                  ? " (the tool frame failed: " + run.images->tool_frame->status().message() + ")"
                  : ""));
    return std::nullopt;
  }
  return MakeToolFrameView(**run.images->tool_frame, run.images->dataset.targets, z_from, x_toward);
}

// The one-disk axis (DatasetCalibration::disk_axis); a failure becomes a warning.
std::optional<NormalAxisEstimate> DiskAxis(const CalibrationRun& run,
                                           std::vector<std::string>* warnings) {
  if (!run.images || !run.images->disk_axis) return std::nullopt;
  if (!run.images->disk_axis->ok()) {
    warnings->push_back("disk-normal axis: " + run.images->disk_axis->status().message());
    return std::nullopt;
  }
  return **run.images->disk_axis;
}

}  // namespace

const ToolFrameEstimate* RunToolFrame(const CalibrationRun& run) {
  if (!run.images || !run.images->tool_frame || !run.images->tool_frame->ok()) return nullptr;
  return &**run.images->tool_frame;
}

int Finish(const CalibrationRun& run, const CalibrateOptionsCli& cli) {
  const MethodResult& first = run.results.front();
  if (!first.estimate.ok()) {
    const StatusCode code = first.estimate.status().code();
    const bool refused = code == StatusCode::kDegenerate || code == StatusCode::kInvalidArgument;
    std::cerr << "tcpcal: calibration " << (refused ? "refused" : "failed") << ": "
              << first.estimate.status().ToString() << "\n"
              << BetterReadingsText(run, cli);
    // A design or dataset that cannot determine the TCP is bad input (exit 2); anything else
    // is a failed run.
    return refused ? 2 : 1;
  }
  const TcpEstimate& e = *first.estimate;
  std::vector<std::string> warnings = run.notes;
  warnings.insert(warnings.end(), e.warnings.begin(), e.warnings.end());
  for (size_t i = 1; i < run.results.size(); ++i) {
    if (!run.results[i].estimate.ok())
      warnings.push_back(std::string(TcpMethodName(run.results[i].method)) +
                         " gave no result: " + run.results[i].estimate.status().message());
  }
  const ToolDataFlags defaults;
  if (cli.tool.abb_tooldata.empty() && cli.tool.mass_kg == defaults.mass_kg &&
      cli.tool.cog_mm == defaults.cog_mm)
    warnings.push_back(
        "the ABB tooldata's load (1 kg at the flange) is a placeholder: pass the tool's current "
        "tooldata with --abb-tooldata to keep its load, or give --mass-kg and --cog-mm");
  const std::optional<QualityGateResult> gate = Gate(cli, e);
  const MisfitVerdict misfit = JudgeRunMisfit(run, cli);
  const bool gross = misfit.level == MisfitLevel::kGross;
  if (!misfit.far_off_kinematics.empty()) warnings.push_back(misfit.far_off_kinematics);
  const std::optional<ToolFrameView> frame = FrameView(run, cli);
  const ToolDataOptions tool_options = ToToolDataOptions(cli.tool);
  const Rigid3 flange_from_tool =
      frame ? frame->user.flange_from_tool : ToolFrameForTcp(e.tcp_in_flange, tool_options);
  const bool kept_orientation = !frame && RotationDistance(flange_from_tool, Rigid3()) > 0.0;
  if (kept_orientation)
    warnings.push_back("the tool's orientation " +
                       QuaternionWxyzJson(flange_from_tool.rotation).dump() +
                       " (q_wxyz) is kept from --abb-tooldata in every controller's tool data: "
                       "one target calibrates the TCP's position, not the tool's axes");
  const ToolData tool_data = FormatToolData(flange_from_tool, tool_options);
  // Before ResultJson: a failed disk axis is one of the warnings tool.json lists.
  const std::optional<NormalAxisEstimate> disk_axis = DiskAxis(run, &warnings);
  nlohmann::ordered_json j = ResultJson(run, e, warnings, gate, tool_data);
  if (kept_orientation)
    j["flange_from_tool"]["rotation_wxyz"] = QuaternionWxyzJson(flange_from_tool.rotation);
  if (gross) j["status"] = "failed";
  j["misfit"] = MisfitJson(misfit, run);
  if (disk_axis) j["disk_axis"] = DiskAxisJson(*disk_axis);
  if (frame) {
    j["tool_frame"] = ToolFrameJson(*frame);
    j["flange_from_tool"]["rotation_wxyz"] = j["tool_frame"]["flange_from_tool"]["rotation_wxyz"];
  }
  if (cli.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    PrintSummary(run, e, warnings, gate, tool_data, frame, ToolDataHeading(cli.tool, tool_data));
    if (disk_axis) {
      std::cout << "\ndisk normal as the tool axis (valid if the disk is square to the tool):\n"
                << "  axis in the flange:  " << Vec(disk_axis->axis_in_flange, 6) << " +- "
                << FormatFixed(disk_axis->sigma_deg, 4) << " deg, "
                << FormatFixed(disk_axis->angle_to_flange_z_deg, 4) << " deg from flange z ("
                << disk_axis->poses << " poses, scatter "
                << FormatFixed(disk_axis->scatter_rms_deg, 4) << " deg RMS)\n";
    }
    if (gross)
      std::cout << "\nresult FAILED: " << GrossMisfitLine(misfit) << "\n"
                << MisfitCausesText(misfit, run);
  }
  if (!cli.out_path.empty()) {
    WriteFileAtomically(cli.out_path, j.dump(2) + "\n");
    if (!cli.json) std::cout << "wrote " << cli.out_path << "\n";
  }
  if (!cli.report_path.empty()) {
    CalibrationReport report = BuildReport(run, cli, warnings, gate, tool_data);
    if (frame) report.tool_frame = ToolFrameRows(*frame);
    if (gross)
      report.warnings.insert(report.warnings.begin(), "result FAILED: " + GrossMisfitLine(misfit) +
                                                          "; " + MisfitCausesText(misfit, run));
    if (disk_axis) {
      report.tool_frame.push_back(
          {"disk normal as the tool axis (valid if the disk is square to the tool)",
           Vec(disk_axis->axis_in_flange, 6) + " +- " + FormatFixed(disk_axis->sigma_deg, 4) +
               " deg, " + FormatFixed(disk_axis->angle_to_flange_z_deg, 4) + " deg from flange z"});
    }
    WriteCalibrationReport(cli.report_path, report);
    if (!cli.json) std::cout << "wrote " << cli.report_path << "\n";
  }
  if (gross)
    std::cerr << "tcpcal: calibration failed: " << GrossMisfitLine(misfit)
              << " (results written, marked failed)\n";
  if (gate && !gate->passed) {
    std::cerr << "tcpcal: quality gate failed: " << gate->criterion << "; " << gate->detail
              << " (results written, marked failed)\n";
    return 1;
  }
  return gross ? 1 : 0;
}

}  // namespace tcpcal::cli
