// tcpcal simulate: a simulated dataset of the paper's cell (src/tcpcal/sim/simulation.h) written
// as a dataset folder (docs/formats.md). Flags are in mm, degrees, px and DN; the library works
// in mm and radians.
#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scene_flags.h"
#include "subcommand.h"
#include "tcpcal/dataset/dataset_writer.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/sim/simulation_request.h"
#include "tcpcal/util/input_error.h"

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
  bool verify = false;
  int verify_poses = 8;
  double verify_max_deg = 30.0;
  bool verify_flags_given = false;  // --verify-poses or --verify-max-deg on the command line
  SceneFlags scene;
  bool json = false;
};

// A field of SimulationRequest as this command's flag: "tilt_deg" -> "--tilt-deg".
std::string SimulateFlagOf(const std::string& field) {
  if (field == "image_noise_dn") return "--image-noise";
  std::string flags;
  size_t begin = 0;
  while (begin <= field.size()) {
    const size_t slash = std::min(field.find('/', begin), field.size());
    std::string one = field.substr(begin, slash - begin);
    std::replace(one.begin(), one.end(), '_', '-');
    flags += (flags.empty() ? "--" : "/--") + one;
    begin = slash + 1;
  }
  return flags;
}

Eigen::Vector3d FlagVector(const std::vector<double>& v) {
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

// Flags to library options (sim/simulation_request.h); every bad value is an InputError naming
// its flag (exit 2), so the library's CHECKs never fire on user input.
SimulationOptions ToLibraryOptions(const SimulateOptions& o) {
  SimulationRequest r;
  r.seed = o.seed;
  r.preset = o.preset;
  r.image_noise_dn = o.image_noise_dn;
  r.blur_px = o.blur_px;
  r.shot_noise = o.shot_noise;
  r.robot_noise_mm = o.robot_noise_mm;
  r.robot_noise_deg = o.robot_noise_deg;
  r.kinematic_errors = o.kinematic_errors;
  r.kinematic_error_mm = o.kinematic_error_mm;
  r.kinematic_error_deg = o.kinematic_error_deg;
  r.translations = o.translations;
  r.step_mm = o.step_mm;
  r.orientations = o.orientations;
  r.tilt_deg = o.tilt_deg;
  r.nominal_tcp_mm = FlagVector(o.nominal_tcp_mm);
  r.tcp_mm = FlagVector(o.tcp_mm);
  r.bump_mm = FlagVector(o.bump_mm);
  r.bump_deg = o.bump_deg;
  r.tool = o.tool;
  r.tool_rotation_deg = FlagVector(o.tool_rotation_deg);
  r.marker = o.marker;
  r.marker_diameter_mm = o.marker_diameter_mm;
  r.margin_px = o.margin_px;
  r.max_facing_deg = o.max_facing_deg;
  if (o.verify_flags_given && !o.verify)
    throw InputError("--verify-poses/--verify-max-deg: only with --verify");
  r.verify = o.verify;
  r.verify_poses = o.verify_poses;
  r.verify_max_deg = o.verify_max_deg;
  SimulationOptions s = ToSimulationOptions(r, SimulateFlagOf);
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
  } else if (options.verify) {
    std::cout << "wrote " << dataset->poses.size() << " reorientations within "
              << options.verify_max_deg << " deg about the nominal TCP to " << options.out_dir
              << " (rig " << dataset->cell.rig.name << ", seed " << options.seed << ")\n";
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
  cmd->add_flag("--verify", o->verify,
                "a verification dataset: reorientations about --nominal-tcp-mm (the TCP the "
                "controller is told) instead of the calibration poses, for tcpcal verify");
  cmd->add_option("--verify-poses", o->verify_poses, "with --verify: number of reorientations")
      ->capture_default_str();
  cmd->add_option("--verify-max-deg", o->verify_max_deg,
                  "with --verify: largest tilt of the tool axis, deg")
      ->capture_default_str();
  AddSceneFlags(cmd, o->scene);
  cmd->add_flag("--json", o->json, "print a JSON summary");
  cmd->callback([o, cmd, &run] {
    NoteSceneFlagsGiven(*cmd, o->scene);
    o->verify_flags_given = cmd->count("--verify-poses") + cmd->count("--verify-max-deg") > 0;
    run = [o] { return RunSimulate(*o); };
  });
}

}  // namespace

TCPCAL_SUBCOMMAND("simulate", RegisterSimulate);

}  // namespace tcpcal::cli
