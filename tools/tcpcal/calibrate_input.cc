#include "calibrate_input.h"

#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "cli_format.h"
#include "rig_flags.h"
#include "tcpcal/dataset/measurement_file.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/pipeline/calibration_methods.h"
#include "tcpcal/robot/irb2400.h"
#include "tcpcal/util/input_error.h"
#include "tool_frame_output.h"

namespace tcpcal::cli {
namespace {

const SerialChain* RobotByName(const std::string& name) {
  if (name.empty()) return nullptr;
  if (name != "irb2400") throw InputError("--robot: expected irb2400, got '" + name + "'");
  static const SerialChain robot = Irb2400();
  return &robot;
}

std::vector<TcpMethod> Methods(const CalibrateOptionsCli& cli) {
  const std::optional<TcpMethod> method = ParseTcpMethod(cli.method);
  if (!method) throw InputError("--method: expected ml, linear or paper, got '" + cli.method + "'");
  return MethodList(*method, cli.compare);
}

// ---- the three input forms --------------------------------------------------------------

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
  if (!frame.ok()) throw InputError(ToolFrameFlagMessage(frame.status()));
}

void ShowProgress(int done, int total) {
  constexpr int kWidth = 30;
  const int filled = total > 0 ? done * kWidth / total : kWidth;
  std::fprintf(stderr, "\rdetecting targets [%s%s] %d/%d poses", std::string(filled, '#').c_str(),
               std::string(kWidth - filled, '.').c_str(), done, total);
  if (done == total) std::fprintf(stderr, "\n");
}

}  // namespace

NoiseModel Noise(const CalibrateOptionsCli& cli) {
  NoiseModel noise;
  noise.sigma_px = cli.sigma_px;
  noise.point_sigma_mm = cli.point_sigma_mm;
  noise.robot_sigma_mm = cli.robot_sigma_mm;
  noise.robot_sigma_deg = cli.robot_sigma_deg;
  return noise;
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
  if (isatty(STDERR_FILENO)) options.dataset.progress = ShowProgress;
  options.methods = Methods(cli);
  options.noise = Noise(cli);
  CalibrationRun run;
  run.source = cli.dataset_dir;
  StatusOr<DatasetCalibration> calibration = Status(StatusCode::kNotFound, "not run");
  if (cli.cell) {
    DatasetRecalibration r = RecalibrateDataset(cli.dataset_dir, options, *cli.cell);
    run.recalibration = std::move(r.recalibration);
    calibration = std::move(r.calibration);
  } else {
    options.Check();
    ImageDataset dataset = LoadImageDataset(cli.dataset_dir, options.dataset);
    // Kept for a failed solve, whose likely cause may be a misread pose file (Finish).
    run.rig = dataset.rig;
    run.pixels = dataset.Samples();
    run.pose_format = dataset.pose_format;
    calibration = CalibrateImageDataset(std::move(dataset), options);
  }
  if (!calibration.ok()) {
    run.results.push_back({options.methods.front(), calibration.status()});
    return run;
  }
  run.pixels.clear();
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
  run.pose_format = PoseFileFormatName(format);
  std::vector<std::string> skipped;
  std::vector<PointSample>& points = run.points;
  if (have_obs) {
    const bool cell_rig = cli.cell && cli.cell->rig;
    if (cli.preset.empty() && cli.rig_path.empty() && !cell_rig)
      throw InputError(
          "calibrate: --observations needs the stereo rig: --rig FILE or --preset NAME");
    if (cli.preset.empty() && cli.rig_path.empty()) {
      run.rig = *cli.cell->rig;
    } else {
      run.rig = SelectStereoRig(cli.preset, cli.rig_path, cli.extrinsics_path);
      if (cli.cell) {
        if (std::optional<std::string> note = RigChangeNote(*run.rig, *cli.cell))
          run.notes.push_back(*note);
      }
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
  if (cli.cell) {
    run.recalibration = have_obs ? RecalibrateSamples(*run.rig, run.pixels, *cli.cell, Noise(cli))
                                 : RecalibrateSamples(points, *cli.cell, Noise(cli));
    run.results.push_back({TcpMethod::kMaximumLikelihood, run.recalibration->estimate});
    return run;
  }
  run.results = have_obs ? CalibrateSamples(*run.rig, run.pixels, Methods(cli), Noise(cli))
                         : CalibrateSamples(points, Methods(cli), Noise(cli));
  return run;
}

}  // namespace tcpcal::cli
