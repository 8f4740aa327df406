// tcpcal simulate: a simulated dataset of the paper's cell (src/tcpcal/sim/simulation.h) written
// as a dataset folder (docs/formats.md). Flags are in mm, degrees, px and DN; the library works
// in mm and radians.
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_format.h"
#include "scene_flags.h"
#include "subcommand.h"
#include "tcpcal/dataset/dataset_writer.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/units.h"

namespace tcpcal::cli {
namespace {

struct SimulateOptions {
  std::string out_dir;
  std::string preset = "paper-2015";
  std::uint64_t seed = 1;
  double image_noise_dn = 2.0;
  double blur_px = 0.7;
  bool shot_noise = false;
  double robot_noise_mm = 0.02;
  double robot_noise_deg = 0.002;
  bool kinematic_errors = false;
  double kinematic_error_mm = 0.1;
  double kinematic_error_deg = 0.01;
  int translations = 6;
  double step_mm = 15.0;
  int orientations = 6;
  double tilt_deg = 25.0;
  std::vector<double> nominal_tcp_mm = {0.0, 0.0, 165.0};
  std::vector<double> tcp_mm = {kPaperTcpInFlangeMm.x(), kPaperTcpInFlangeMm.y(),
                                kPaperTcpInFlangeMm.z()};
  std::vector<double> bump_mm = {0.0, 0.0, 0.0};
  double bump_deg = 0.0;
  std::string tool = "disk";
  std::vector<double> tool_rotation_deg = {0.0, 0.0, 0.0};
  std::string marker = "disk";
  double marker_diameter_mm = 0.0;  // 0: 6 mm for a disk, 10 mm for a sphere
  double margin_px = 20.0;
  double max_facing_deg = 60.0;
  SceneFlags scene;
  bool json = false;
};

void RequireFinite3(const std::vector<double>& v, const std::string& flag) {
  for (double x : v) Require(std::isfinite(x), flag, "must be finite", x);
}

// Flags to library options; every bad value is an InputError naming its flag (exit 2), so the
// library's CHECKs never fire on user input.
SimulationOptions ToLibraryOptions(const SimulateOptions& o) {
  Require(std::isfinite(o.image_noise_dn) && o.image_noise_dn >= 0, "--image-noise",
          "must be >= 0 DN", o.image_noise_dn);
  Require(std::isfinite(o.blur_px) && o.blur_px >= 0, "--blur-px", "must be >= 0 px", o.blur_px);
  Require(std::isfinite(o.robot_noise_mm) && o.robot_noise_mm >= 0, "--robot-noise-mm",
          "must be >= 0 mm", o.robot_noise_mm);
  Require(std::isfinite(o.robot_noise_deg) && o.robot_noise_deg >= 0, "--robot-noise-deg",
          "must be >= 0 deg", o.robot_noise_deg);
  Require(std::isfinite(o.kinematic_error_mm) && o.kinematic_error_mm >= 0, "--kinematic-error-mm",
          "must be >= 0 mm", o.kinematic_error_mm);
  Require(std::isfinite(o.kinematic_error_deg) && o.kinematic_error_deg >= 0,
          "--kinematic-error-deg", "must be >= 0 deg", o.kinematic_error_deg);
  Require(o.translations >= 0, "--translations", "must be >= 0", o.translations);
  Require(o.orientations >= 0, "--orientations", "must be >= 0", o.orientations);
  Require(o.translations + o.orientations > 0, "--translations/--orientations",
          "need at least one pose in total", 0);
  Require(std::isfinite(o.step_mm) && o.step_mm > 0, "--step-mm", "must be > 0 mm", o.step_mm);
  Require(std::isfinite(o.tilt_deg) && o.tilt_deg > 0 && o.tilt_deg < 90, "--tilt-deg",
          "must be in (0, 90) deg", o.tilt_deg);
  Require(std::isfinite(o.margin_px) && o.margin_px >= 0, "--margin-px", "must be >= 0 px",
          o.margin_px);
  Require(std::isfinite(o.max_facing_deg) && o.max_facing_deg > 0 && o.max_facing_deg <= 90,
          "--max-facing-deg", "must be in (0, 90] deg", o.max_facing_deg);
  RequireFinite3(o.nominal_tcp_mm, "--nominal-tcp-mm");
  RequireFinite3(o.tcp_mm, "--tcp-mm");
  RequireFinite3(o.bump_mm, "--bump-mm");
  Require(std::isfinite(o.bump_deg) && std::abs(o.bump_deg) < 180, "--bump-deg",
          "must be in (-180, 180) deg", o.bump_deg);

  SimulationOptions s;
  s.seed = o.seed;
  s.cell.rig_preset = o.preset;
  RequireFinite3(o.tool_rotation_deg, "--tool-rotation-deg");
  for (double a : o.tool_rotation_deg) {
    Require(std::abs(a) <= 180, "--tool-rotation-deg", "each angle must be in [-180, 180] deg", a);
  }
  // About the fixed flange axes x, then y, then z: R = Rz(RZ) Ry(RY) Rx(RX).
  const Eigen::Quaterniond tool_rotation =
      Eigen::AngleAxisd(o.tool_rotation_deg[2] * kDegToRad, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(o.tool_rotation_deg[1] * kDegToRad, Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(o.tool_rotation_deg[0] * kDegToRad, Eigen::Vector3d::UnitX());
  s.cell.gt_flange_from_tool =
      Rigid3(tool_rotation.normalized(), Eigen::Vector3d(o.tcp_mm[0], o.tcp_mm[1], o.tcp_mm[2]));
  s.bump_translation_mm = Eigen::Vector3d(o.bump_mm[0], o.bump_mm[1], o.bump_mm[2]);
  s.bump_rotation_x_rad = o.bump_deg * kDegToRad;
  s.cell.markers = ToolPresetTargets(o.tool);
  if (s.cell.markers.empty()) {
    throw InputError("--tool: expected one of " + ToolPresetNames() + ", got '" + o.tool + "'");
  }
  if (o.tool != "disk" && o.marker != "disk") {
    throw InputError("--marker: only with --tool disk (the default); --tool " + o.tool +
                     " brings its own targets");
  }
  if (o.tool != "disk" && o.marker_diameter_mm != 0.0) {
    throw InputError("--marker-diameter-mm: only with --tool disk (the default); --tool " + o.tool +
                     " brings its own targets");
  }
  Require(std::isfinite(o.marker_diameter_mm) && o.marker_diameter_mm >= 0, "--marker-diameter-mm",
          "must be > 0 mm", o.marker_diameter_mm);
  if (o.tool == "disk") {
    ToolTarget& marker = s.cell.markers.at(0);
    if (o.marker == "disk") {
      marker.type = TargetType::kDisk;
      marker.diameter_mm = o.marker_diameter_mm > 0 ? o.marker_diameter_mm : 6.0;
    } else if (o.marker == "sphere") {
      marker.type = TargetType::kSphere;
      marker.diameter_mm = o.marker_diameter_mm > 0 ? o.marker_diameter_mm : 10.0;
    } else {
      throw InputError("--marker: expected disk or sphere, got '" + o.marker + "'");
    }
  }

  s.trajectory.num_translations = o.translations;
  s.trajectory.translation_step_mm = o.step_mm;
  s.trajectory.num_orientations = o.orientations;
  s.trajectory.tilt_rad = o.tilt_deg * kDegToRad;
  s.trajectory.nominal_flange_from_tool = Rigid3::Translation(
      Eigen::Vector3d(o.nominal_tcp_mm[0], o.nominal_tcp_mm[1], o.nominal_tcp_mm[2]));
  s.trajectory.image_margin_px = o.margin_px;
  s.trajectory.max_facing_angle_rad = o.max_facing_deg * kDegToRad;

  s.kinematic_errors = o.kinematic_errors;
  s.kinematic_error_sizes.length_sigma_mm = o.kinematic_error_mm;
  s.kinematic_error_sizes.twist_sigma_rad = o.kinematic_error_deg * kDegToRad;
  s.kinematic_error_sizes.joint_zero_sigma_rad = o.kinematic_error_deg * kDegToRad;
  s.repeatability.position_sigma_mm = o.robot_noise_mm;
  s.repeatability.rotation_sigma_rad = o.robot_noise_deg * kDegToRad;

  s.render.read_noise_dn = o.image_noise_dn;
  s.render.blur_sigma_px = o.blur_px;
  s.render.shot_noise = o.shot_noise;

  s.scene = ToSceneOptions(o.scene, s.cell.markers.front().type);
  return s;
}

int RunSimulate(const SimulateOptions& options) {
  const SimulationOptions library_options = ToLibraryOptions(options);
  StatusOr<SimulatedDataset> dataset = Simulate(library_options);
  // Every failure here comes from the options (unknown preset, a pose out of reach or out of
  // sight): bad input, exit 2, with the pose and the reason.
  if (!dataset.ok()) throw InputError("simulate: " + dataset.status().message());
  WriteDataset(*dataset, options.out_dir);
  if (options.json) {
    nlohmann::json j = {{"out", options.out_dir},
                        {"poses", dataset->poses.size()},
                        {"rig", dataset->cell.rig.name},
                        {"seed", options.seed}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "wrote " << dataset->poses.size() << " poses (" << options.translations
              << " translations, " << options.orientations << " orientations) to "
              << options.out_dir << " (rig " << dataset->cell.rig.name << ", seed " << options.seed
              << ")\n";
  }
  return 0;
}

void RegisterSimulate(CLI::App& app, RunFn& run) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Simulate the paper's calibration cell (ABB IRB 2400, stereo rig, target on the tool) and "
      "write a dataset folder: rig.yaml, poses.csv, observations.csv, truth.json, dataset.json, "
      "left/ and right/ images (docs/formats.md)");
  cmd->add_option("--out", o->out_dir,
                  "dataset folder (created; an existing one must hold a "
                  "previous tcpcal dataset)")
      ->required();
  cmd->add_option("--preset", o->preset, "stereo rig preset")->capture_default_str();
  cmd->add_option("--seed", o->seed, "seed of every random draw")->capture_default_str();
  cmd->add_option("--image-noise", o->image_noise_dn, "Gaussian read noise sigma, DN")
      ->capture_default_str();
  cmd->add_flag("--shot-noise", o->shot_noise, "add Poisson shot noise (40 e-/DN)");
  cmd->add_option("--blur-px", o->blur_px, "Gaussian defocus sigma, px")->capture_default_str();
  cmd->add_option("--robot-noise-mm", o->robot_noise_mm,
                  "repeatability: flange position sigma per axis, mm")
      ->capture_default_str();
  cmd->add_option("--robot-noise-deg", o->robot_noise_deg,
                  "repeatability: flange rotation sigma per axis, deg")
      ->capture_default_str();
  cmd->add_flag("--kinematic-errors", o->kinematic_errors,
                "give the robot kinematic errors (true chain != nominal)");
  cmd->add_option("--kinematic-error-mm", o->kinematic_error_mm,
                  "sigma of each DH length error, mm (with --kinematic-errors)")
      ->capture_default_str();
  cmd->add_option("--kinematic-error-deg", o->kinematic_error_deg,
                  "sigma of each DH twist and joint zero error, deg (with --kinematic-errors)")
      ->capture_default_str();
  cmd->add_option("--translations", o->translations, "number of pure translations")
      ->capture_default_str();
  cmd->add_option("--step-mm", o->step_mm, "translation step, mm")->capture_default_str();
  cmd->add_option("--orientations", o->orientations, "number of tilts")->capture_default_str();
  cmd->add_option("--tilt-deg", o->tilt_deg, "tilt angle of the orientation changes, deg")
      ->capture_default_str();
  cmd->add_option("--nominal-tcp-mm", o->nominal_tcp_mm,
                  "the TCP the robot believes (tilt centre), x y z in the flange frame, mm")
      ->expected(3)
      ->capture_default_str();
  cmd->add_option("--tcp-mm", o->tcp_mm, "the true TCP, x y z in the flange frame, mm")
      ->expected(3)
      ->capture_default_str();
  cmd->add_option("--bump-mm", o->bump_mm,
                  "a collision after the reference calibration: move the true TCP by x,y,z in "
                  "the flange frame, mm; the sensor stays where the unbumped tool put it")
      ->expected(3)
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--bump-deg", o->bump_deg,
                  "with the bump, turn the true tool frame about its own x axis, deg")
      ->capture_default_str();
  cmd->add_option(
         "--tool", o->tool,
         "the tool's targets: disk (one disk at the TCP, --marker and "
         "--marker-diameter-mm change it), sphere, or three-disks (tip 6 mm at the TCP, a 10 mm at "
         "(10,17.32,0), b 8 mm at (-10,17.32,0) in the tool frame, mm)")
      ->capture_default_str();
  cmd->add_option("--tool-rotation-deg", o->tool_rotation_deg,
                  "rotation of the true tool frame in the flange frame: RX,RY,RZ, deg, about the "
                  "fixed flange axes x, then y, then z; the sensor is placed for the rotated tool")
      ->expected(3)
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--marker", o->marker, "target on the tool tip: disk or sphere")
      ->capture_default_str();
  cmd->add_option("--marker-diameter-mm", o->marker_diameter_mm,
                  "target diameter, mm (default 6 for a disk, 10 for a sphere)");
  cmd->add_option("--margin-px", o->margin_px,
                  "target outline must stay this far inside both "
                  "images, px")
      ->capture_default_str();
  cmd->add_option("--max-facing-deg", o->max_facing_deg,
                  "largest angle between a disk's normal and the direction to a camera, deg")
      ->capture_default_str();
  AddSceneFlags(cmd, o->scene);
  cmd->add_flag("--json", o->json, "print a JSON summary");
  cmd->callback([o, cmd, &run] {
    NoteSceneFlagsGiven(*cmd, o->scene);
    run = [o] { return RunSimulate(*o); };
  });
}

}  // namespace

TCPCAL_SUBCOMMAND("simulate", RegisterSimulate);

}  // namespace tcpcal::cli
