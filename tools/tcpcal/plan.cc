// tcpcal plan: the calibration trajectory for a real cell (src/tcpcal/plan/), its predicted TCP
// sigma, and the robot programs that run it. Flags are in mm, degrees and px; the library works
// in mm and radians.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli_format.h"
#include "plan_output.h"
#include "rig_flags.h"
#include "subcommand.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/controller/robot_program.h"
#include "tcpcal/controller/vendor_pose.h"
#include "tcpcal/dataset/cell_file.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/pipeline/calibration_program.h"
#include "tcpcal/robot/irb2400.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal::cli {
namespace {

struct PlanCliOptions {
  std::string start;
  std::string pose_format = "abb";
  std::string preset;
  std::string rig_path;
  std::string extrinsics_path;
  std::vector<double> tcp_mm;
  std::string robot;
  int translations = 6;
  double step_mm = 15.0;
  int orientations = kDefaultPlannedOrientations;
  double tilt_deg = 25.0;
  std::string marker = "disk";
  double marker_diameter_mm = 0.0;  // 0: 6 mm disk, 10 mm sphere
  double margin_px = 20.0;
  double max_facing_deg = 60.0;
  double sigma_px = 0.1;
  double robot_sigma_mm = kDefaultRobotSigmaMm;
  double robot_sigma_deg = kDefaultRobotSigmaDeg;
  std::string out_dir;
  std::string name = "tcpcal_calib";
  std::string capture = "operator";
  std::string server;  // --capture socket: HOST:PORT of tcpcal serve
  double speed_mm_s = 100.0;
  double settle_s = 0.5;
  bool verify = false;
  int verify_poses = 8;
  double verify_max_deg = 30.0;
  std::string second_start;         // --verify: the second work point's start pose
  bool verify_flags_given = false;  // --verify-poses or --verify-max-deg on the command line
  bool json = false;
  bool force = false;     // plan a design outside the useful range (ReviewCalibrationProgram)
  std::string cell_path;  // a check or re-calibration design: the sensor pose is known
};

// The start pose, in the vendor format of --pose-format (one pose of any layout's convention,
// or six controller joint angles in degrees for `joints`).
Rigid3 ParseStart(const PlanCliOptions& o, const SerialChain* robot) {
  const PoseFileFormat format = ParsePoseFileFormat(o.pose_format, "--pose-format");
  if (format.layout == PoseFileFormat::Layout::kJoints) {
    Require(robot != nullptr, "--start", "joint angles need --robot irb2400");
  }
  return ParsePoseString(o.start, format, "--start", PoseFileOptions{robot});
}

// A field of CalibrationProgramRequest as this command's flag: "speed_mm_s" -> "--speed-mm-s".
std::string PlanFlagOf(const std::string& field) {
  std::string flag = "--" + field;
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

// The flags as the library's request (pipeline/calibration_program.h), which checks them.
CalibrationProgramRequest PlanRequest(const PlanCliOptions& o) {
  CalibrationProgramRequest r;
  r.translations = o.translations;
  r.step_mm = o.step_mm;
  r.orientations = o.orientations;
  r.tilt_deg = o.tilt_deg;
  r.tcp_mm = o.tcp_mm;
  r.marker = o.marker;
  r.marker_diameter_mm = o.marker_diameter_mm;
  r.margin_px = o.margin_px;
  r.max_facing_deg = o.max_facing_deg;
  r.sigma_px = o.sigma_px;
  r.robot_sigma_mm = o.robot_sigma_mm;
  r.robot_sigma_deg = o.robot_sigma_deg;
  r.name = o.name;
  r.capture = o.capture;
  r.server = o.server;
  r.speed_mm_s = o.speed_mm_s;
  r.settle_s = o.settle_s;
  r.verify = o.verify;
  r.verify_poses = o.verify_poses;
  r.verify_max_deg = o.verify_max_deg;
  r.sensor_from_base_known = !o.cell_path.empty();
  return r;
}

int RunPlan(const PlanCliOptions& o) {
  std::optional<SerialChain> robot;
  if (!o.robot.empty()) {
    Require(o.robot == "irb2400", "--robot", "expected irb2400, got '" + o.robot + "'");
    robot = Irb2400();
  }
  const SerialChain* robot_ptr = robot ? &*robot : nullptr;
  const std::optional<CellFile> cell =
      o.cell_path.empty() ? std::nullopt : std::optional<CellFile>(ReadCellFile(o.cell_path));
  const bool cell_rig = cell && cell->rig && o.preset.empty() && o.rig_path.empty();
  const StereoRig rig =
      cell_rig ? *cell->rig : SelectStereoRig(o.preset, o.rig_path, o.extrinsics_path);
  const CalibrationProgramRequest request = PlanRequest(o);
  CalibrationPlanOptions plan_options = ToCalibrationPlanOptions(request, PlanFlagOf);
  plan_options.robot = robot_ptr;
  if (!o.second_start.empty() && !o.verify) throw InputError("--second-start: only with --verify");
  if (o.verify_flags_given && !o.verify)
    throw InputError("--verify-poses/--verify-max-deg: only with --verify");
  if (o.verify) {
    std::vector<Rigid3> starts = {ParseStart(o, robot_ptr)};
    if (!o.second_start.empty()) {
      PlanCliOptions second = o;
      second.start = o.second_start;
      starts.push_back(ParseStart(second, robot_ptr));
    }
    return RunPlanVerification(rig, starts, plan_options, request, PlanFlagOf, o.out_dir, o.json);
  }
  const Rigid3 start = ParseStart(o, robot_ptr);
  const DesignSigmaOptions sigma_options = ToDesignSigmaOptions(request, PlanFlagOf);
  // Every failure comes from the user's start pose, rig or design: bad input, exit 2.
  const StatusOr<CalibrationProgram> program =
      PlanCalibrationProgram(rig, start, plan_options, sigma_options);
  if (!program.ok()) {
    const bool tilts_only = o.translations == 0 && o.cell_path.empty();
    throw InputError("plan: " + program.status().message() +
                     (tilts_only ? " (--translations 6, or --cell cell.json)" : ""));
  }
  const CalibrationPlan* plan = &program->plan;
  const DesignSigma* sigma = &program->sigma;
  const RobotProgramOptions program_options =
      ToRobotProgramOptions(request, CalibrationProgramHeader(request, rig.name), PlanFlagOf);
  const std::vector<ProgramConcern> concerns =
      ReviewCalibrationProgram(rig, *program, plan_options.marker);
  for (const ProgramConcern& c : concerns)
    std::cerr << "tcpcal: plan: warning: " << c.what << ": " << c.fix << "\n";
  if (!concerns.empty() && !o.force) {
    std::cerr << "tcpcal: plan: nothing written: the design is outside the range a calibration "
                 "is useful in (above); change it, or pass --force to plan it anyway\n";
    return 1;
  }

  std::vector<std::pair<std::string, std::string>> files;
  if (!o.out_dir.empty()) {
    // Everything is generated before anything is written: a failure leaves no partial set.
    files = CalibrationProgramFiles(*program, program_options);
    WritePlanFiles(o.out_dir, files);
  }

  if (o.json) {
    nlohmann::ordered_json j;
    j["rig"] = rig.name;
    j["poses"] = PlanPosesJson(*plan);
    j["tcp_sigma_mm"] = {sigma->tcp_sigma_mm.x(), sigma->tcp_sigma_mm.y(), sigma->tcp_sigma_mm.z()};
    j["tcp_95_radius_mm"] = sigma->tcp_95_radius_mm;
    j["sigma_px"] = o.sigma_px;
    j["robot_sigma_mm"] = o.robot_sigma_mm;
    j["robot_sigma_deg"] = o.robot_sigma_deg;
    j["reachability_checked"] = robot.has_value();
    j["files"] = nlohmann::ordered_json::array();
    for (const auto& f : files)
      j["files"].push_back((std::filesystem::path(o.out_dir) / f.first).string());
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "plan: " << plan->poses.size() << " poses (" << o.translations << " translations, "
            << o.orientations << " tilts), rig " << rig.name
            << (robot ? ", reachable by the " + robot->name() : ", reachability not checked")
            << "\n";
  PrintPlanPoses(*plan);
  std::cout << "predicted TCP sigma (Cramer-Rao bound, " << FormatFixed(o.sigma_px, 3)
            << " px, robot " << FormatFixed(o.robot_sigma_mm, 3) << " mm / "
            << FormatFixed(o.robot_sigma_deg, 4) << " deg): x "
            << FormatFixed(sigma->tcp_sigma_mm.x(), 4) << "  y "
            << FormatFixed(sigma->tcp_sigma_mm.y(), 4) << "  z "
            << FormatFixed(sigma->tcp_sigma_mm.z(), 4) << " mm, 95 % radius "
            << FormatFixed(sigma->tcp_95_radius_mm, 4) << " mm\n";
  for (const auto& f : files)
    std::cout << "wrote " << (std::filesystem::path(o.out_dir) / f.first).string() << "\n";
  return 0;
}

void RegisterPlan(CLI::App& app, RunFn& run) {
  auto o = std::make_shared<PlanCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plan",
      "Plan the calibration trajectory from a start pose at which the target is seen near both "
      "image centres: N translations and M tilts checked for visibility (and reachability with "
      "--robot), the TCP sigma the design gives, poses.csv and RAPID/KRL/URScript programs");
  cmd->add_option("--start", o->start,
                  "start flange pose (tool0 in the base) in --pose-format, e.g. "
                  "'[[1038,0,1384],[0.382683,0,0.92388,0]]' (abb) or '0,10,0,0,45,0' (joints, deg)")
      ->required();
  cmd->add_option("--pose-format", o->pose_format,
                  "format of --start: abb, kuka, fanuc, yaskawa, ur, or joints (with --robot)")
      ->capture_default_str();
  auto* preset = cmd->add_option("--preset", o->preset, "built-in rig: paper-2015");
  auto* file =
      cmd->add_option("--rig", o->rig_path, "stereo rig file (OpenCV YAML: M1 D1 M2 D2 R T)");
  preset->excludes(file);
  cmd->add_option("--extrinsics", o->extrinsics_path,
                  "extrinsics file (R T) of the two-file form; --rig is then the intrinsics");
  cmd->add_option("--tcp-mm", o->tcp_mm, "nominal TCP X,Y,Z in the flange frame, mm")
      ->expected(3)
      ->delimiter(',')
      ->required();
  cmd->add_option("--robot", o->robot, "check reachability with this robot's kinematics: irb2400");
  cmd->add_option("--cell", o->cell_path,
                  "plan a check or re-calibration against this stored cell.json (its sensor pose "
                  "known: tilts alone suffice, e.g. --translations 0 --orientations 3; its rig "
                  "unless --preset/--rig)");
  cmd->add_option("--translations", o->translations, "number of pure translations N")
      ->capture_default_str();
  cmd->add_option("--step-mm", o->step_mm, "translation step S, mm")->capture_default_str();
  cmd->add_option("--orientations", o->orientations,
                  "number of tilts M (>= 3; 6 is the paper's design, 12 let the misfit test see a "
                  "robot's kinematic error)")
      ->capture_default_str();
  cmd->add_option("--tilt-deg", o->tilt_deg, "tilt angle A, deg")->capture_default_str();
  cmd->add_option("--marker", o->marker, "target on the tool tip: disk or sphere")
      ->capture_default_str();
  cmd->add_option("--marker-diameter-mm", o->marker_diameter_mm,
                  "target diameter, mm (default 6 for a disk, 10 for a sphere)");
  cmd->add_option("--margin-px", o->margin_px, "target outline this far inside both images, px")
      ->capture_default_str();
  cmd->add_option("--max-facing-deg", o->max_facing_deg,
                  "largest angle between a disk's normal and the direction to a camera, deg")
      ->capture_default_str();
  cmd->add_option("--sigma-px", o->sigma_px, "target centre noise per image coordinate, px")
      ->capture_default_str();
  cmd->add_option("--robot-sigma-mm", o->robot_sigma_mm, "robot repeatability per axis, mm")
      ->capture_default_str();
  cmd->add_option("--robot-sigma-deg", o->robot_sigma_deg,
                  "robot rotation repeatability per axis, deg")
      ->capture_default_str();
  cmd->add_option("--out", o->out_dir,
                  "write poses.csv, NAME.mod (RAPID), NAME.src (KRL), NAME.script (URScript) here");
  cmd->add_option("--name", o->name, "program/module name")->capture_default_str();
  cmd->add_option("--capture", o->capture,
                  "capture signal at each stop: operator (confirm on the pendant), handshake "
                  "(digital output, wait for an input) or socket (RAPID/URScript send the pose "
                  "to tcpcal serve: docs/robot-link.md)")
      ->capture_default_str();
  cmd->add_option("--server", o->server,
                  "--capture socket: HOST:PORT where tcpcal serve listens (default "
                  "192.168.125.100:50710)");
  cmd->add_option("--speed-mm-s", o->speed_mm_s, "linear speed of the moves, mm/s")
      ->capture_default_str();
  cmd->add_option("--settle-s", o->settle_s, "wait after each stop before the capture, s")
      ->capture_default_str();
  cmd->add_flag("--verify", o->verify,
                "plan a verification instead: reorientations about --tcp-mm (the TCP under "
                "test), for tcpcal verify");
  cmd->add_option("--verify-poses", o->verify_poses, "--verify: reorientations per work point")
      ->capture_default_str();
  cmd->add_option("--verify-max-deg", o->verify_max_deg,
                  "--verify: largest tilt of the tool axis from the start's, deg")
      ->capture_default_str();
  cmd->add_option("--second-start", o->second_start,
                  "--verify: the start pose of a second work point (its poses w01..), in "
                  "--pose-format");
  cmd->add_flag("--json", o->json, "print the plan as JSON");
  cmd->add_flag("--force", o->force,
                "plan and write a design whose target is too small or too large in the images, "
                "or whose predicted 95 % radius is above 0.5 mm (otherwise: warnings, exit 1)");
  cmd->callback([o, cmd, &run] {
    o->verify_flags_given = cmd->count("--verify-poses") + cmd->count("--verify-max-deg") > 0;
    run = [o] { return RunPlan(*o); };
  });
}

TCPCAL_SUBCOMMAND("plan", RegisterPlan);

}  // namespace
}  // namespace tcpcal::cli
