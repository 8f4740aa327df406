#include "scene_flags.h"

#include <cmath>
#include <filesystem>
#include <optional>

#include "cli_format.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/vision/image_file.h"

namespace tcpcal::cli {
namespace {

constexpr const char* kClutteredOnlyFlags[] = {"--background", "--background-distance-mm",
                                               "--f-number", "--rim-glint-fraction",
                                               "--occlusion-fraction"};

bool IsFraction(double x) { return std::isfinite(x) && x >= 0 && x <= 1; }

}  // namespace

void AddSceneFlags(CLI::App* cmd, SceneFlags& flags) {
  cmd->add_option("--scene", flags.scene,
                  "what else the cameras see: clean (the targets alone) or cluttered (plate, "
                  "screws, bolts, textured defocused background, glints, lighting; docs/cli.md)")
      ->capture_default_str();
  cmd->add_option("--background", flags.background,
                  "cluttered: a grey picture (PNG, JPEG) for the background plane instead of the "
                  "procedural one");
  cmd->add_option("--background-distance-mm", flags.background_distance_mm,
                  "cluttered: background plane behind the TCP, mm")
      ->capture_default_str();
  cmd->add_option("--f-number", flags.f_number, "cluttered: lens f-number of the defocus model")
      ->capture_default_str();
  cmd->add_option("--rim-glint-fraction", flags.rim_glint_fraction,
                  "cluttered: fraction of poses with a glint on the target's rim in one camera")
      ->capture_default_str();
  cmd->add_option("--occlusion-fraction", flags.occlusion_fraction,
                  "cluttered: fraction of poses with a cable across the target")
      ->capture_default_str();
}

void NoteSceneFlagsGiven(const CLI::App& cmd, SceneFlags& flags) {
  for (const char* flag : kClutteredOnlyFlags) {
    if (flags.cluttered_flag_given.empty() && cmd.count(flag) > 0) {
      flags.cluttered_flag_given = flag;
    }
  }
}

SceneOptions ToSceneOptions(const SceneFlags& flags, TargetType first_target) {
  SceneOptions scene;
  const std::optional<SceneKind> kind = SceneKindFromName(flags.scene);
  if (!kind) throw InputError("--scene: expected clean or cluttered, got '" + flags.scene + "'");
  scene.kind = *kind;
  if (scene.kind == SceneKind::kClean) {
    if (!flags.cluttered_flag_given.empty()) {
      throw InputError(flags.cluttered_flag_given + ": only with --scene cluttered");
    }
    return scene;
  }
  Require(std::isfinite(flags.background_distance_mm) && flags.background_distance_mm > 0,
          "--background-distance-mm", "must be > 0 mm", flags.background_distance_mm);
  Require(std::isfinite(flags.f_number) && flags.f_number >= 0.5, "--f-number", "must be >= 0.5",
          flags.f_number);
  Require(IsFraction(flags.rim_glint_fraction), "--rim-glint-fraction", "must be in [0, 1]",
          flags.rim_glint_fraction);
  Require(IsFraction(flags.occlusion_fraction), "--occlusion-fraction", "must be in [0, 1]",
          flags.occlusion_fraction);
  if (first_target != TargetType::kDisk) {
    throw InputError(
        "--scene cluttered: the first target must be a disk (it is printed on the plate); got "
        "a sphere");
  }
  scene.background_distance_mm = flags.background_distance_mm;
  scene.f_number = flags.f_number;
  scene.rim_glint_fraction = flags.rim_glint_fraction;
  scene.occlusion_fraction = flags.occlusion_fraction;
  if (!flags.background.empty()) {
    try {
      scene.background_image = ReadImage(flags.background, ImageDepth::kEightBit);
    } catch (const ImageFileError& e) {
      throw InputError(flags.background + ": --background: cannot read the picture (" +
                       e.problem() + ")");
    }
    scene.background_name = std::filesystem::path(flags.background).filename().string();
  }
  return scene;
}

}  // namespace tcpcal::cli
