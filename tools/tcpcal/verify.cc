// tcpcal verify: the controller reoriented the tool about the TCP it was told (the poses of
// `tcpcal plan --verify`); the tip was measured in every pose (a dataset folder of images, or
// --poses with --observations/--points). Reports the tip's spread about its mean position
// (pipeline/tip_verification.h: RMS, max, per pose, in the sensor frame and along the tool axis)
// against --tolerance-mm. Exit codes: 0 PASS, 1 FAIL, 2 bad input (or no measured pose).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli_format.h"
#include "history_flags.h"
#include "measurement_input.h"
#include "rig_flags.h"
#include "subcommand.h"
#include "tcpcal/dataset/cell_file.h"
#include "tcpcal/dataset/history.h"
#include "tcpcal/dataset/json_values.h"
#include "tcpcal/pipeline/history_record.h"
#include "tcpcal/pipeline/tip_verification.h"
#include "tcpcal/report/verification_report.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal::cli {
namespace {

struct VerifyOptionsCli {
  MeasurementFlags measurement;
  std::string preset, rig_path, extrinsics_path;  // the rig of --observations
  double tolerance_mm = TipVerificationOptions{}.tolerance_mm;
  double sigma_px = NoiseModel{}.sigma_px;
  std::string cell_path;       // names the tool and its TCP, and where the history is
  std::vector<double> tcp_mm;  // the TCP the controller was told, for the record
  std::string tool_name;       // for the record (default: the cell's tool)
  std::string history_path;    // --history; default beside the cell file; none without
  std::string report_path;
  bool json = false;
};

TipVerificationMeasurements LoadVerifyMeasurements(const VerifyOptionsCli& cli) {
  MeasurementInput in = LoadMeasurementInput("verify", cli.measurement);
  TipVerificationMeasurements m;
  m.images = std::move(in.images);
  m.pixels = std::move(in.pixels);
  m.points = std::move(in.points);
  m.notes = std::move(in.notes);
  if (!m.pixels.empty()) m.rig = SelectStereoRig(cli.preset, cli.rig_path, cli.extrinsics_path);
  for (const std::string& id : in.unmeasured_poses)
    m.notes.push_back("pose " + id + " has no measurement");
  return m;
}

nlohmann::ordered_json VerifyJson(const TipVerification& v) {
  nlohmann::ordered_json j;
  j["status"] = v.passed ? "pass" : "fail";
  j["verdict"] = v.verdict;
  j["tolerance_mm"] = v.tolerance_mm;
  j["work_points"] = nlohmann::ordered_json::array();
  for (const WorkPointWander& w : v.work_points) {
    const TipWander& t = w.wander;
    nlohmann::ordered_json poses = nlohmann::ordered_json::array();
    for (const TipWanderPose& p : t.poses) {
      poses.push_back({{"id", p.id},
                       {"deviation_in_sensor_mm", VectorJson(p.deviation_in_sensor_mm)},
                       {"deviation_mm", p.deviation_mm},
                       {"along_tool_axis_mm", p.along_tool_axis_mm
                                                  ? nlohmann::ordered_json(*p.along_tool_axis_mm)
                                                  : nlohmann::ordered_json()}});
    }
    auto optional = [](const std::optional<double>& x) {
      return x ? nlohmann::ordered_json(*x) : nlohmann::ordered_json();
    };
    j["work_points"].push_back({{"work_point", w.work_point},
                                {"status", t.passed ? "pass" : "fail"},
                                {"verdict", t.verdict},
                                {"rms_mm", t.rms_mm},
                                {"max_mm", t.max_mm},
                                {"max_pose", t.max_pose},
                                {"along_axis_rms_mm", optional(t.along_axis_rms_mm)},
                                {"along_axis_max_mm", optional(t.along_axis_max_mm)},
                                {"mean_in_sensor_mm", VectorJson(t.mean_in_sensor_mm)},
                                {"poses", poses}});
  }
  j["warnings"] = v.notes;
  return j;
}

void PrintVerification(const TipVerification& v) {
  for (const WorkPointWander& w : v.work_points) {
    const TipWander& t = w.wander;
    if (v.work_points.size() > 1) std::cout << "work point " << w.work_point << "\n";
    std::printf("pose    dx_mm    dy_mm    dz_mm   |d|_mm  along_axis_mm (sensor frame)\n");
    for (const TipWanderPose& p : t.poses) {
      const Eigen::Vector3d& d = p.deviation_in_sensor_mm;
      std::printf("%-5s %8.4f %8.4f %8.4f %8.4f  %s\n", p.id.c_str(), d.x(), d.y(), d.z(),
                  p.deviation_mm,
                  p.along_tool_axis_mm ? FormatFixed(*p.along_tool_axis_mm, 4).c_str() : "-");
    }
    std::fflush(stdout);
    std::cout << "wander:     RMS " << FormatFixed(t.rms_mm, 4) << " mm, max "
              << FormatFixed(t.max_mm, 4) << " mm (pose " << t.max_pose << ")\n";
    if (t.along_axis_rms_mm) {
      std::cout << "along axis: RMS " << FormatFixed(*t.along_axis_rms_mm, 4) << " mm, max "
                << FormatFixed(*t.along_axis_max_mm, 4) << " mm\n";
    }
  }
  std::cout << "tolerance:  " << FormatFixed(v.tolerance_mm, 4)
            << " mm; FAIL when a pose's |d| exceeds it\n";
  for (const std::string& n : v.notes) std::cout << "warning: " << n << "\n";
}

int RunVerify(const VerifyOptionsCli& cli) {
  CheckPositive("--tolerance-mm", cli.tolerance_mm, true);
  CheckPositive("--sigma-px", cli.sigma_px, false);
  std::optional<CellFile> cell;
  if (!cli.cell_path.empty()) cell = ReadCellFile(cli.cell_path);
  std::optional<Eigen::Vector3d> tcp_mm;
  if (!cli.tcp_mm.empty()) {
    tcp_mm = Eigen::Vector3d(cli.tcp_mm[0], cli.tcp_mm[1], cli.tcp_mm[2]);
    if (!tcp_mm->allFinite()) throw InputError("--tcp-mm: expected three finite numbers");
  } else if (cell) {
    tcp_mm = cell->tool.flange_from_tool.translation;
  }
  const std::string tool = !cli.tool_name.empty() ? cli.tool_name : cell ? cell->tool.name : "";
  TipVerificationOptions options;
  options.tolerance_mm = cli.tolerance_mm;
  options.noise.sigma_px = cli.sigma_px;
  const StatusOr<TipVerification> verified = VerifyTip(LoadVerifyMeasurements(cli), options);
  if (!verified.ok()) throw InputError("verify: " + verified.status().message());
  const TipVerification& v = *verified;

  const HistoryInput input = cli.measurement.AsHistoryInput();
  const std::string time_utc = UtcTimestamp();
  if (!cli.report_path.empty()) {
    WriteFileAtomically(cli.report_path, VerificationReportHtml(v, {.source = input.source.string(),
                                                                    .tool = tool,
                                                                    .tcp_mm = tcp_mm,
                                                                    .time_utc = time_utc}));
  }
  const std::string history = HistoryPath(cli.history_path, cli.cell_path);
  std::optional<HistoryRecord> written;
  if (!history.empty()) {
    written = HistoryDb(history).Append(VerificationHistoryRecord(
        v, tool, tcp_mm.value_or(Eigen::Vector3d::Zero()), input, time_utc));
  }
  if (cli.json) {
    nlohmann::ordered_json j = VerifyJson(v);
    j["tool"] = tool;
    j["tcp_mm"] = tcp_mm ? VectorJson(*tcp_mm) : nlohmann::ordered_json();
    j["history"] = history.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(history);
    j["history_record"] = written ? nlohmann::ordered_json(written->id) : nlohmann::ordered_json();
    j["report"] = cli.report_path.empty() ? nlohmann::ordered_json()
                                          : nlohmann::ordered_json(cli.report_path);
    std::cout << j.dump(2) << "\n";
  } else {
    PrintVerification(v);
    if (written) std::cout << "history: record " << written->id << " in " << history << "\n";
    if (!cli.report_path.empty()) std::cout << "wrote " << cli.report_path << "\n";
    std::cout << (v.passed ? "PASS: " : "FAIL: ") << v.verdict << "\n";
  }
  return v.passed ? 0 : 1;
}

void RegisterVerify(CLI::App& app, RunFn& run) {
  auto o = std::make_shared<VerifyOptionsCli>();
  CLI::App* cmd = app.add_subcommand(
      "verify",
      "Measure how far the tip wanders while the controller reorients the tool about its TCP "
      "(the poses of plan --verify); exit 0 PASS, 1 FAIL");
  AddMeasurementFlags(
      cmd, &o->measurement,
      "observations.csv: id,u_left,v_left,u_right,v_right (px), with --preset/--rig");
  auto* preset = cmd->add_option("--preset", o->preset, "built-in rig of --observations");
  auto* file = cmd->add_option("--rig", o->rig_path, "stereo rig file of --observations");
  preset->excludes(file);
  cmd->add_option("--extrinsics", o->extrinsics_path, "extrinsics file (R T) with --rig");
  cmd->add_option("--tolerance-mm", o->tolerance_mm,
                  "largest deviation of the tip from its mean position that passes, mm")
      ->capture_default_str();
  cmd->add_option("--sigma-px", o->sigma_px,
                  "target-centre noise of --observations, px (images: the detector's own)")
      ->capture_default_str();
  cmd->add_option("--cell", o->cell_path,
                  "cell.json: the tool's name and TCP for the record; the history beside it");
  cmd->add_option("--tcp-mm", o->tcp_mm, "the TCP the controller was told, X,Y,Z mm (record)")
      ->expected(3)
      ->delimiter(',');
  cmd->add_option("--tool-name", o->tool_name, "the tool's name for the record");
  cmd->add_option("--history", o->history_path,
                  "append the result to this SQLite history (default: beside --cell; none "
                  "without either)");
  cmd->add_option("--report", o->report_path, "write the HTML verification report here");
  cmd->add_flag("--json", o->json, "print JSON (keys in docs/cli.md)");
  cmd->callback([o, &run] { run = [o] { return RunVerify(*o); }; });
}

}  // namespace

TCPCAL_SUBCOMMAND("verify", RegisterVerify);

}  // namespace tcpcal::cli
