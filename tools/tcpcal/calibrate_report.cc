#include "calibrate_report.h"

#include <algorithm>
#include <filesystem>
#include <opencv2/core/utility.hpp>

#include "history_flags.h"
#include "tcpcal/report/dataset_report.h"
#include "tcpcal/util/number_format.h"
#include "tool_data_flags.h"

namespace tcpcal::cli {

namespace fs = std::filesystem;

CalibrationReport BuildReport(const CalibrationRun& run, const CalibrateOptionsCli& cli,
                              const std::vector<std::string>& warnings,
                              const std::optional<QualityGateResult>& gate,
                              const ToolData& tool_data) {
  CalibrationReport report = run.images ? MakeCalibrationReport(*run.images)
                                        : MakeCalibrationReport(*run.rig, run.pixels, run.results);
  report.title = "TCP calibration — " + fs::path(run.source).filename().string();
  report.dataset = run.source;
  report.quality_gate = gate;
  for (const auto& [controller, text] : ToolDataSnippets(tool_data))
    report.tool_data.push_back({controller, text});
  // The dataset's own notes are already in the report; add the rest once.
  for (const std::string& w : warnings) {
    if (std::find(report.warnings.begin(), report.warnings.end(), w) == report.warnings.end())
      report.warnings.push_back(w);
  }
  report.versions = {{"tcpcal", TCPCAL_VERSION}, {"OpenCV", cv::getVersionString()}};
  report.timestamps = {{"calibrated", UtcTimestamp()}};
  report.settings = {
      {"--method", cli.method + (cli.compare ? " (--compare)" : "")},
      {"noise", "sigma_px " + FormatFixed(cli.sigma_px, 3) + " (detector covariance " +
                    "where available), robot " + FormatFixed(cli.robot_sigma_mm, 3) + " mm / " +
                    FormatFixed(cli.robot_sigma_deg, 4) + " deg"}};
  if (run.images) {
    report.settings.push_back({"centres", cli.no_bias_correction
                                              ? "raw ellipse centres (--no-bias-correction)"
                                              : "perspective-bias corrected"});
  }
  if (cli.max_sigma_mm > 0.0) {
    report.settings.push_back({"--max-sigma-mm", FormatFixed(cli.max_sigma_mm, 4)});
  }
  for (const std::string& path : {cli.poses_path, cli.observations_path, cli.rig_path}) {
    if (path.empty() || !fs::exists(path)) continue;
    report.inputs.push_back({path, std::to_string(fs::file_size(path)) + " bytes"});
  }
  return report;
}

}  // namespace tcpcal::cli
