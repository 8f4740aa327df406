// tcpcal check: after a collision, has the TCP moved? From 1-3 poses (a dataset folder of
// images, or --poses with --observations/--points) and the cell file of an earlier calibration,
// the deviation of the current TCP from the stored one with its sigma
// (calib/tcp_deviation.h: CheckTcp per pose, combined by generalised least squares with the
// stored 9x9 covariance), PASS or FAIL against --tolerance-mm, and on FAIL the corrected tool
// data. Exit codes: 0 PASS, 1 FAIL, 2 bad input (or poses that give no check).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_format.h"
#include "history_flags.h"
#include "subcommand.h"
#include "tcpcal/calib/recalibration.h"
#include "tcpcal/calib/tcp_deviation.h"
#include "tcpcal/dataset/cell_file.h"
#include "tcpcal/dataset/history.h"
#include "tcpcal/dataset/image_dataset.h"
#include "tcpcal/dataset/measurement_file.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/report/tool_data.h"
#include "tcpcal/util/input_error.h"
#include "tool_data_flags.h"

namespace tcpcal::cli {
namespace {

struct CheckOptionsCli {
  std::string dataset_dir;  // positional
  std::string cell_path;
  std::string poses_path, pose_format, observations_path, points_path;
  double tolerance_mm = TcpDeviationOptions{}.tolerance_mm;
  double significance = TcpDeviationOptions{}.significance;
  double sigma_px = NoiseModel{}.sigma_px;
  double point_sigma_mm = NoiseModel{}.point_sigma_mm;
  double robot_sigma_mm = 0.02;
  double robot_sigma_deg = 0.002;
  std::string history_path;  // --history; default beside the cell file
  ToolDataFlags tool;
  bool json = false;
};

std::string Sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2g", x);
  return buf;
}

nlohmann::ordered_json Json3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

struct PoseCheck {
  TcpCheck check;
  Rigid3 base_from_flange;
};

// The per-pose checks of the measurements, however they were given.
std::vector<PoseCheck> CheckPoses(const CheckOptionsCli& cli, const CellFile& cell,
                                  const NoiseModel& noise, std::vector<std::string>* notes) {
  const TcpEstimate reference = cell.Estimate();
  std::vector<PoseCheck> out;
  auto add = [&](const std::string& id, const Rigid3& pose, const StatusOr<TcpCheck>& check) {
    if (!check.ok()) {
      notes->push_back("pose " + id + " gives no check: " + check.status().message());
      return;
    }
    out.push_back({*check, pose});
  };
  if (!cli.dataset_dir.empty()) {
    if (!cli.poses_path.empty() || !cli.observations_path.empty() || !cli.points_path.empty())
      throw InputError(
          "check: give either a dataset folder DIR or --poses with --observations/--points, not "
          "both");
    ImageDatasetOptions options;
    if (!cli.pose_format.empty()) options.pose_format = cli.pose_format;
    const ImageDataset dataset = LoadImageDataset(cli.dataset_dir, options);
    notes->insert(notes->end(), dataset.notes.begin(), dataset.notes.end());
    for (const std::string& s : dataset.SkippedPoses()) notes->push_back("skipped " + s);
    for (const PixelSample& s : dataset.Samples())
      add(s.id, s.base_from_flange, CheckTcp(dataset.rig, s, reference, noise));
    return out;
  }
  if (cli.poses_path.empty() || cli.observations_path.empty() == cli.points_path.empty())
    throw InputError(
        "check: give a dataset folder DIR, or --poses FILE with exactly one of --observations "
        "FILE and --points FILE");
  const std::vector<RobotPose> poses = ReadPoseFile(
      cli.poses_path,
      ParsePoseFileFormat(cli.pose_format.empty() ? "abb" : cli.pose_format, "--pose-format"));
  std::vector<std::string> skipped;
  if (!cli.points_path.empty()) {
    for (const PointSample& s :
         JoinByPoseId(poses, ReadPointsCsv(cli.points_path), cli.points_path, &skipped))
      add(s.id, s.base_from_flange, CheckTcp(s, reference, noise));
  } else {
    if (!cell.rig)
      throw InputError("--observations: " + cli.cell_path +
                       " has no stereo rig (it came from 3-D points): give --points");
    for (const PixelSample& s : JoinByPoseId(poses, ReadObservationsCsv(cli.observations_path),
                                             cli.observations_path, &skipped))
      add(s.id, s.base_from_flange, CheckTcp(*cell.rig, s, reference, noise));
  }
  for (const std::string& id : skipped) notes->push_back("pose " + id + " has no measurement");
  return out;
}

void CheckNumber(const std::string& flag, double value, bool allow_zero) {
  if (!std::isfinite(value) || value < 0.0 || (!allow_zero && value == 0.0))
    throw InputError(flag + ": must be a " + (allow_zero ? "non-negative" : "positive") +
                     " number, got " + std::to_string(value));
}

int RunCheck(const CheckOptionsCli& cli) {
  CheckNumber("--tolerance-mm", cli.tolerance_mm, true);
  if (!(cli.significance > 0.0 && cli.significance < 1.0))
    throw InputError("--significance: must be in (0, 1), got " + std::to_string(cli.significance));
  CheckNumber("--sigma-px", cli.sigma_px, false);
  CheckNumber("--point-sigma-mm", cli.point_sigma_mm, false);
  CheckNumber("--robot-sigma-mm", cli.robot_sigma_mm, true);
  CheckNumber("--robot-sigma-deg", cli.robot_sigma_deg, true);
  const ToolDataOptions tool_options = ToToolDataOptions(cli.tool);
  FormatToolData(Rigid3(), tool_options);
  const CellFile cell = ReadCellFile(cli.cell_path);
  NoiseModel noise;
  noise.sigma_px = cli.sigma_px;
  noise.point_sigma_mm = cli.point_sigma_mm;
  noise.robot_sigma_mm = cli.robot_sigma_mm;
  noise.robot_sigma_deg = cli.robot_sigma_deg;

  std::vector<std::string> notes;
  const std::vector<PoseCheck> poses = CheckPoses(cli, cell, noise, &notes);
  if (poses.empty()) {
    std::cerr << "tcpcal: check: no pose gives a check";
    for (const std::string& n : notes) std::cerr << "; " << n;
    std::cerr << "\n";
    return 2;
  }
  std::vector<TcpCheck> checks;
  std::vector<Rigid3> base_from_flange;
  for (const PoseCheck& p : poses) {
    checks.push_back(p.check);
    base_from_flange.push_back(p.base_from_flange);
  }
  TcpDeviationOptions options;
  options.tolerance_mm = cli.tolerance_mm;
  options.significance = cli.significance;
  const TcpDeviation d = CombineTcpChecks(checks, base_from_flange, cell.Estimate(), options);
  if (!d.warning.empty()) notes.push_back(d.warning);
  const ToolData tool_data = FormatToolData(Rigid3::Translation(d.current_tcp_mm), tool_options);

  HistoryRecord record;
  record.time_utc = UtcTimestamp();
  record.command = "check";
  record.tool = cell.tool.name;
  record.method = "check";
  record.tcp_mm = d.current_tcp_mm;
  record.tcp_sigma_mm = d.sigma_mm;
  record.deviation_mm = d.deviation_mm;
  record.tolerance_mm = cli.tolerance_mm;
  record.status = d.passed ? "pass" : "fail";
  const std::string input = !cli.dataset_dir.empty()   ? cli.dataset_dir
                            : !cli.points_path.empty() ? cli.points_path
                                                       : cli.observations_path;
  record.input = std::filesystem::absolute(input).string();
  record.input_digest = InputDigest(
      !cli.dataset_dir.empty() ? DatasetDigestFiles(cli.dataset_dir)
                               : std::vector<std::filesystem::path>{
                                     cli.poses_path, cli.observations_path, cli.points_path});
  const std::string history = HistoryPath(cli.history_path, cli.cell_path);
  const HistoryRecord written = HistoryDb(history).Append(record);

  if (cli.json) {
    nlohmann::ordered_json j;
    j["status"] = d.passed ? "pass" : "fail";
    j["verdict"] = d.verdict;
    j["tool"] = cell.tool.name;
    j["cell"] = cli.cell_path;
    j["tolerance_mm"] = cli.tolerance_mm;
    j["significance"] = cli.significance;
    j["reference_tcp_mm"] = Json3(d.reference_tcp_mm);
    j["current_tcp_mm"] = Json3(d.current_tcp_mm);
    j["deviation_mm"] = Json3(d.deviation_mm);
    j["deviation_sigma_mm"] = Json3(d.sigma_mm);
    j["deviation_norm_mm"] = d.deviation_norm_mm;
    j["sigma_along_deviation_mm"] = d.sigma_along_deviation_mm;
    j["mahalanobis"] = d.mahalanobis;
    j["p_value"] = d.p_value;
    j["detectable_mm"] = d.detectable_mm;
    nlohmann::ordered_json per_pose = nlohmann::ordered_json::array();
    for (const TcpCheck& c : checks) {
      per_pose.push_back({{"id", c.id},
                          {"deviation_in_sensor_mm", Json3(c.deviation_in_sensor)},
                          {"deviation_mm", c.deviation_mm},
                          {"sigma_along_deviation_mm", c.sigma_along_deviation_mm},
                          {"p_value", c.p_value}});
    }
    j["poses"] = per_pose;
    if (!d.passed) j["tool_data"] = ToolDataJson(tool_data);
    j["warnings"] = notes;
    j["history"] = history;
    j["history_record"] = written.id;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "check of tool '" << cell.tool.name << "' against " << cli.cell_path
              << " (calibrated " << cell.tool.calibrated_utc << ")\n"
              << "pose  deviation_mm  sigma_mm  p (one pose)\n";
    for (const TcpCheck& c : checks) {
      std::printf("%-5s %-13s %-9s %s\n", c.id.c_str(), Fixed(c.deviation_mm, 4).c_str(),
                  Fixed(c.sigma_along_deviation_mm, 4).c_str(), Sci(c.p_value).c_str());
    }
    std::cout << "stored tcp_mm (flange):  " << Vec(d.reference_tcp_mm, 4) << "\n"
              << "current tcp_mm (flange): " << Vec(d.current_tcp_mm, 4) << "\n"
              << "deviation_mm:            " << Vec(d.deviation_mm, 4) << " +- "
              << Vec(d.sigma_mm, 4) << "\n"
              << "|deviation|:             " << Fixed(d.deviation_norm_mm, 4) << " mm, sigma "
              << Fixed(d.sigma_along_deviation_mm, 4) << " mm along it, p = " << Sci(d.p_value)
              << " (chi-square, 3 dof)\n"
              << "tolerance:               " << Fixed(cli.tolerance_mm, 4)
              << " mm; FAIL needs |deviation| > tolerance and p < " << Sci(cli.significance)
              << "\n";
    for (const std::string& n : notes) std::cout << "warning: " << n << "\n";
    std::cout << "history: record " << written.id << " in " << history << "\n";
    std::cout << (d.passed ? "PASS: " : "FAIL: ") << d.verdict << "\n";
    if (!d.passed)
      std::cout << "\ncorrected tool data (re-calibrate with calibrate --cell for the full "
                   "result):\n"
                << ToolDataText(tool_data);
  }
  return d.passed ? 0 : 1;
}

void RegisterCheck(CLI::App& app, RunFn& run) {
  auto o = std::make_shared<CheckOptionsCli>();
  CLI::App* cmd = app.add_subcommand(
      "check",
      "After a collision: compare the current TCP, from 1-3 poses, with the one stored in a "
      "cell file; exit 0 PASS, 1 FAIL (prints the corrected tool data)");
  cmd->add_option("dir", o->dataset_dir,
                  "dataset folder of images: rig.yaml, poses.csv, left/, right/, dataset.json");
  cmd->add_option("--cell", o->cell_path, "cell.json of an earlier calibrate --cell")->required();
  cmd->add_option("--poses", o->poses_path, "poses.csv (instead of DIR)");
  cmd->add_option("--pose-format", o->pose_format, "pose file format (default abb)");
  cmd->add_option("--observations", o->observations_path,
                  "observations.csv: id,u_left,v_left,u_right,v_right (px); the cell's rig");
  cmd->add_option("--points", o->points_path, "points.csv: id,x_mm,y_mm,z_mm (sensor frame)");
  cmd->add_option("--tolerance-mm", o->tolerance_mm, "largest harmless TCP change |deviation|, mm")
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
  cmd->callback([o, &run] { run = [o] { return RunCheck(*o); }; });
}

}  // namespace

TCPCAL_SUBCOMMAND("check", RegisterCheck);

}  // namespace tcpcal::cli
