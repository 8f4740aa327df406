// The scene flags of `tcpcal simulate` (sim/scene.h): --scene clean|cluttered and the cluttered
// scene's --background, --background-distance-mm, --f-number, --rim-glint-fraction and
// --occlusion-fraction (docs/cli.md).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "tcpcal/sim/scene.h"
#include "tcpcal/tool/tool_target.h"

namespace tcpcal::cli {

struct SceneFlags {
  std::string scene = "clean";
  std::string background;  // picture file; empty: procedural
  double background_distance_mm = SceneOptions{}.background_distance_mm;
  double f_number = SceneOptions{}.f_number;
  double rim_glint_fraction = SceneOptions{}.rim_glint_fraction;
  double occlusion_fraction = SceneOptions{}.occlusion_fraction;
  std::string cluttered_flag_given;  // the first cluttered-only flag on the command line
};

// Adds the flags bound to `flags` (which must outlive the app).
void AddSceneFlags(CLI::App* cmd, SceneFlags& flags);

// After parsing: notes which cluttered-only flag was given (for the clean-scene error).
void NoteSceneFlagsGiven(const CLI::App& cmd, SceneFlags& flags);

// The library options; reads the --background picture. Throws InputError naming the flag for an
// unknown scene, a cluttered-only flag with a clean scene, a value out of range, an unreadable
// picture, or a cluttered scene whose first target (the one on the plate) is not a disk.
SceneOptions ToSceneOptions(const SceneFlags& flags, TargetType first_target);

}  // namespace tcpcal::cli
