#include "rig_flags.h"

#include <utility>

#include "tcpcal/util/input_error.h"

namespace tcpcal::cli {

StereoRig SelectStereoRig(const std::string& preset_name, const std::filesystem::path& path,
                          const std::filesystem::path& extrinsics_path) {
  if (!preset_name.empty() && !path.empty()) {
    throw InputError("--preset " + preset_name + " and --rig " + path.string() +
                     ": give one stereo rig, not both");
  }
  if (!extrinsics_path.empty() && path.empty()) {
    throw InputError("--extrinsics " + extrinsics_path.string() +
                     ": needs --rig INTRINSICS_FILE (the two-file form)");
  }
  if (!path.empty()) {
    return extrinsics_path.empty() ? LoadStereoRig(path) : LoadStereoRig(path, extrinsics_path);
  }
  if (preset_name.empty()) throw InputError("no stereo rig: give --preset NAME or --rig FILE");
  StatusOr<StereoRig> preset = StereoRigPreset(preset_name);
  if (!preset.ok()) throw InputError("--preset: " + preset.status().message());
  return std::move(preset).value();
}

}  // namespace tcpcal::cli
