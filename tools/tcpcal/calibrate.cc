// tcpcal calibrate: the TCP (and sensor_from_base) from robot poses and target-centre
// measurements, either pixels in both cameras (--observations, with --rig/--preset) or 3-D
// points in the sensor frame (--points). The solving and printing is one function,
// SolveAndPrint, so that the images form (a dataset folder, later) only has to build the samples.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "subcommand.h"
#include "tcpcal/calib/tcp_calibration.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/dataset/image_dataset.h"
#include "tcpcal/dataset/measurement_file.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal::cli {
namespace {

struct CalibrateOptionsCli {
  std::string preset, rig_path, extrinsics_path;
  std::string dataset_dir;              // positional: a dataset folder of images (docs/formats.md)
  std::string poses_path, pose_format;  // empty: abb, or dataset.json's for a folder
  std::string marker;                   // disk | sphere, overrides dataset.json
  double marker_diameter_mm = 0.0;      // 0: dataset.json's
  std::string observations_path, points_path;
  std::string method = "ml";
  double sigma_px = NoiseModel{}.sigma_px;
  double point_sigma_mm = NoiseModel{}.point_sigma_mm;
  double robot_sigma_mm = 0.02;
  double robot_sigma_deg = 0.002;
  bool json = false;
};

// What the solvers consume, however it was obtained (files now, images later).
struct CalibrationRequest {
  std::optional<StereoRig> rig;     // with pixels
  std::vector<PixelSample> pixels;  // either these...
  std::vector<PointSample> points;  // ...or these
  std::vector<std::string> notes;   // skipped poses etc., printed as warnings
};

std::string Fixed(double x, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, x);
  return buf;
}

void CheckPositive(const std::string& flag, double value, bool allow_zero) {
  if (!std::isfinite(value) || value < 0.0 || (!allow_zero && value == 0.0))
    throw InputError(flag + ": must be a " + (allow_zero ? "non-negative" : "positive") +
                     " number, got " + std::to_string(value));
}

int SolveAndPrint(const CalibrationRequest& request, const CalibrateOptionsCli& cli) {
  TcpCalibrationOptions options;
  const std::optional<TcpMethod> method = ParseTcpMethod(cli.method);
  if (!method) throw InputError("--method: expected ml, linear or paper, got '" + cli.method + "'");
  options.method = *method;
  options.noise.sigma_px = cli.sigma_px;
  options.noise.point_sigma_mm = cli.point_sigma_mm;
  options.noise.robot_sigma_mm = cli.robot_sigma_mm;
  options.noise.robot_sigma_deg = cli.robot_sigma_deg;
  const StatusOr<TcpEstimate> result = request.rig.has_value()
                                           ? CalibrateTcp(*request.rig, request.pixels, options)
                                           : CalibrateTcp(request.points, options);
  if (!result.ok()) {
    const bool refused = result.status().code() == StatusCode::kDegenerate ||
                         result.status().code() == StatusCode::kInvalidArgument;
    std::cerr << "tcpcal: calibration " << (refused ? "refused" : "failed") << ": "
              << result.status().ToString() << "\n";
    // A design that cannot determine the TCP is bad input (exit 2); anything else a failed run.
    return refused ? 2 : 1;
  }
  const TcpEstimate& e = *result;
  std::vector<std::string> warnings = request.notes;
  warnings.insert(warnings.end(), e.warnings.begin(), e.warnings.end());
  const Eigen::Quaterniond q = CanonicalQuaternion(e.sensor_from_base.rotation);
  const Eigen::Vector3d& t = e.sensor_from_base.translation;
  if (cli.json) {
    nlohmann::json j;
    j["method"] = TcpMethodName(e.method);
    j["tcp_mm"] = {e.tcp_in_flange.x(), e.tcp_in_flange.y(), e.tcp_in_flange.z()};
    j["tcp_sigma_mm"] = {e.tcp_sigma_mm.x(), e.tcp_sigma_mm.y(), e.tcp_sigma_mm.z()};
    j["tcp_95_radius_mm"] = e.tcp_95_radius_mm;
    j["sensor_from_base"] = {{"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}},
                             {"translation_mm", {t.x(), t.y(), t.z()}}};
    j[e.residual_unit == "px" ? "rms_px" : "rms_mm"] = e.rms;
    j["poses_used"] = e.poses_used.size();
    j["rejected_poses"] = e.rejected_poses;
    j["warnings"] = warnings;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  const Eigen::Vector3d& p = e.tcp_in_flange;
  std::cout << "method " << TcpMethodName(e.method) << "\n"
            << "tcp_mm (flange frame):      [" << Fixed(p.x(), 4) << ", " << Fixed(p.y(), 4) << ", "
            << Fixed(p.z(), 4) << "]\n"
            << "tcp_sigma_mm:               [" << Fixed(e.tcp_sigma_mm.x(), 4) << ", "
            << Fixed(e.tcp_sigma_mm.y(), 4) << ", " << Fixed(e.tcp_sigma_mm.z(), 4) << "]\n"
            << "tcp_95_radius_mm:           " << Fixed(e.tcp_95_radius_mm, 4)
            << "  (sphere holding 95 % of the 3-D error)\n"
            << "sensor_from_base q_wxyz:    [" << Fixed(q.w(), 6) << ", " << Fixed(q.x(), 6) << ", "
            << Fixed(q.y(), 6) << ", " << Fixed(q.z(), 6) << "]\n"
            << "sensor_from_base t_mm:      [" << Fixed(t.x(), 3) << ", " << Fixed(t.y(), 3) << ", "
            << Fixed(t.z(), 3) << "]\n"
            << "rms_" << e.residual_unit << ":                     " << Fixed(e.rms, 4) << " over "
            << e.poses_used.size() << " poses\n";
  if (!e.rejected_poses.empty()) {
    std::cout << "rejected poses:            ";
    for (const std::string& id : e.rejected_poses) std::cout << " " << id;
    std::cout << "\n";
  }
  for (const std::string& w : warnings) std::cout << "warning: " << w << "\n";
  return 0;
}

// The images form: detect and correct every target of the folder, then solve as from files.
CalibrationRequest RequestFromDataset(const CalibrateOptionsCli& cli) {
  ImageDatasetOptions options;
  if (!cli.pose_format.empty()) options.pose_format = cli.pose_format;
  if (!cli.marker.empty()) {
    if (cli.marker != "disk" && cli.marker != "sphere")
      throw InputError("--marker: expected disk or sphere, got '" + cli.marker + "'");
    options.marker_type = cli.marker == "disk" ? MarkerType::kDisk : MarkerType::kSphere;
  }
  if (cli.marker_diameter_mm != 0.0) {
    CheckPositive("--marker-diameter-mm", cli.marker_diameter_mm, false);
    options.marker_diameter_mm = cli.marker_diameter_mm;
  }
  if (isatty(STDERR_FILENO)) {
    options.progress = [](int done, int total) {
      std::fprintf(stderr, "\rdetecting targets: %d/%d poses", done, total);
      if (done == total) std::fprintf(stderr, "\n");
    };
  }
  const ImageDataset ds = LoadImageDataset(cli.dataset_dir, options);
  CalibrationRequest request;
  request.rig = ds.rig;
  request.pixels = ds.Samples();
  for (const std::string& n : ds.notes) request.notes.push_back(n);
  for (const std::string& s : ds.SkippedPoses()) request.notes.push_back("skipped " + s);
  return request;
}

int RunCalibrate(const CalibrateOptionsCli& cli) {
  CheckPositive("--sigma-px", cli.sigma_px, false);
  CheckPositive("--point-sigma-mm", cli.point_sigma_mm, false);
  CheckPositive("--robot-sigma-mm", cli.robot_sigma_mm, true);
  CheckPositive("--robot-sigma-deg", cli.robot_sigma_deg, true);
  if (!cli.dataset_dir.empty()) {
    if (!cli.poses_path.empty() || !cli.observations_path.empty() || !cli.points_path.empty())
      throw InputError(
          "calibrate: give either a dataset folder DIR or --poses with --observations/--points, "
          "not both");
    return SolveAndPrint(RequestFromDataset(cli), cli);
  }
  if (cli.poses_path.empty())
    throw InputError(
        "calibrate: --poses FILE is required (with --observations FILE and --rig "
        "FILE or --preset NAME, or with --points FILE)");
  const bool have_obs = !cli.observations_path.empty();
  const bool have_points = !cli.points_path.empty();
  if (have_obs == have_points)
    throw InputError(
        "calibrate: give exactly one of --observations FILE (pixels, needs --rig or "
        "--preset) and --points FILE (3-D points in the sensor frame)");
  const PoseFileFormat format =
      ParsePoseFileFormat(cli.pose_format.empty() ? "abb" : cli.pose_format, "--pose-format");
  const std::vector<RobotPose> poses = ReadPoseFile(cli.poses_path, format);
  CalibrationRequest request;
  std::vector<std::string> skipped;
  if (have_obs) {
    if (cli.preset.empty() && cli.rig_path.empty())
      throw InputError(
          "calibrate: --observations needs the stereo rig: --rig FILE or --preset NAME");
    request.rig = SelectStereoRig(cli.preset, cli.rig_path, cli.extrinsics_path);
    request.pixels = JoinByPoseId(poses, ReadObservationsCsv(cli.observations_path),
                                  cli.observations_path, &skipped);
  } else {
    request.points = JoinByPoseId(poses, ReadPointsCsv(cli.points_path), cli.points_path, &skipped);
  }
  for (const std::string& id : skipped)
    request.notes.push_back("pose " + id + " has no measurement and was skipped");
  return SolveAndPrint(request, cli);
}

void RegisterCalibrate(CLI::App& app, RunFn& run) {
  auto o = std::make_shared<CalibrateOptionsCli>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Calibrate the TCP (and sensor_from_base) from robot poses and target-centre "
      "measurements (pixels or 3-D points)");
  auto* preset = cmd->add_option("--preset", o->preset, "built-in rig: paper-2015");
  auto* rig = cmd->add_option("--rig", o->rig_path, "OpenCV stereo YAML (M1 D1 M2 D2 R T)");
  preset->excludes(rig);
  cmd->add_option("--extrinsics", o->extrinsics_path, "extrinsics file (R T) of the two-file form")
      ->needs(rig);
  cmd->add_option("dir", o->dataset_dir,
                  "dataset folder of images: rig.yaml, poses.csv, left/<id>.png, right/<id>.png, "
                  "dataset.json (docs/formats.md)");
  cmd->add_option("--marker", o->marker, "target type for a dataset folder: disk or sphere");
  cmd->add_option("--marker-diameter-mm", o->marker_diameter_mm,
                  "target diameter for a dataset folder, mm (default: dataset.json's)");
  cmd->add_option("--poses", o->poses_path, "poses.csv: id,x_mm,y_mm,z_mm,q1,q2,q3,q4[,kind]");
  cmd->add_option("--pose-format", o->pose_format, "pose file format: abb, kuka, fanuc, ...")
      ->capture_default_str();
  cmd->add_option("--observations", o->observations_path,
                  "observations.csv: id,u_left,v_left,u_right,v_right (px)");
  cmd->add_option("--points", o->points_path,
                  "points.csv: id,x_mm,y_mm,z_mm in the sensor frame (instead of --observations)");
  cmd->add_option("--method", o->method, "ml (maximum likelihood), linear or paper")
      ->check(CLI::IsMember({"ml", "linear", "paper"}))
      ->capture_default_str();
  cmd->add_option("--sigma-px", o->sigma_px, "target-centre noise, 1 sigma per coordinate, px")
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
  cmd->add_flag("--json", o->json, "print JSON (keys in docs/cli.md)");
  cmd->callback([o, &run] { run = [o] { return RunCalibrate(*o); }; });
}

}  // namespace

TCPCAL_SUBCOMMAND("calibrate", RegisterCalibrate);

}  // namespace tcpcal::cli
