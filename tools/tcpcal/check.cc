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
#include <optional>
#include <string>
#include <vector>

#include "cli_format.h"
#include "history_flags.h"
#include "subcommand.h"
#include "tcpcal/calib/recalibration.h"
#include "tcpcal/calib/tcp_deviation.h"
#include "tcpcal/calib/tool_axis_deviation.h"
#include "tcpcal/calib/tool_frame.h"
#include "tcpcal/controller/tool_data.h"
#include "tcpcal/dataset/cell_file.h"
#include "tcpcal/dataset/history.h"
#include "tcpcal/dataset/measurement_file.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/pipeline/image_dataset.h"
#include "tcpcal/util/input_error.h"
#include "tool_data_flags.h"
#include "tool_frame_output.h"

namespace tcpcal::cli {
namespace {

struct CheckOptionsCli {
  std::string dataset_dir;  // positional
  std::string cell_path;
  std::string poses_path, pose_format, observations_path, points_path;
  double tolerance_mm = TcpDeviationOptions{}.tolerance_mm;
  double tolerance_deg = ToolAxisDeviationOptions{}.tolerance_deg;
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

// The axis part of a check (several targets and a cell with a calibrated orientation).
struct AxisCheck {
  ToolFrameEstimate now;  // the tool frame from the check poses, the cell held fixed
  ToolAxisDeviation deviation;
  std::vector<ToolTarget> targets;
};

// The per-pose checks of the measurements, however they were given.
std::vector<PoseCheck> CheckPoses(const CheckOptionsCli& cli, const CellFile& cell,
                                  const NoiseModel& noise, std::vector<std::string>* notes,
                                  std::optional<ImageDataset>* images) {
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
    *images = dataset;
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

// The turn of the tool axis from the stored one (tool_axis_deviation.h), when the dataset has
// several targets and the cell a calibrated orientation; notes say why not otherwise.
std::optional<AxisCheck> CheckAxis(const std::optional<ImageDataset>& images, const CellFile& cell,
                                   const NoiseModel& noise, const ToolAxisDeviationOptions& options,
                                   std::vector<std::string>* notes) {
  const bool several = images && images->targets.size() >= 2;
  if (cell.tool.frame == "position") {
    if (several)
      notes->push_back(
          "the cell file stores the TCP only (its calibration had one target): the "
          "tool axis is not checked; re-calibrate with the targets for that");
    return std::nullopt;
  }
  if (!several) {
    notes->push_back(
        "the check data have one target: the tool axis stored in the cell file is "
        "not checked (a dataset folder with the tool's targets checks it)");
    return std::nullopt;
  }
  ToolFrameOptions frame;
  frame.known_sensor_from_base = cell.sensor_from_base;
  frame.known_sensor_from_base_covariance = cell.sensor_from_base_covariance;
  AxisCheck out;
  out.targets = images->targets;
  const StatusOr<ToolFrameEstimate> now =
      EstimateToolFrame(images->rig, out.targets, images->ToolSamples(), noise, frame);
  if (!now.ok()) {
    notes->push_back("the tool axis gives no check: " + now.status().message());
    return std::nullopt;
  }
  out.now = *now;
  out.deviation = CompareToolAxis(now->flange_from_tool, now->flange_from_tool_covariance,
                                  cell.tool.flange_from_tool, cell.tool.flange_from_tool_covariance,
                                  cell.tool.axis_in_tool, options);
  if (!out.deviation.warning.empty()) notes->push_back(out.deviation.warning);
  return out;
}

void CheckNumber(const std::string& flag, double value, bool allow_zero) {
  if (!std::isfinite(value) || value < 0.0 || (!allow_zero && value == 0.0))
    throw InputError(flag + ": must be a " + (allow_zero ? "non-negative" : "positive") +
                     " number, got " + std::to_string(value));
}

int RunCheck(const CheckOptionsCli& cli) {
  CheckNumber("--tolerance-mm", cli.tolerance_mm, true);
  CheckNumber("--tolerance-deg", cli.tolerance_deg, true);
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
  std::optional<ImageDataset> images;
  const std::vector<PoseCheck> poses = CheckPoses(cli, cell, noise, &notes, &images);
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
  // With the axis tested too, each test gets half the significance (Bonferroni), so that an
  // unchanged tool fails with probability <= --significance overall.
  const bool axis_possible = cell.tool.frame != "position" && images && images->targets.size() >= 2;
  const double per_test = axis_possible ? cli.significance / 2.0 : cli.significance;
  TcpDeviationOptions options;
  options.tolerance_mm = cli.tolerance_mm;
  options.significance = per_test;
  const TcpDeviation d = CombineTcpChecks(checks, base_from_flange, cell.Estimate(), options);
  if (!d.warning.empty()) notes.push_back(d.warning);
  ToolAxisDeviationOptions axis_options;
  axis_options.tolerance_deg = cli.tolerance_deg;
  axis_options.significance = per_test;
  const std::optional<AxisCheck> axis = CheckAxis(images, cell, noise, axis_options, &notes);
  const bool passed = d.passed && (!axis || axis->deviation.passed);
  // The corrected tool: the current TCP, and with an axis check the current orientation, in
  // the cell's convention.
  Rigid3 corrected = Rigid3::Translation(d.current_tcp_mm);
  if (axis) {
    ToolFrameEstimate now = axis->now;
    now.flange_from_tool.translation = d.current_tcp_mm;
    corrected = MakeToolFrameView(now, axis->targets, cell.tool.z_from, cell.tool.x_toward)
                    .user.flange_from_tool;
  }
  const ToolData tool_data = FormatToolData(corrected, tool_options);

  HistoryRecord record;
  record.time_utc = UtcTimestamp();
  record.command = "check";
  record.tool = cell.tool.name;
  record.method = "check";
  record.tcp_mm = d.current_tcp_mm;
  record.tcp_sigma_mm = d.sigma_mm;
  record.deviation_mm = d.deviation_mm;
  record.tolerance_mm = cli.tolerance_mm;
  record.status = passed ? "pass" : "fail";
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
    j["status"] = passed ? "pass" : "fail";
    j["verdict"] = d.verdict + (axis ? "; " + axis->deviation.verdict : "");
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
    if (axis) {
      const ToolAxisDeviation& a = axis->deviation;
      j["axis"] = {{"passed", a.passed},
                   {"verdict", a.verdict},
                   {"tolerance_deg", cli.tolerance_deg},
                   {"angle_deg", a.angle_deg},
                   {"sigma_along_deviation_deg", a.sigma_along_deviation_deg},
                   {"mahalanobis", a.mahalanobis},
                   {"p_value", a.p_value},
                   {"detectable_deg", a.detectable_deg},
                   {"axis_in_tool", Json3(a.axis_in_tool)},
                   {"reference_axis_in_flange", Json3(a.reference_axis_in_flange)},
                   {"current_axis_in_flange", Json3(a.current_axis_in_flange)}};
    } else {
      j["axis"] = nullptr;
    }
    j["significance_per_test"] = per_test;
    if (!passed) j["tool_data"] = ToolDataJson(tool_data);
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
              << " mm; FAIL needs |deviation| > tolerance and p < " << Sci(per_test) << "\n";
    if (axis) {
      const ToolAxisDeviation& a = axis->deviation;
      std::cout << "stored tool axis (flange): " << Vec(a.reference_axis_in_flange, 6) << "\n"
                << "current tool axis:         " << Vec(a.current_axis_in_flange, 6) << "\n"
                << "axis turn:                 " << Fixed(a.angle_deg, 4) << " deg, sigma "
                << Fixed(a.sigma_along_deviation_deg, 4) << " deg along it, p = " << Sci(a.p_value)
                << " (chi-square, 2 dof)\n"
                << "angle tolerance:           " << Fixed(cli.tolerance_deg, 4)
                << " deg; FAIL needs turn > tolerance and p < " << Sci(per_test) << "\n";
    }
    for (const std::string& n : notes) std::cout << "warning: " << n << "\n";
    std::cout << "history: record " << written.id << " in " << history << "\n";
    std::cout << (passed ? "PASS: " : "FAIL: ") << d.verdict
              << (axis ? "; " + axis->deviation.verdict : "") << "\n";
    if (!passed)
      std::cout << "\ncorrected tool data (re-calibrate with calibrate --cell for the full "
                   "result):\n"
                << ToolDataText(tool_data);
  }
  return passed ? 0 : 1;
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
  cmd->callback([o, &run] { run = [o] { return RunCheck(*o); }; });
}

}  // namespace

TCPCAL_SUBCOMMAND("check", RegisterCheck);

}  // namespace tcpcal::cli
