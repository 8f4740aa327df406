// tcpcal calibrate-rig: a stereo rig (both cameras' intrinsics and right_from_left) from image
// pairs of a chessboard or circle grid, written as OpenCV stereo YAML. Bad files are named and
// skipped; the run goes on while enough pairs remain (exit 2 when fewer than 6 do).
#include <glob.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "subcommand.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/dataset/json_values.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/rig/board_detection.h"
#include "tcpcal/rig/board_spec.h"
#include "tcpcal/rig/rig_calibration.h"
#include "tcpcal/rig/stereo_board_views.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal::cli {
namespace {

struct CalibrateRigOptionsCli {
  std::string left_glob;
  std::string right_glob;
  std::string board;
  std::string output;
  bool json = false;
  bool free_k3 = false;
  bool sector_based = false;
  double drop_factor = 3.0;
};

// The files a shell pattern matches (POSIX glob, sorted). Throws InputError naming the flag
// when nothing matches.
std::vector<std::filesystem::path> ExpandGlob(const std::string& flag, const std::string& pattern) {
  glob_t matches{};
  const int status = ::glob(pattern.c_str(), 0, nullptr, &matches);
  std::vector<std::filesystem::path> paths;
  if (status == 0) {
    for (size_t i = 0; i < matches.gl_pathc; ++i) paths.emplace_back(matches.gl_pathv[i]);
  }
  ::globfree(&matches);
  if (paths.empty()) {
    throw InputError(flag + " '" + pattern + "': no files match (quote the pattern so that " +
                     "tcpcal, not the shell, expands it)");
  }
  return paths;
}

nlohmann::json CameraJson(const Camera& camera, const Camera::Params& sigma) {
  const auto dist = [](const Eigen::Matrix<double, 5, 1>& d) {
    return nlohmann::json{d[0], d[1], d[2], d[3], d[4]};
  };
  return {{"fx", camera.fx},
          {"fy", camera.fy},
          {"cx", camera.cx},
          {"cy", camera.cy},
          {"dist", dist(camera.dist)},
          {"image_size", {camera.width, camera.height}},
          {"sigma",
           {{"fx", sigma[0]},
            {"fy", sigma[1]},
            {"cx", sigma[2]},
            {"cy", sigma[3]},
            {"dist", dist(sigma.tail<5>())}}}};
}

nlohmann::json SummaryJson(const RigCalibrationSummary& summary, const std::string& output,
                           const std::vector<std::string>& messages) {
  const Eigen::Quaterniond q = CanonicalQuaternion(summary.rig.right_from_left.rotation);
  nlohmann::json views = nlohmann::json::array();
  for (const RigViewError& view : summary.views) {
    views.push_back({{"name", view.name},
                     {"left_rms_px", view.left_rms_px},
                     {"right_rms_px", view.right_rms_px},
                     {"epipolar_rms_px", view.epipolar_rms_px},
                     {"used", view.used},
                     {"drop_reason", view.drop_reason}});
  }
  return {{"output", output},
          {"rms_px", summary.rms_px},
          {"rms_grade", GradeRigRms(summary.rms_px).grade},
          {"residual_sigma_px", summary.residual_sigma_px},
          {"epipolar_rms_px", summary.epipolar_rms_px},
          {"epipolar_max_px", summary.epipolar_max_px},
          {"views_used", summary.num_views_used},
          {"views_dropped", summary.DroppedViews()},
          {"views", views},
          {"left", CameraJson(summary.rig.left, summary.left_sigma)},
          {"right", CameraJson(summary.rig.right, summary.right_sigma)},
          {"right_from_left",
           {{"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}},
            {"translation_mm", VectorJson(summary.rig.right_from_left.translation)},
            {"rotation_vector_rad", VectorJson(summary.rotation_vector_rad)},
            {"rotation_vector_sigma_rad", VectorJson(summary.rotation_vector_sigma_rad)},
            {"translation_sigma_mm", VectorJson(summary.translation_sigma_mm)},
            {"baseline_mm", summary.baseline_mm},
            {"baseline_sigma_mm", summary.baseline_sigma_mm}}},
          {"messages", messages}};
}

int RunCalibrateRig(const CalibrateRigOptionsCli& cli) {
  const BoardSpec board = ParseBoardSpec(cli.board, "--board");
  if (!(cli.drop_factor > 1.0)) {
    throw InputError("--drop-factor: must be greater than 1, got " +
                     std::to_string(cli.drop_factor));
  }
  const StereoImagePairing pairing =
      PairStereoImages(ExpandGlob("--left", cli.left_glob), ExpandGlob("--right", cli.right_glob));
  BoardDetectionOptions detection;
  detection.chessboard_sector_based = cli.sector_based;
  const StereoBoardDetections detections = DetectStereoBoards(pairing.pairs, board, detection);
  std::vector<std::string> messages = pairing.messages;
  messages.insert(messages.end(), detections.messages.begin(), detections.messages.end());
  for (const std::string& message : messages) {
    std::cerr << "tcpcal: calibrate-rig: " << message << "\n";
  }
  RigCalibrationOptions options;
  options.fix_k3 = !cli.free_k3;
  options.drop_factor = cli.drop_factor;
  if (static_cast<int>(detections.views.size()) < options.min_views) {
    throw InputError("only " + std::to_string(detections.views.size()) + " of " +
                     std::to_string(pairing.pairs.size()) +
                     " image pairs have the board in both images; need at least " +
                     std::to_string(options.min_views));
  }
  const StatusOr<RigCalibrationSummary> result =
      CalibrateRig(detections.views, board, detections.left_size, detections.right_size, options);
  if (!result.ok()) throw InputError(result.status().ToString());
  RigCalibrationSummary summary = *result;
  summary.rig.name = cli.output;
  SaveStereoRig(summary.rig, cli.output);
  if (cli.json) {
    std::cout << SummaryJson(summary, cli.output, messages).dump(2) << "\n";
  } else {
    std::cout << summary.FullReport() << "wrote " << cli.output << "\n";
  }
  return 0;
}

void RegisterCalibrateRig(CLI::App& app, RunFn& run) {
  auto options = std::make_shared<CalibrateRigOptionsCli>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate-rig",
      "Stereo rig (both cameras' intrinsics and right_from_left) from image pairs of a board; "
      "writes OpenCV stereo YAML (M1 D1 M2 D2 R T)");
  cmd->add_option("--left", options->left_glob, "left images, a quoted pattern: 'left/*.png'")
      ->required();
  cmd->add_option("--right", options->right_glob, "right images, a quoted pattern")->required();
  cmd->add_option("--board", options->board,
                  "chessboard:COLSxROWS:SQUARE_MM (inner corners, as OpenCV counts them) or "
                  "circles:COLSxROWS:SPACING_MM[:asym]")
      ->required();
  cmd->add_option("-o,--output", options->output, "rig file to write (YAML)")->required();
  cmd->add_flag("--json", options->json, "print JSON instead of text");
  cmd->add_flag("--free-k3", options->free_k3, "estimate k3 too (held at 0 by default)");
  cmd->add_flag("--sector-based", options->sector_based,
                "chessboards: cv::findChessboardCornersSB instead of findChessboardCorners + "
                "cornerSubPix");
  cmd->add_option("--drop-factor", options->drop_factor,
                  "drop views whose RMS exceeds this many times the median view RMS");
  cmd->callback([options, &run] { run = [options] { return RunCalibrateRig(*options); }; });
}

}  // namespace

TCPCAL_SUBCOMMAND("calibrate-rig", RegisterCalibrateRig);

}  // namespace tcpcal::cli
