// tcpcal check: after a collision, has the TCP moved? From 1-3 poses (a dataset folder of
// images, or --poses with --observations/--points) and the cell file of an earlier calibration,
// the deviation of the current TCP from the stored one with its sigma
// (calib/tcp_deviation.h: CheckTcp per pose, combined by generalised least squares with the
// stored 9x9 covariance), PASS or FAIL against --tolerance-mm, and on FAIL the corrected tool
// data. Exit codes: 0 PASS, 1 FAIL, 2 bad input (or poses that give no check).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli_format.h"
#include "explain.h"
#include "history_flags.h"
#include "measurement_input.h"
#include "subcommand.h"
#include "tcpcal/controller/tool_data.h"
#include "tcpcal/dataset/cell_file.h"
#include "tcpcal/dataset/history.h"
#include "tcpcal/dataset/json_values.h"
#include "tcpcal/pipeline/check.h"
#include "tcpcal/pipeline/history_record.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/message_list.h"
#include "tool_data_flags.h"

namespace tcpcal::cli {
namespace {

struct CheckOptionsCli {
  MeasurementFlags measurement;
  std::string cell_path;
  double tolerance_mm = ToolCheckOptions{}.tolerance_mm;
  double tolerance_deg = ToolCheckOptions{}.tolerance_deg;
  double significance = ToolCheckOptions{}.significance;
  double sigma_px = NoiseModel{}.sigma_px;
  double point_sigma_mm = NoiseModel{}.point_sigma_mm;
  double robot_sigma_mm = 0.02;
  double robot_sigma_deg = 0.002;
  std::string history_path;  // --history; default beside the cell file
  ToolDataFlags tool;
  bool json = false;
  bool explain = false;
};

std::string Sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2g", x);
  return buf;
}

// The check data, however they were given.
CheckMeasurements LoadMeasurements(const CheckOptionsCli& cli, const CellFile& cell) {
  if (cli.measurement.dataset_dir.empty() && !cli.measurement.observations_path.empty() &&
      cli.measurement.points_path.empty() && !cell.rig) {
    throw InputError("--observations: " + cli.cell_path +
                     " has no stereo rig (it came from 3-D points): give --points");
  }
  MeasurementInput in = LoadMeasurementInput("check", cli.measurement);
  CheckMeasurements m;
  m.images = std::move(in.images);
  m.pixels = std::move(in.pixels);
  m.points = std::move(in.points);
  m.notes = std::move(in.notes);
  m.unmeasured_poses = std::move(in.unmeasured_poses);
  return m;
}

nlohmann::ordered_json CheckJson(const ToolCheck& c, const CheckOptionsCli& cli,
                                 const CellFile& cell, const ToolData& tool_data) {
  const TcpDeviation& d = c.tcp;
  nlohmann::ordered_json j;
  j["status"] = c.passed ? "pass" : "fail";
  j["verdict"] = c.verdict;
  j["tool"] = cell.tool.name;
  j["cell"] = cli.cell_path;
  j["tolerance_mm"] = cli.tolerance_mm;
  j["significance"] = cli.significance;
  j["reference_tcp_mm"] = VectorJson(d.reference_tcp_mm);
  j["current_tcp_mm"] = VectorJson(d.current_tcp_mm);
  j["deviation_mm"] = VectorJson(d.deviation_mm);
  j["deviation_sigma_mm"] = VectorJson(d.sigma_mm);
  j["deviation_norm_mm"] = d.deviation_norm_mm;
  j["sigma_along_deviation_mm"] = d.sigma_along_deviation_mm;
  j["mahalanobis"] = d.mahalanobis;
  j["p_value"] = d.p_value;
  j["detectable_mm"] = d.detectable_mm;
  nlohmann::ordered_json per_pose = nlohmann::ordered_json::array();
  for (const TcpCheck& p : c.poses) {
    per_pose.push_back({{"id", p.id},
                        {"deviation_in_sensor_mm", VectorJson(p.deviation_in_sensor)},
                        {"deviation_mm", p.deviation_mm},
                        {"sigma_along_deviation_mm", p.sigma_along_deviation_mm},
                        {"p_value", p.p_value}});
  }
  j["poses"] = per_pose;
  j["excluded_poses"] = c.excluded_poses;
  if (c.axis) {
    const ToolAxisDeviation& a = c.axis->deviation;
    j["axis"] = {{"passed", a.passed},
                 {"verdict", a.verdict},
                 {"tolerance_deg", cli.tolerance_deg},
                 {"angle_deg", a.angle_deg},
                 {"sigma_along_deviation_deg", a.sigma_along_deviation_deg},
                 {"mahalanobis", a.mahalanobis},
                 {"p_value", a.p_value},
                 {"detectable_deg", a.detectable_deg},
                 {"axis_in_tool", VectorJson(a.axis_in_tool)},
                 {"reference_axis_in_flange", VectorJson(a.reference_axis_in_flange)},
                 {"current_axis_in_flange", VectorJson(a.current_axis_in_flange)}};
  } else {
    j["axis"] = nullptr;
  }
  j["significance_per_test"] = c.significance_per_test;
  if (!c.passed) j["tool_data"] = ToolDataJson(tool_data);
  j["warnings"] = c.notes;
  return j;
}

void PrintCheck(const ToolCheck& c, const CheckOptionsCli& cli, const CellFile& cell) {
  const TcpDeviation& d = c.tcp;
  std::cout << "check of tool '" << cell.tool.name << "' against " << cli.cell_path
            << " (calibrated " << cell.tool.calibrated_utc << ")\n"
            << "pose  deviation_mm  sigma_mm  p (one pose)\n";
  for (const TcpCheck& p : c.poses) {
    std::printf("%-5s %-13s %-9s %s\n", p.id.c_str(), FormatFixed(p.deviation_mm, 4).c_str(),
                FormatFixed(p.sigma_along_deviation_mm, 4).c_str(), Sci(p.p_value).c_str());
  }
  std::cout << "stored tcp_mm (flange):  " << Vec(d.reference_tcp_mm, 4) << "\n"
            << "current tcp_mm (flange): " << Vec(d.current_tcp_mm, 4) << "\n"
            << "deviation_mm:            " << Vec(d.deviation_mm, 4) << " +- " << Vec(d.sigma_mm, 4)
            << "\n"
            << "|deviation|:             " << FormatFixed(d.deviation_norm_mm, 4) << " mm, sigma "
            << FormatFixed(d.sigma_along_deviation_mm, 4) << " mm along it, p = " << Sci(d.p_value)
            << " (chi-square, 3 dof)\n"
            << "tolerance:               " << FormatFixed(cli.tolerance_mm, 4)
            << " mm; FAIL needs |deviation| > tolerance and p < " << Sci(c.significance_per_test)
            << "\n";
  if (c.axis) {
    const ToolAxisDeviation& a = c.axis->deviation;
    std::cout << "stored tool axis (flange): " << Vec(a.reference_axis_in_flange, 6) << "\n"
              << "current tool axis:         " << Vec(a.current_axis_in_flange, 6) << "\n"
              << "axis turn:                 " << FormatFixed(a.angle_deg, 4) << " deg, sigma "
              << FormatFixed(a.sigma_along_deviation_deg, 4)
              << " deg along it, p = " << Sci(a.p_value) << " (chi-square, 2 dof)\n"
              << "angle tolerance:           " << FormatFixed(cli.tolerance_deg, 4)
              << " deg; FAIL needs turn > tolerance and p < " << Sci(c.significance_per_test)
              << "\n";
  }
  for (const std::string& n : CompactPoseMessages(c.notes)) std::cout << "warning: " << n << "\n";
}

int RunCheck(const CheckOptionsCli& cli) {
  CheckPositive("--tolerance-mm", cli.tolerance_mm, true);
  CheckPositive("--tolerance-deg", cli.tolerance_deg, true);
  if (!(cli.significance > 0.0 && cli.significance < 1.0))
    throw InputError("--significance: must be in (0, 1), got " + std::to_string(cli.significance));
  CheckPositive("--sigma-px", cli.sigma_px, false);
  CheckPositive("--point-sigma-mm", cli.point_sigma_mm, false);
  CheckPositive("--robot-sigma-mm", cli.robot_sigma_mm, true);
  CheckPositive("--robot-sigma-deg", cli.robot_sigma_deg, true);
  const ToolDataOptions tool_options = ToToolDataOptions(cli.tool);
  FormatToolData(Rigid3(), tool_options);
  const CellFile cell = ReadCellFile(cli.cell_path);
  ToolCheckOptions options;
  options.tolerance_mm = cli.tolerance_mm;
  options.tolerance_deg = cli.tolerance_deg;
  options.significance = cli.significance;
  options.noise.sigma_px = cli.sigma_px;
  options.noise.point_sigma_mm = cli.point_sigma_mm;
  options.noise.robot_sigma_mm = cli.robot_sigma_mm;
  options.noise.robot_sigma_deg = cli.robot_sigma_deg;

  const StatusOr<ToolCheck> check = CheckTool(LoadMeasurements(cli, cell), cell, options);
  if (!check.ok()) {
    if (check.status().code() != StatusCode::kNotFound) throw InputError(check.status().message());
    std::cerr << "tcpcal: check: " << check.status().message() << "\n";
    return 2;
  }
  const ToolCheck& c = *check;
  const ToolData tool_data = FormatToolData(c.corrected_flange_from_tool, tool_options);
  const HistoryInput input = cli.measurement.AsHistoryInput();
  const std::string history = HistoryPath(cli.history_path, cli.cell_path);
  const HistoryRecord written =
      HistoryDb(history).Append(CheckHistoryRecord(c, cell, input, UtcTimestamp()));

  if (cli.json) {
    nlohmann::ordered_json j = CheckJson(c, cli, cell, tool_data);
    j["history"] = history;
    j["history_record"] = written.id;
    std::cout << j.dump(2) << "\n";
  } else {
    PrintCheck(c, cli, cell);
    std::cout << "history: record " << written.id << " in " << history << "\n";
    std::cout << (c.passed ? "PASS: " : "FAIL: ") << c.verdict << "\n";
    if (!c.passed)
      std::cout << "\ncorrected tool data (re-calibrate with calibrate --cell for the full "
                   "result):\n"
                << ToolDataText(tool_data);
  }
  return c.passed ? 0 : 1;
}

void RegisterCheck(CLI::App& app, RunFn& run) {
  auto o = std::make_shared<CheckOptionsCli>();
  CLI::App* cmd = app.add_subcommand(
      "check",
      "After a collision: compare the current TCP, from 1-3 poses, with the one stored in a "
      "cell file; exit 0 PASS, 1 FAIL (prints the corrected tool data)");
  AddMeasurementFlags(cmd, &o->measurement,
                      "observations.csv: id,u_left,v_left,u_right,v_right (px); the cell's rig");
  cmd->add_option("--cell", o->cell_path, "cell.json of an earlier calibrate --cell")->required();
  cmd->add_option("--tolerance-mm", o->tolerance_mm, "largest harmless TCP change |deviation|, mm")
      ->capture_default_str();
  cmd->add_option("--tolerance-deg", o->tolerance_deg,
                  "largest harmless turn of the tool axis, deg (checked when the tool has "
                  "several targets and the cell file its orientation)")
      ->capture_default_str();
  cmd->add_option("--significance", o->significance,
                  "false-alarm probability of the chi-square test of an unchanged tool")
      ->capture_default_str();
  cmd->add_option("--sigma-px", o->sigma_px,
                  "target-centre noise, px (images: the detector's own covariance)")
      ->capture_default_str();
  cmd->add_option("--point-sigma-mm", o->point_sigma_mm, "3-D point noise for --points, mm")
      ->capture_default_str();
  cmd->add_option("--robot-sigma-mm", o->robot_sigma_mm, "robot pose noise per axis, mm")
      ->capture_default_str();
  cmd->add_option("--robot-sigma-deg", o->robot_sigma_deg, "robot orientation noise, deg")
      ->capture_default_str();
  cmd->add_option("--history", o->history_path,
                  "append the result to this SQLite history (default: tcpcal-history.sqlite "
                  "beside the cell file)");
  AddToolDataFlags(cmd, o->tool);
  cmd->add_flag("--json", o->json, "print JSON (keys in docs/cli.md)");
  cmd->add_flag("--explain", o->explain, "end with one line on each figure printed");
  cmd->callback([o, &run] {
    run = [o] {
      const int code = RunCheck(*o);
      if (o->explain && !o->json) std::cout << Glossary({"tcp_mm", "p"});
      return code;
    };
  });
}

}  // namespace

TCPCAL_SUBCOMMAND("check", RegisterCheck);

}  // namespace tcpcal::cli
