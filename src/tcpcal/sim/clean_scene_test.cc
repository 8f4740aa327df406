// The clean scene is the renderer as it was before scenes existed: the hashes below were taken
// from images rendered by the code of before scene.h (commit 51c9c1b), so any change to the clean
// path, or any leak of the cluttered scene's draws into it, fails here.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/sim/board.h"
#include "tcpcal/sim/simulation.h"

namespace tcpcal {
namespace {

// FNV-1a over the rows of an 8-bit image.
std::uint64_t Fnv1a(const cv::Mat& image) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (int v = 0; v < image.rows; ++v) {
    const uint8_t* row = image.ptr<uint8_t>(v);
    for (int u = 0; u < image.cols; ++u) {
      h ^= row[u];
      h *= 0x100000001b3ull;
    }
  }
  return h;
}

// Left then right hash of every pose.
std::vector<std::uint64_t> ImageHashes(const SimulationOptions& options) {
  const StatusOr<SimulatedDataset> dataset = Simulate(options);
  EXPECT_TRUE(dataset.ok()) << dataset.status().ToString();
  std::vector<std::uint64_t> hashes;
  if (!dataset.ok()) return hashes;
  for (const SimulatedPose& pose : dataset->poses) {
    hashes.push_back(Fnv1a(pose.left_image));
    hashes.push_back(Fnv1a(pose.right_image));
  }
  return hashes;
}

SimulationOptions ThreePoses() {
  SimulationOptions options;
  options.trajectory.num_translations = 2;
  options.trajectory.num_orientations = 1;
  return options;
}

// Every cluttered parameter away from its default: a clean scene must ignore them all.
void ChangeEveryClutterParameter(SceneOptions* scene) {
  scene->kind = SceneKind::kClean;
  scene->background_image = cv::Mat(8, 8, CV_8UC1, cv::Scalar(200));
  scene->background_distance_mm = 300.0;
  scene->background_features = 9;
  scene->plate_side_mm = 20.0;
  scene->tool_features = 10;
  scene->flange_bolts = 4;
  scene->glints = 7;
  scene->rim_glint_fraction = 1.0;
  scene->occlusion_fraction = 1.0;
  scene->illumination_gradient = 0.5;
}

TEST(CleanScene, DefaultImagesAreTheImagesOfBeforeScenes) {
  SimulationOptions options = ThreePoses();
  const std::vector<std::uint64_t> golden = {0x3891966210ec5684ull, 0x2882f7bdb175d8c4ull,
                                             0x65dd3c47591aca9aull, 0x142d13374bc87e0bull,
                                             0xa28c367b359c63a4ull, 0x69013456eab9c7ccull};
  EXPECT_EQ(ImageHashes(options), golden);
  ChangeEveryClutterParameter(&options.scene);
  EXPECT_EQ(ImageHashes(options), golden);
}

TEST(CleanScene, ShotNoiseSphereImagesAreTheImagesOfBeforeScenes) {
  SimulationOptions options = ThreePoses();
  options.seed = 7;
  options.render.shot_noise = true;
  options.render.blur_sigma_px = 0.0;
  options.cell.markers = ToolPresetTargets("sphere");
  ChangeEveryClutterParameter(&options.scene);
  EXPECT_EQ(ImageHashes(options),
            (std::vector<std::uint64_t>{0xeeeedc720904af87ull, 0xe8a23c0d79e5c846ull,
                                        0xab4b75890098f582ull, 0x69c6e6db09f5fde9ull,
                                        0xf74cf1acb0ff2a27ull, 0xc8f9a19d62e73263ull}));
}

TEST(CleanScene, ThreeDiskImagesAreTheImagesOfBeforeScenes) {
  SimulationOptions options = ThreePoses();
  options.seed = 3;
  options.cell.markers = ToolPresetTargets("three-disks");
  ChangeEveryClutterParameter(&options.scene);
  EXPECT_EQ(ImageHashes(options),
            (std::vector<std::uint64_t>{0xa55363dde6021b12ull, 0x183ce4bb07b8eff7ull,
                                        0xfbfff8b1c22082a9ull, 0xfb6afbfb850cb7a6ull,
                                        0x9888c2dd28bcc452ull, 0x077d6dba1f214ac0ull}));
}

// Boards go through the same RenderScene, with shot noise.
TEST(CleanScene, BoardImageIsTheImageOfBeforeScenes) {
  const Camera camera = StereoRigPreset("paper-2015").value().left;
  RenderOptions render = DefaultSimulationRenderOptions();
  render.shot_noise = true;
  std::mt19937_64 rng(5);
  const Board board{.type = BoardType::kChessboard, .cols = 5, .rows = 4, .spacing_mm = 6.0};
  const Rigid3 camera_from_board =
      Rigid3::FromRotationVector(Eigen::Vector3d(0.2, -0.1, 0.05), Eigen::Vector3d(-20, -15, 170));
  EXPECT_EQ(Fnv1a(RenderBoard(camera, board, camera_from_board, render, rng)),
            0xf76146aa66cc9d32ull);
}

}  // namespace
}  // namespace tcpcal
