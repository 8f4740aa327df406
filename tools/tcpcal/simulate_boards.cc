// tcpcal simulate-boards: stereo pairs of a calibration board rendered through a rig
// (sim/board_views.h), the input `tcpcal calibrate-rig` reads: DIR/left/leftNN.png,
// DIR/right/rightNN.png, the true rig as DIR/truth_rig.yaml and the board poses in
// DIR/truth.json. A folder of its own rather than a flag of `simulate`: it shares none of the
// robot's flags and is not a dataset folder.
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "cli_format.h"
#include "rig_flags.h"
#include "subcommand.h"
#include "tcpcal/dataset/json_values.h"
#include "tcpcal/rig/board_spec.h"
#include "tcpcal/sim/board_views.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/vision/image_file.h"

namespace tcpcal::cli {
namespace {

namespace fs = std::filesystem;

constexpr char kFormat[] = "tcpcal-board-views";

struct SimulateBoardsOptions {
  std::string out_dir;
  std::string board;
  int views = 15;
  std::string preset, rig_path;
  std::uint64_t seed = 1;
  double distance_mm = 0.0;  // 0: where the optical axes pass closest
  double image_noise_dn = 2.0;
  double blur_px = 0.7;
  double motion_mm = 0.0;
};

// An existing DIR may only be a previous simulate-boards folder: its left/, right/ and truth
// files are replaced, anything else in it (a rig calibrate-rig wrote there) is left as it is.
// Any other non-empty folder is refused.
void CheckFolderIsOurs(const fs::path& dir) {
  if (!fs::exists(dir) || fs::is_empty(dir)) return;
  const fs::path truth = dir / "truth.json";
  if (fs::is_regular_file(truth)) {
    const nlohmann::json j = ParseJsonText(ReadFileToString(truth), truth.string());
    if (j.is_object() && j.value("format", "") == kFormat) return;
  }
  throw InputError(dir.string() +
                   ": folder is not empty and is not a simulate-boards folder (no truth.json "
                   "with format \"" +
                   kFormat + "\"); refusing to write into it: choose a new or empty folder");
}

int RunSimulateBoards(const SimulateBoardsOptions& o) {
  const fs::path dir = o.out_dir;
  CheckFolderIsOurs(dir);
  const BoardSpec spec = ParseBoardSpec(o.board, "--board");
  Require(o.views >= 1, "--views", "must be >= 1");
  CheckPositive("--distance-mm", o.distance_mm, true);
  CheckPositive("--image-noise", o.image_noise_dn, true);
  CheckPositive("--blur-px", o.blur_px, true);
  CheckPositive("--motion-mm", o.motion_mm, true);
  const StereoRig rig =
      SelectStereoRig(o.preset.empty() && o.rig_path.empty() ? "paper-2015" : o.preset, o.rig_path);
  const Board board = BoardFromSpec(spec);
  BoardPoseOptions pose_options;
  pose_options.num_views = o.views;
  pose_options.distance_mm = o.distance_mm;
  std::mt19937_64 rng(o.seed);
  StatusOr<std::vector<Rigid3>> poses = GenerateBoardPoses(rig, board, pose_options, rng);
  if (!poses.ok()) throw InputError("simulate-boards: " + poses.status().message());
  RenderOptions render;
  render.blur_sigma_px = o.blur_px;
  render.read_noise_dn = o.image_noise_dn;
  const std::vector<StereoBoardImages> images =
      RenderStereoBoardViews(rig, board, *poses, render, o.motion_mm, rng);

  fs::remove_all(dir / "left");  // a previous run's images
  fs::remove_all(dir / "right");
  fs::create_directories(dir / "left");
  fs::create_directories(dir / "right");
  nlohmann::ordered_json views = nlohmann::ordered_json::array();
  for (size_t i = 0; i < images.size(); ++i) {
    const std::string number = (i + 1 < 10 ? "0" : "") + std::to_string(i + 1);
    WritePng(dir / "left" / ("left" + number + ".png"), images[i].left);
    WritePng(dir / "right" / ("right" + number + ".png"), images[i].right);
    views.push_back({{"left", "left/left" + number + ".png"},
                     {"right", "right/right" + number + ".png"},
                     {"gt_left_from_board", TransformJson((*poses)[i])}});
  }
  SaveStereoRig(rig, dir / "truth_rig.yaml");
  const nlohmann::ordered_json truth = {{"format", kFormat},        {"version", 1},
                                        {"board", o.board},         {"rig", rig.name},
                                        {"seed", o.seed},           {"gt_rig", "truth_rig.yaml"},
                                        {"motion_mm", o.motion_mm}, {"views", views}};
  WriteFileAtomically(dir / "truth.json", truth.dump(2) + "\n");
  std::cout << "wrote " << images.size() << " stereo pairs of " << o.board << " to " << o.out_dir
            << " (rig " << rig.name << ", seed " << o.seed << "; truth_rig.yaml is the true rig)\n";
  return 0;
}

void RegisterSimulateBoards(CLI::App& app, RunFn& run) {
  auto o = std::make_shared<SimulateBoardsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate-boards",
      "Render stereo pairs of a calibration board through a rig, tilted 20-40 deg in varied "
      "directions at the working distance: DIR/left/leftNN.png and DIR/right/rightNN.png for "
      "calibrate-rig, the true rig in DIR/truth_rig.yaml");
  cmd->add_option("--out", o->out_dir,
                  "folder (created; an existing one must be a previous simulate-boards folder, "
                  "whose images are replaced)")
      ->required();
  cmd->add_option("--board", o->board,
                  "chessboard:COLSxROWS:SQUARE_MM or circles:COLSxROWS:SPACING_MM[:asym], as "
                  "calibrate-rig takes it")
      ->required();
  cmd->add_option("--views", o->views, "stereo pairs to render")->capture_default_str();
  auto* preset = cmd->add_option("--preset", o->preset, "built-in rig (default paper-2015)");
  auto* rig = cmd->add_option("--rig", o->rig_path, "rig file to render through");
  preset->excludes(rig);
  cmd->add_option("--seed", o->seed, "seed of every random draw")->capture_default_str();
  cmd->add_option("--distance-mm", o->distance_mm,
                  "board distance in front of the left camera, mm (0: where the optical axes "
                  "pass closest)")
      ->capture_default_str();
  cmd->add_option("--image-noise", o->image_noise_dn, "Gaussian read noise sigma, DN")
      ->capture_default_str();
  cmd->add_option("--blur-px", o->blur_px, "Gaussian defocus sigma, px")->capture_default_str();
  cmd->add_option("--motion-mm", o->motion_mm,
                  "the board moves between the left and the right exposure by this sigma per "
                  "axis, mm (a hand-held board, cameras not triggered together)")
      ->capture_default_str();
  cmd->callback([o, &run] { run = [o] { return RunSimulateBoards(*o); }; });
}

}  // namespace

TCPCAL_SUBCOMMAND("simulate-boards", RegisterSimulateBoards);

}  // namespace tcpcal::cli
