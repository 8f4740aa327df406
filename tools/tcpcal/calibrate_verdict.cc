#include "calibrate_verdict.h"

#include <nlohmann/json.hpp>

#include "calibrate_input.h"
#include "cli_format.h"
#include "tcpcal/pipeline/calibration_methods.h"
#include "tcpcal/util/number_format.h"

namespace tcpcal::cli {
namespace {

// The fix of one cause in the CLI's words: a pose format becomes the flag (and, for a folder,
// dataset.json's key) that declares it.
std::string FixText(const MisfitCause& c, const CalibrationRun& run) {
  if (!c.pose_format) return c.fix;
  const std::string name = PoseFileFormatName(*c.pose_format);
  return "pass --pose-format " + name +
         (run.images ? " (or set \"pose_format\": \"" + name + "\" in dataset.json)" : "");
}

// The samples the run's first method was given, and the pose format they were read in;
// `dataset_pixels` holds a folder's samples.
MisfitInputs RunMisfitInputs(const CalibrationRun& run, const CalibrateOptionsCli& cli,
                             std::vector<PixelSample>* dataset_pixels) {
  if (run.images) return DatasetMisfitInputs(run.images->dataset, Noise(cli), dataset_pixels);
  MisfitInputs in;
  in.noise = Noise(cli);
  in.pose_format = ParsePoseFileFormat(run.pose_format.empty() ? "abb" : run.pose_format);
  if (run.rig && !run.pixels.empty()) {
    in.pixels = &run.pixels;
    in.rig = &*run.rig;
  } else {
    in.points = &run.points;
  }
  return in;
}

}  // namespace

std::optional<QualityGateResult> Gate(const CalibrateOptionsCli& cli, const TcpEstimate& e) {
  const std::optional<SigmaGate> gate = TcpSigmaGate(e, cli.max_sigma_mm);
  if (!gate) return std::nullopt;
  QualityGateResult out;
  out.passed = gate->passed;
  out.criterion = "max TCP sigma <= " + FormatFixed(gate->limit_mm, 4) + " mm";
  out.detail = "largest sigma " + FormatFixed(gate->largest_mm, 4) + " mm (" +
               std::string(1, "xyz"[gate->axis]) + ")";
  return out;
}

MisfitVerdict JudgeRunMisfit(const CalibrationRun& run, const CalibrateOptionsCli& cli) {
  std::vector<PixelSample> dataset_pixels;
  return JudgeMisfit(*run.results.front().estimate, RunMisfitInputs(run, cli, &dataset_pixels));
}

std::string BetterReadingsText(const CalibrationRun& run, const CalibrateOptionsCli& cli) {
  std::vector<PixelSample> dataset_pixels;
  std::string text;
  for (const MisfitCause& c : BetterPoseReadings(RunMisfitInputs(run, cli, &dataset_pixels)))
    text +=
        "tcpcal: but the likely cause is the pose file: " + c.cause + ": " + FixText(c, run) + "\n";
  return text;
}

nlohmann::ordered_json MisfitJson(const MisfitVerdict& v, const CalibrationRun& run) {
  nlohmann::ordered_json causes = nlohmann::ordered_json::array();
  for (const MisfitCause& c : v.causes) {
    nlohmann::ordered_json j = {{"cause", c.cause}, {"fix", FixText(c, run)}};
    if (c.pose_format) j["pose_format"] = PoseFileFormatName(*c.pose_format);
    causes.push_back(j);
  }
  return {{"level", MisfitLevelName(v.level)},
          {"factor", v.factor},
          {"gross_limit", v.gross_limit},
          {"rms", v.rms},
          {"unit", v.unit},
          {"rotation_trend_share", v.rotation_trend_share},
          {"rotation_trend_share_probability", v.rotation_trend_share_probability},
          {"causes", causes}};
}

std::string GrossMisfitLine(const MisfitVerdict& v) { return DescribeGrossMisfit(v); }

std::string MisfitCausesText(const MisfitVerdict& v, const CalibrationRun& run) {
  std::string text = "likely causes, most likely first:\n";
  for (size_t i = 0; i < v.causes.size(); ++i) {
    text += "  " + std::to_string(i + 1) + ". " + v.causes[i].cause + ": " +
            FixText(v.causes[i], run) + "\n";
  }
  return text;
}

}  // namespace tcpcal::cli
