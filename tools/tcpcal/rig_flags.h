// The stereo rig a command line selects with `--preset NAME | --rig FILE [--extrinsics FILE]`
// (calibrate, check's cell aside, detect, triangulate, plan, rig, capture, serve).
#pragma once

#include <filesystem>
#include <string>

#include "tcpcal/camera/stereo_rig.h"

namespace tcpcal::cli {

// The preset `preset_name`, or LoadStereoRig(path) (the two-file form when extrinsics_path is
// given). Throws InputError, naming the flags, when neither or both of preset_name and path are
// given, for extrinsics_path without path, for an unknown preset (the message lists the known
// ones) and for a bad file.
StereoRig SelectStereoRig(const std::string& preset_name, const std::filesystem::path& path,
                          const std::filesystem::path& extrinsics_path = {});

}  // namespace tcpcal::cli
