// tcpcal calibrate: the TCP (and sensor_from_base) from robot poses and target-centre
// measurements. Three input forms, one solve-and-output path (Finish):
//   DIR                          a dataset folder of images (pipeline/dataset_calibration.h)
//   --poses --observations       pixels in both cameras, with --rig or --preset
//   --poses --points             3-D points in the sensor frame
// Outputs: a summary (or --json), tool.json (--out), the HTML report (--report, pixel forms),
// and the exit code: 0 ok, 1 the --max-sigma-mm gate failed (outputs still written, marked
// failed), 2 bad input or a design that cannot determine the TCP.
// With --cell FILE: when FILE does not exist, a full calibration that also writes
// it (dataset/cell_file.h); when it exists, a re-calibration of the tool with the stored
// sensor_from_base held fixed (RecalibrateTcp: orientation poses suffice), refused (exit 2)
// when the residuals show that the sensor or the robot base has moved, and the tool in FILE
// updated on success.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <optional>
#include <string>

#include "cli_format.h"
#include "history_flags.h"
#include "rig_flags.h"
#include "subcommand.h"
#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/calib/recalibration.h"
#include "tcpcal/calib/tcp_calibration.h"
#include "tcpcal/calib/tcp_deviation.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/controller/tool_data.h"
#include "tcpcal/dataset/cell_file.h"
#include "tcpcal/dataset/history.h"
#include "tcpcal/dataset/measurement_file.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/pipeline/dataset_calibration.h"
#include "tcpcal/pipeline/image_dataset.h"
#include "tcpcal/report/dataset_report.h"
#include "tcpcal/robot/irb2400.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/input_error.h"
#include "tool_data_flags.h"
#include "tool_frame_output.h"

namespace tcpcal::cli {
namespace {

namespace fs = std::filesystem;

struct CalibrateOptionsCli {
  std::string preset, rig_path, extrinsics_path;
  std::string dataset_dir;              // positional: a dataset folder of images (docs/formats.md)
  std::string poses_path, pose_format;  // empty: abb, or dataset.json's for a folder
  std::string robot;                    // for --pose-format joints: irb2400
  std::string marker;                   // disk | sphere, overrides dataset.json
  double marker_diameter_mm = 0.0;      // 0: dataset.json's
  bool no_bias_correction = false;
  std::string observations_path, points_path;
  std::string method = "ml";
  bool compare = false;
  double sigma_px = NoiseModel{}.sigma_px;
  double point_sigma_mm = NoiseModel{}.point_sigma_mm;
  double robot_sigma_mm = 0.02;
  double robot_sigma_deg = 0.002;
  double max_sigma_mm = 0.0;  // 0: no quality gate
  std::string out_path, report_path;
  ToolDataFlags tool;
  bool json = false;
  std::string cell_path;         // --cell: written when missing, re-calibrated against when present
  std::string tool_name;         // empty: the cell file's tool, or "tool" for a new cell
  std::string history_path;      // --history; default beside the cell file
  std::optional<CellFile> cell;  // read from cell_path when it exists
  // The user's tool-frame convention (tool_frame_output.h); empty: the cell file's, else the
  // declared frame.
  std::string tool_z_from, tool_x_toward;
};

// A re-calibration is refused when the residuals' chi2 per degree of freedom, over every pose
// of a solve without outlier rejection (so that rejection cannot hide a moved cell), exceeds
// this. A right noise model gives chi2/dof ~ 1 (for 3-4 poses, > 3 with probability < 1 %);
// real detectors' covariances are often optimistic by a factor of 2-3 in variance, and 10
// leaves room for that. Measured on simulated paper-2015 datasets of 4 tilts (25 deg) against a
// 12-pose cell, with the sensor moved relative to the base along the tool axis: 0.17 mm gives
// 3.7 (accepted; the TCP absorbs part of such a shift and came out 0.06 mm off), 0.47 mm gives
// 26.7 and 0.97 mm 116 (refused); an unmoved sensor 0.7-1.4.
constexpr double kMovedCellChi2PerDof = 10.0;

// What the solvers gave, however the measurements were obtained.
struct CalibrationRun {
  std::optional<StereoRig> rig;              // pixel forms
  std::vector<PixelSample> pixels;           // --observations
  std::vector<std::string> notes;            // skipped poses etc., printed as warnings
  std::vector<MethodResult> results;         // the chosen method first
  std::optional<DatasetCalibration> images;  // DIR form
  std::string source;                        // the folder or the measurement file
  std::vector<std::pair<std::string, std::string>> skipped;  // id, reason
  // Re-calibration only: the same solve without outlier rejection, whose residuals test
  // whether the cell has moved (RefuseMovedCell).
  std::optional<StatusOr<TcpEstimate>> cell_consistency;
  // Re-calibration only: the measurements as points, for the cell-TCP cross covariance that
  // cell.json keeps (RecalibrationCellTcpCovariance).
  std::vector<PointSample> recalibration_points;
};

// An output file's folder must exist before minutes of detection are spent.
void CheckWritable(const std::string& flag, const std::string& path) {
  if (path.empty()) return;
  const fs::path parent = fs::absolute(path).parent_path();
  if (!fs::is_directory(parent))
    throw InputError(flag + ": " + path + ": folder " + parent.string() + " does not exist");
  if (fs::is_directory(path)) throw InputError(flag + ": " + path + " is a folder, not a file");
}

const SerialChain* RobotByName(const std::string& name) {
  if (name.empty()) return nullptr;
  if (name != "irb2400") throw InputError("--robot: expected irb2400, got '" + name + "'");
  static const SerialChain robot = Irb2400();
  return &robot;
}

// The chosen method first; with --compare the other two follow.
std::vector<TcpMethod> Methods(const CalibrateOptionsCli& cli) {
  const std::optional<TcpMethod> method = ParseTcpMethod(cli.method);
  if (!method) throw InputError("--method: expected ml, linear or paper, got '" + cli.method + "'");
  std::vector<TcpMethod> methods = {*method};
  if (cli.compare) {
    for (TcpMethod m : {TcpMethod::kMaximumLikelihood, TcpMethod::kPaper, TcpMethod::kLinear})
      if (m != *method) methods.push_back(m);
  }
  return methods;
}

NoiseModel Noise(const CalibrateOptionsCli& cli) {
  NoiseModel noise;
  noise.sigma_px = cli.sigma_px;
  noise.point_sigma_mm = cli.point_sigma_mm;
  noise.robot_sigma_mm = cli.robot_sigma_mm;
  noise.robot_sigma_deg = cli.robot_sigma_deg;
  return noise;
}

// ---- the three input forms --------------------------------------------------------------

// The rig of a re-calibration must be the one the cell's sensor_from_base was solved with.
void NoteRigChange(const StereoRig& rig, const CellFile& cell, std::vector<std::string>* notes) {
  if (!cell.rig) return;
  const bool same = rig.left.GetParams() == cell.rig->left.GetParams() &&
                    rig.right.GetParams() == cell.rig->right.GetParams() &&
                    (rig.right_from_left.translation - cell.rig->right_from_left.translation)
                            .cwiseAbs()
                            .maxCoeff() < 1e-9;
  if (!same)
    notes->push_back("the stereo rig differs from the one stored in the cell file (" +
                     cell.rig->name +
                     "): if the sensor was re-calibrated, its frame may have "
                     "moved; run a full calibration with a new cell file");
}

MaximumLikelihoodOptions NoRejection() {
  MaximumLikelihoodOptions options;
  options.reject_outliers = false;
  return options;
}

// Pixel samples as points for RecalibrationCellTcpCovariance (the same to first order); none
// when a sample does not triangulate (the cross covariance is then left at zero: conservative).
std::vector<PointSample> AsPoints(const StereoRig& rig, const std::vector<PixelSample>& pixels,
                                  const NoiseModel& noise) {
  StatusOr<std::vector<PointSample>> points = TriangulatePixelSamples(rig, pixels, noise);
  return points.ok() ? std::move(points).value() : std::vector<PointSample>{};
}

StatusOr<DatasetCalibration> RecalibrateDataset(const std::string& dir,
                                                const DatasetCalibrationOptions& options,
                                                const CellFile& cell, CalibrationRun* run) {
  DatasetCalibration out;
  out.dataset = LoadImageDataset(dir, options.dataset);
  NoteRigChange(out.dataset.rig, cell, &out.dataset.notes);
  const std::vector<PixelSample> samples = out.dataset.Samples();
  out.results.push_back({TcpMethod::kMaximumLikelihood,
                         RecalibrateTcp(out.dataset.rig, samples, cell.Known(), options.noise)});
  ToolFrameOptions frame = options.tool_frame;
  frame.known_sensor_from_base = cell.sensor_from_base;
  frame.known_sensor_from_base_covariance = cell.sensor_from_base_covariance;
  AdoptToolFrame(SolveToolFrame(out.dataset, options.noise, frame), &out);
  run->cell_consistency =
      RecalibrateTcp(out.dataset.rig, samples, cell.Known(), options.noise, NoRejection());
  run->recalibration_points = AsPoints(out.dataset.rig, samples, options.noise);
  const Status& first = out.results.front().estimate.status();
  if (!first.ok()) {
    std::string message = "re-calibration: " + first.message() + " (" +
                          std::to_string(samples.size()) + " of " +
                          std::to_string(out.dataset.poses.size()) + " poses usable";
    for (const std::string& skip : out.dataset.SkippedPoses()) message += "; skipped " + skip;
    return Status(first.code(), message + ")");
  }
  return out;
}

// The convention flags name targets: check them against dataset.json before any detection.
void CheckConventionTargets(const CalibrateOptionsCli& cli) {
  if (cli.tool_z_from.empty() && cli.tool_x_toward.empty()) return;
  const std::vector<ToolTarget> targets = DeclaredTargets(cli.dataset_dir);
  if (targets.size() < 2)
    throw InputError(
        "--tool-z-from/--tool-x-toward: need a tool frame, i.e. a dataset folder whose "
        "dataset.json declares two or more targets (" +
        cli.dataset_dir + " declares one)");
  const StatusOr<Eigen::Matrix3d> frame =
      ToolFromUserFrame(targets, cli.tool_z_from, cli.tool_x_toward);
  if (!frame.ok()) throw InputError(frame.status().message());
}

CalibrationRun RunOnDataset(const CalibrateOptionsCli& cli) {
  CheckConventionTargets(cli);
  DatasetCalibrationOptions options;
  if (!cli.pose_format.empty()) options.dataset.pose_format = cli.pose_format;
  if (!cli.marker.empty()) {
    if (cli.marker != "disk" && cli.marker != "sphere")
      throw InputError("--marker: expected disk or sphere, got '" + cli.marker + "'");
    options.dataset.marker_type = cli.marker == "disk" ? TargetType::kDisk : TargetType::kSphere;
  }
  if (cli.marker_diameter_mm != 0.0) {
    CheckPositive("--marker-diameter-mm", cli.marker_diameter_mm, false);
    options.dataset.marker_diameter_mm = cli.marker_diameter_mm;
  }
  options.dataset.measurement.correct_bias = !cli.no_bias_correction;
  options.dataset.robot = RobotByName(cli.robot);
  if (isatty(STDERR_FILENO)) {
    options.dataset.progress = [](int done, int total) {
      constexpr int kWidth = 30;
      const int filled = total > 0 ? done * kWidth / total : kWidth;
      std::fprintf(stderr, "\rdetecting targets [%s%s] %d/%d poses",
                   std::string(filled, '#').c_str(), std::string(kWidth - filled, '.').c_str(),
                   done, total);
      if (done == total) std::fprintf(stderr, "\n");
    };
  }
  options.methods = Methods(cli);
  options.noise = Noise(cli);
  CalibrationRun run;
  StatusOr<DatasetCalibration> calibration =
      cli.cell ? RecalibrateDataset(cli.dataset_dir, options, *cli.cell, &run)
               : CalibrateDataset(cli.dataset_dir, options);
  run.source = cli.dataset_dir;
  if (!calibration.ok()) {
    run.results.push_back({options.methods.front(), calibration.status()});
    return run;
  }
  run.rig = calibration->dataset.rig;
  run.results = calibration->results;
  for (const std::string& n : calibration->dataset.notes) run.notes.push_back(n);
  for (const DatasetPose& p : calibration->dataset.poses) {
    if (!p.used()) {
      run.skipped.emplace_back(p.pose.id, p.skip_reason);
      run.notes.push_back("skipped " + p.pose.id + ": " + p.skip_reason);
    }
  }
  run.images = std::move(*calibration);
  return run;
}

CalibrationRun RunOnFiles(const CalibrateOptionsCli& cli) {
  if (cli.poses_path.empty())
    throw InputError(
        "calibrate: give a dataset folder DIR, or --poses FILE with --observations FILE (and "
        "--rig FILE or --preset NAME) or with --points FILE");
  const bool have_obs = !cli.observations_path.empty();
  const bool have_points = !cli.points_path.empty();
  if (have_obs == have_points)
    throw InputError(
        "calibrate: give exactly one of --observations FILE (pixels, needs --rig or "
        "--preset) and --points FILE (3-D points in the sensor frame)");
  if (have_points && !cli.report_path.empty())
    throw InputError(
        "--report: the report shows pixel residuals and needs images or --observations, not "
        "--points");
  const PoseFileFormat format =
      ParsePoseFileFormat(cli.pose_format.empty() ? "abb" : cli.pose_format, "--pose-format");
  PoseFileOptions pose_options;
  pose_options.robot = RobotByName(cli.robot);
  const std::vector<RobotPose> poses = ReadPoseFile(cli.poses_path, format, pose_options);
  CalibrationRun run;
  std::vector<std::string> skipped;
  std::vector<PointSample> points;
  if (have_obs) {
    const bool cell_rig = cli.cell && cli.cell->rig;
    if (cli.preset.empty() && cli.rig_path.empty() && !cell_rig)
      throw InputError(
          "calibrate: --observations needs the stereo rig: --rig FILE or --preset NAME");
    if (cli.preset.empty() && cli.rig_path.empty()) {
      run.rig = *cli.cell->rig;
    } else {
      run.rig = SelectStereoRig(cli.preset, cli.rig_path, cli.extrinsics_path);
      if (cli.cell) NoteRigChange(*run.rig, *cli.cell, &run.notes);
    }
    run.pixels = JoinByPoseId(poses, ReadObservationsCsv(cli.observations_path),
                              cli.observations_path, &skipped);
    run.source = cli.observations_path;
  } else {
    points = JoinByPoseId(poses, ReadPointsCsv(cli.points_path), cli.points_path, &skipped);
    run.source = cli.points_path;
  }
  for (const std::string& id : skipped) {
    run.skipped.emplace_back(id, "no measurement");
    run.notes.push_back("pose " + id + " has no measurement and was skipped");
  }
  TcpCalibrationOptions options;
  options.noise = Noise(cli);
  if (cli.cell) {
    for (const MaximumLikelihoodOptions& ml : {MaximumLikelihoodOptions(), NoRejection()}) {
      StatusOr<TcpEstimate> e =
          have_obs ? RecalibrateTcp(*run.rig, run.pixels, cli.cell->Known(), options.noise, ml)
                   : RecalibrateTcp(points, cli.cell->Known(), options.noise, ml);
      if (ml.reject_outliers) {
        run.results.push_back({TcpMethod::kMaximumLikelihood, std::move(e)});
      } else {
        run.cell_consistency = std::move(e);
      }
    }
    run.recalibration_points = have_obs ? AsPoints(*run.rig, run.pixels, options.noise) : points;
    return run;
  }
  for (TcpMethod method : Methods(cli)) {
    options.method = method;
    run.results.push_back({method, have_obs ? CalibrateTcp(*run.rig, run.pixels, options)
                                            : CalibrateTcp(points, options)});
  }
  return run;
}

// ---- outputs ----------------------------------------------------------------------------

nlohmann::ordered_json EstimateJson(const TcpEstimate& e) {
  const Eigen::Quaterniond q = CanonicalQuaternion(e.sensor_from_base.rotation);
  const Eigen::Vector3d& t = e.sensor_from_base.translation;
  nlohmann::ordered_json j;
  j["method"] = TcpMethodName(e.method);
  j["tcp_mm"] = {e.tcp_in_flange.x(), e.tcp_in_flange.y(), e.tcp_in_flange.z()};
  j["tcp_sigma_mm"] = {e.tcp_sigma_mm.x(), e.tcp_sigma_mm.y(), e.tcp_sigma_mm.z()};
  j["tcp_95_radius_mm"] = e.tcp_95_radius_mm;
  j["sensor_from_base"] = {{"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}},
                           {"translation_mm", {t.x(), t.y(), t.z()}}};
  j[e.residual_unit == "px" ? "rms_px" : "rms_mm"] = e.rms;
  j["poses_used"] = e.poses_used.size();
  j["rejected_poses"] = e.rejected_poses;
  return j;
}

std::string UtcNow() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// The quality gate: every per-axis TCP sigma within the limit.
std::optional<QualityGateResult> Gate(const CalibrateOptionsCli& cli, const TcpEstimate& e) {
  if (cli.max_sigma_mm <= 0.0) return std::nullopt;
  int axis = 0;
  const double largest = e.tcp_sigma_mm.maxCoeff(&axis);
  QualityGateResult gate;
  gate.passed = largest <= cli.max_sigma_mm;
  gate.criterion = "max TCP sigma <= " + Fixed(cli.max_sigma_mm, 4) + " mm";
  gate.detail = "largest sigma " + Fixed(largest, 4) + " mm (" + std::string(1, "xyz"[axis]) + ")";
  return gate;
}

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
  if (run.results.size() > 1) {
    nlohmann::ordered_json compare = nlohmann::ordered_json::array();
    for (const MethodResult& r : run.results) {
      if (r.estimate.ok()) {
        compare.push_back(EstimateJson(*r.estimate));
      } else {
        compare.push_back(
            {{"method", TcpMethodName(r.method)}, {"error", r.estimate.status().message()}});
      }
    }
    j["compare"] = compare;
  }
  j["input"] = run.source;
  j["created_utc"] = UtcNow();
  j["tcpcal_version"] = TCPCAL_VERSION;
  return j;
}

void PrintSummary(const CalibrationRun& run, const TcpEstimate& e,
                  const std::vector<std::string>& warnings,
                  const std::optional<QualityGateResult>& gate, const ToolData& tool_data,
                  const std::optional<ToolFrameView>& frame) {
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
                  Vec(m.tcp_sigma_mm, 4).c_str(), Fixed(m.tcp_95_radius_mm, 4).c_str(),
                  Fixed(m.rms, 4).c_str(), m.residual_unit.c_str(), m.poses_used.size());
    }
    std::cout << "\nresult (" << TcpMethodName(e.method) << "):\n";
  } else {
    std::cout << "method " << TcpMethodName(e.method) << "\n";
  }
  std::cout << "tcp_mm (flange frame):      " << Vec(e.tcp_in_flange, 4) << "\n"
            << "tcp_sigma_mm:               " << Vec(e.tcp_sigma_mm, 4) << "\n"
            << "tcp_95_radius_mm:           " << Fixed(e.tcp_95_radius_mm, 4)
            << "  (sphere holding 95 % of the 3-D error)\n"
            << "sensor_from_base q_wxyz:    [" << Fixed(q.w(), 6) << ", " << Fixed(q.x(), 6) << ", "
            << Fixed(q.y(), 6) << ", " << Fixed(q.z(), 6) << "]\n"
            << "sensor_from_base t_mm:      " << Vec(t, 3) << "\n"
            << "rms_" << e.residual_unit << ":                     " << Fixed(e.rms, 4) << " over "
            << e.poses_used.size() << " poses\n";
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
  for (const std::string& w : warnings) std::cout << "warning: " << w << "\n";
  std::cout << "\ntool data:\n" << ToolDataText(tool_data);
  if (gate) {
    std::cout << "\nquality gate " << (gate->passed ? "PASSED" : "FAILED") << ": "
              << gate->criterion << "; " << gate->detail << "\n";
  }
}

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
  report.timestamps = {{"calibrated", UtcNow()}};
  report.settings = {{"--method", cli.method + (cli.compare ? " (--compare)" : "")},
                     {"noise", "sigma_px " + Fixed(cli.sigma_px, 3) + " (detector covariance " +
                                   "where available), robot " + Fixed(cli.robot_sigma_mm, 3) +
                                   " mm / " + Fixed(cli.robot_sigma_deg, 4) + " deg"}};
  if (run.images) {
    report.settings.push_back({"centres", cli.no_bias_correction
                                              ? "raw ellipse centres (--no-bias-correction)"
                                              : "perspective-bias corrected"});
  }
  if (cli.max_sigma_mm > 0.0) {
    report.settings.push_back({"--max-sigma-mm", Fixed(cli.max_sigma_mm, 4)});
  }
  for (const std::string& path : {cli.poses_path, cli.observations_path, cli.rig_path}) {
    if (path.empty() || !fs::exists(path)) continue;
    report.inputs.push_back({path, std::to_string(fs::file_size(path)) + " bytes"});
  }
  return report;
}

// The tool frame as the outputs show it, when several targets gave one; the convention flags,
// or the cell file's, applied. InputError for convention flags without a tool frame.
std::optional<ToolFrameView> FrameView(const CalibrationRun& run, const CalibrateOptionsCli& cli) {
  std::string z_from = cli.tool_z_from, x_toward = cli.tool_x_toward;
  if (z_from.empty() && x_toward.empty() && cli.cell) {
    z_from = cli.cell->tool.z_from;
    x_toward = cli.cell->tool.x_toward;
  }
  const bool have = run.images && run.images->tool_frame && run.images->tool_frame->ok();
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

nlohmann::ordered_json DiskAxisJson(const NormalAxisEstimate& a) {
  return {{"axis_in_flange", {a.axis_in_flange.x(), a.axis_in_flange.y(), a.axis_in_flange.z()}},
          {"sigma_deg", a.sigma_deg},
          {"angle_to_flange_z_deg", a.angle_to_flange_z_deg},
          {"scatter_rms_deg", a.scatter_rms_deg},
          {"poses", a.poses},
          {"note", "the disk's normal: the tool axis only if the disk is mounted square to it"}};
}

// Solves, prints and writes; the exit code.
int Finish(const CalibrationRun& run, const CalibrateOptionsCli& cli) {
  const MethodResult& first = run.results.front();
  if (!first.estimate.ok()) {
    const StatusCode code = first.estimate.status().code();
    const bool refused = code == StatusCode::kDegenerate || code == StatusCode::kInvalidArgument;
    std::cerr << "tcpcal: calibration " << (refused ? "refused" : "failed") << ": "
              << first.estimate.status().ToString() << "\n";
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
  const std::optional<ToolFrameView> frame = FrameView(run, cli);
  const Rigid3 flange_from_tool =
      frame ? frame->user.flange_from_tool : Rigid3::Translation(e.tcp_in_flange);
  const ToolData tool_data = FormatToolData(flange_from_tool, ToToolDataOptions(cli.tool));
  // Before ResultJson: a failed disk axis is one of the warnings tool.json lists.
  const std::optional<NormalAxisEstimate> disk_axis = DiskAxis(run, &warnings);
  nlohmann::ordered_json j = ResultJson(run, e, warnings, gate, tool_data);
  if (disk_axis) j["disk_axis"] = DiskAxisJson(*disk_axis);
  if (frame) {
    j["tool_frame"] = ToolFrameJson(*frame);
    j["flange_from_tool"]["rotation_wxyz"] = j["tool_frame"]["flange_from_tool"]["rotation_wxyz"];
  }
  if (cli.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    PrintSummary(run, e, warnings, gate, tool_data, frame);
    if (disk_axis) {
      std::cout << "\ndisk normal as the tool axis (valid if the disk is square to the tool):\n"
                << "  axis in the flange:  " << Vec(disk_axis->axis_in_flange, 6) << " +- "
                << Fixed(disk_axis->sigma_deg, 4) << " deg, "
                << Fixed(disk_axis->angle_to_flange_z_deg, 4) << " deg from flange z ("
                << disk_axis->poses << " poses, scatter " << Fixed(disk_axis->scatter_rms_deg, 4)
                << " deg RMS)\n";
    }
  }
  if (!cli.out_path.empty()) {
    WriteFileAtomically(cli.out_path, j.dump(2) + "\n");
    if (!cli.json) std::cout << "wrote " << cli.out_path << "\n";
  }
  if (!cli.report_path.empty()) {
    CalibrationReport report = BuildReport(run, cli, warnings, gate, tool_data);
    if (frame) report.tool_frame = ToolFrameRows(*frame);
    if (disk_axis) {
      report.tool_frame.push_back(
          {"disk normal as the tool axis (valid if the disk is square to the tool)",
           Vec(disk_axis->axis_in_flange, 6) + " +- " + Fixed(disk_axis->sigma_deg, 4) + " deg, " +
               Fixed(disk_axis->angle_to_flange_z_deg, 4) + " deg from flange z"});
    }
    WriteCalibrationReport(cli.report_path, report);
    if (!cli.json) std::cout << "wrote " << cli.report_path << "\n";
  }
  if (gate && !gate->passed) {
    std::cerr << "tcpcal: quality gate failed: " << gate->criterion << "; " << gate->detail
              << " (results written, marked failed)\n";
    return 1;
  }
  return 0;
}

// The residuals of a re-calibration with the cell held fixed: far beyond their noise when the
// sensor or the base has moved (kMovedCellChi2PerDof). Exit 2 with the reason, or 0.
int RefuseMovedCell(const CalibrationRun& run, const CalibrateOptionsCli& cli) {
  const std::string fix =
      "Run a full calibration (translations and orientations) with a new cell file: move " +
      cli.cell_path + " aside and run calibrate --cell again";
  if (!run.cell_consistency->ok()) {
    std::cerr << "tcpcal: re-calibration refused: with the sensor and base of " << cli.cell_path
              << " (" << cli.cell->created_utc << ") the poses admit no TCP ("
              << run.cell_consistency->status().message()
              << "): the sensor or the robot base has probably moved. " << fix << "\n";
    return 2;
  }
  const TcpEstimate& e = **run.cell_consistency;
  const int dim = e.residual_unit == "px" ? 4 : 3;
  double chi2 = 0.0;
  for (const PoseResidual& r : e.residuals) chi2 += r.chi2;
  const int dof = dim * static_cast<int>(e.residuals.size()) - 3;
  if (dof <= 0) return 0;
  const double per_dof = chi2 / dof;
  if (per_dof <= kMovedCellChi2PerDof) {
    if (!cli.json)
      std::cout << "cell unchanged: residual chi2/dof " << Fixed(per_dof, 2) << " (limit "
                << Fixed(kMovedCellChi2PerDof, 0) << ")\n";
    return 0;
  }
  std::cerr << "tcpcal: re-calibration refused: the residuals are " << Fixed(std::sqrt(per_dof), 1)
            << " times their expected size (chi2/dof = " << Fixed(per_dof, 1) << " over "
            << e.residuals.size() << " poses, limit " << Fixed(kMovedCellChi2PerDof, 0)
            << "): the sensor or the robot base has moved since " << cli.cell_path << " was made ("
            << cli.cell->created_utc << "). " << fix << "\n";
  return 2;
}

// Writes a new cell file after a full calibration, or the re-calibrated tool into the old one.
void UpdateCellFile(const CalibrationRun& run, const CalibrateOptionsCli& cli) {
  const TcpEstimate& e = *run.results.front().estimate;
  const bool have_frame = run.images && run.images->tool_frame && run.images->tool_frame->ok();
  if (!cli.cell) {
    CellFile cell = MakeCellFile(e, run.rig, cli.tool_name, run.source, UtcNow());
    if (have_frame) {
      SetToolFrame(**run.images->tool_frame, &cell.tool);
      cell.tool.z_from = cli.tool_z_from;
      cell.tool.x_toward = cli.tool_x_toward;
    }
    WriteCellFile(cell, cli.cell_path);
    if (!cli.json) std::cout << "wrote " << cli.cell_path << " (cell and tool)\n";
    return;
  }
  CellFile cell = *cli.cell;
  cell.tool.name = cli.tool_name;
  cell.tool.flange_from_tool = Rigid3::Translation(e.tcp_in_flange);
  cell.tool.tcp_covariance_mm2 = e.tcp_covariance_mm2;
  // The cross covariance over the poses the re-calibration used, so that a later check counts
  // the cell's uncertainty once.
  std::vector<PointSample> used;
  for (const PointSample& p : run.recalibration_points) {
    if (std::find(e.poses_used.begin(), e.poses_used.end(), p.id) != e.poses_used.end())
      used.push_back(p);
  }
  cell.tool.cell_tcp_covariance.setZero();
  if (!used.empty()) {
    cell.tool.cell_tcp_covariance = RecalibrationCellTcpCovariance(
        used, cell.sensor_from_base, e.tcp_in_flange, cell.sensor_from_base_covariance, Noise(cli));
  }
  if (have_frame) {
    SetToolFrame(**run.images->tool_frame, &cell.tool);
    if (!cli.tool_z_from.empty() || !cli.tool_x_toward.empty()) {
      cell.tool.z_from = cli.tool_z_from;
      cell.tool.x_toward = cli.tool_x_toward;
    }
  } else if (cell.tool.frame != "position") {
    // The stored orientation belongs to the tool before this re-calibration: drop it rather
    // than keep a stale one beside a new TCP.
    cell.tool.frame = "position";
    cell.tool.flange_from_tool.rotation = Eigen::Quaterniond::Identity();
    cell.tool.flange_from_tool_covariance.setZero();
    if (!cli.json)
      std::cout << "note: this re-calibration has no tool frame (one target): the orientation "
                   "stored in "
                << cli.cell_path << " is dropped\n";
  }
  cell.tool.method = "recalibration";
  cell.tool.calibrated_utc = UtcNow();
  cell.tool.input = run.source;
  WriteCellFile(cell, cli.cell_path);
  if (!cli.json) std::cout << "updated the tool in " << cli.cell_path << "\n";
}

// One history record per run (history.h): a full calibration, or a re-calibration with its
// deviation from the tool stored before. A refused re-calibration records the fit without
// rejection that showed the moved cell.
void AppendHistory(const CalibrationRun& run, const CalibrateOptionsCli& cli,
                   const std::string& status) {
  const std::string path = HistoryPath(cli.history_path, cli.cell_path);
  if (path.empty()) return;
  const StatusOr<TcpEstimate>& result =
      status == "refused" ? *run.cell_consistency : run.results.front().estimate;
  if (!result.ok()) return;
  const TcpEstimate& e = *result;
  HistoryRecord r;
  r.time_utc = UtcTimestamp();
  r.command = cli.cell ? "recalibrate" : "calibrate";
  r.tool = cli.tool_name;
  r.method = cli.cell ? "recalibration" : TcpMethodName(e.method);
  r.tcp_mm = e.tcp_in_flange;
  r.tcp_sigma_mm = e.tcp_sigma_mm;
  if (cli.cell) r.deviation_mm = e.tcp_in_flange - cli.cell->tool.flange_from_tool.translation;
  r.status = status;
  r.input = fs::absolute(run.source).string();
  r.input_digest = InputDigest(!cli.dataset_dir.empty()
                                   ? DatasetDigestFiles(cli.dataset_dir)
                                   : std::vector<fs::path>{cli.poses_path, cli.observations_path,
                                                           cli.points_path, cli.rig_path});
  const HistoryRecord written = HistoryDb(path).Append(r);
  if (!cli.json) std::cout << "history: record " << written.id << " in " << path << "\n";
}

int RunCalibrate(const CalibrateOptionsCli& cli) {
  CheckPositive("--sigma-px", cli.sigma_px, false);
  CheckPositive("--point-sigma-mm", cli.point_sigma_mm, false);
  CheckPositive("--robot-sigma-mm", cli.robot_sigma_mm, true);
  CheckPositive("--robot-sigma-deg", cli.robot_sigma_deg, true);
  CheckPositive("--max-sigma-mm", cli.max_sigma_mm, true);
  CheckWritable("--out", cli.out_path);
  CheckWritable("--report", cli.report_path);
  // Tool-data flags are checked before the solve too: a typo must not cost a calibration run.
  FormatToolData(Rigid3(), ToToolDataOptions(cli.tool));
  CheckWritable("--history", HistoryPath(cli.history_path, cli.cell_path));
  CalibrateOptionsCli with_cell = cli;
  if (!cli.cell_path.empty()) {
    CheckWritable("--cell", cli.cell_path);
    if (fs::exists(cli.cell_path)) {
      with_cell.cell = ReadCellFile(cli.cell_path);
      if (cli.method != "ml" || cli.compare)
        throw InputError(
            "--method/--compare: a re-calibration against a cell file is ml with the cell held "
            "fixed; move " +
            cli.cell_path + " aside for a full calibration");
    }
  }
  if (with_cell.tool_name.empty())
    with_cell.tool_name = with_cell.cell ? with_cell.cell->tool.name : "tool";
  CalibrationRun run;
  if (!cli.dataset_dir.empty()) {
    if (!cli.poses_path.empty() || !cli.observations_path.empty() || !cli.points_path.empty())
      throw InputError(
          "calibrate: give either a dataset folder DIR or --poses with --observations/--points, "
          "not both");
    run = RunOnDataset(with_cell);
  } else {
    if (!cli.marker.empty() || cli.marker_diameter_mm != 0.0 || cli.no_bias_correction)
      throw InputError(
          "--marker/--marker-diameter-mm/--no-bias-correction: apply to a dataset folder of "
          "images only (--observations are centres already)");
    run = RunOnFiles(with_cell);
  }
  if (with_cell.cell && run.cell_consistency) {
    const int refused = RefuseMovedCell(run, with_cell);
    if (refused != 0) {
      AppendHistory(run, with_cell, "refused");
      return refused;
    }
  }
  const int code = Finish(run, with_cell);
  if (!cli.cell_path.empty() && code == 0) UpdateCellFile(run, with_cell);
  if (code <= 1) AppendHistory(run, with_cell, code == 0 ? "ok" : "failed");
  return code;
}

void RegisterCalibrate(CLI::App& app, RunFn& run) {
  auto o = std::make_shared<CalibrateOptionsCli>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Calibrate the TCP (and sensor_from_base) from a dataset folder of images, or from robot "
      "poses and target-centre measurements (pixels or 3-D points)");
  cmd->add_option("dir", o->dataset_dir,
                  "dataset folder of images: rig.yaml, poses.csv, left/<id>.png, right/<id>.png, "
                  "dataset.json (docs/formats.md)");
  auto* preset = cmd->add_option("--preset", o->preset, "built-in rig: paper-2015");
  auto* rig = cmd->add_option("--rig", o->rig_path, "OpenCV stereo YAML (M1 D1 M2 D2 R T)");
  preset->excludes(rig);
  cmd->add_option("--extrinsics", o->extrinsics_path, "extrinsics file (R T) of the two-file form")
      ->needs(rig);
  cmd->add_option("--poses", o->poses_path, "poses.csv: id,x_mm,y_mm,z_mm,q1,q2,q3,q4[,kind]");
  cmd->add_option("--pose-format", o->pose_format,
                  "pose file format (default abb, or dataset.json's): abb, kuka, fanuc, yaskawa, "
                  "ur, joints, abb-text, kuka-text, fanuc-text, yaskawa-text, ur-text");
  cmd->add_option("--robot", o->robot,
                  "robot model for --pose-format joints (the controller's joint values): irb2400");
  cmd->add_option("--observations", o->observations_path,
                  "observations.csv: id,u_left,v_left,u_right,v_right (px)");
  cmd->add_option("--points", o->points_path,
                  "points.csv: id,x_mm,y_mm,z_mm in the sensor frame (instead of --observations)");
  cmd->add_option("--marker", o->marker, "target type for a dataset folder: disk or sphere");
  cmd->add_option("--marker-diameter-mm", o->marker_diameter_mm,
                  "target diameter for a dataset folder, mm (default: dataset.json's)");
  cmd->add_flag("--no-bias-correction", o->no_bias_correction,
                "use the raw ellipse centres (for comparison; biased at tilted poses)");
  cmd->add_option("--method", o->method, "ml (maximum likelihood), linear or paper")
      ->check(CLI::IsMember({"ml", "linear", "paper"}))
      ->capture_default_str();
  cmd->add_flag("--compare", o->compare,
                "also run the other two methods and show them side by side (the result stays "
                "--method's)");
  cmd->add_option("--sigma-px", o->sigma_px,
                  "target-centre noise, 1 sigma per coordinate, px (images: the detector's own "
                  "covariance is used)")
      ->capture_default_str();
  cmd->add_option("--point-sigma-mm", o->point_sigma_mm,
                  "3-D point noise for --points, 1 sigma per axis, mm")
      ->capture_default_str();
  cmd->add_option("--robot-sigma-mm", o->robot_sigma_mm,
                  "robot pose noise, 1 sigma per base axis, mm")
      ->capture_default_str();
  cmd->add_option("--robot-sigma-deg", o->robot_sigma_deg,
                  "robot orientation noise, 1 sigma per base axis, deg")
      ->capture_default_str();
  cmd->add_option("--max-sigma-mm", o->max_sigma_mm,
                  "quality gate: exit 1 (results written, marked failed) when any TCP sigma "
                  "exceeds this, mm");
  cmd->add_option("--out", o->out_path, "write tool.json: the result, tool data and status");
  cmd->add_option("--report", o->report_path, "write the HTML report (docs/report.md)");
  AddToolDataFlags(cmd, o->tool);
  cmd->add_option("--cell", o->cell_path,
                  "cell.json: written by a full calibration when missing; when present, "
                  "re-calibrate the tool with its sensor_from_base fixed (orientation poses "
                  "suffice), refused when the sensor or base has moved (docs/formats.md)");
  cmd->add_option("--tool-z-from", o->tool_z_from,
                  "tool frame convention: tool +z points from this target to the TCP (several "
                  "targets; default: as dataset.json declares them, or the cell file's)");
  cmd->add_option("--tool-x-toward", o->tool_x_toward,
                  "tool frame convention: tool +x points from the TCP toward this target, made "
                  "perpendicular to z");
  cmd->add_option("--tool-name", o->tool_name,
                  "the tool's name in cell.json and the history (default: the cell file's, or "
                  "\"tool\")");
  cmd->add_option("--history", o->history_path,
                  "append a record to this SQLite history (default with --cell: "
                  "tcpcal-history.sqlite beside the cell file)");
  cmd->add_flag("--json", o->json, "print JSON (keys in docs/cli.md)");
  cmd->callback([o, &run] { run = [o] { return RunCalibrate(*o); }; });
}

}  // namespace

TCPCAL_SUBCOMMAND("calibrate", RegisterCalibrate);

}  // namespace tcpcal::cli
