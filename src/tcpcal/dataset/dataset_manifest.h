// dataset.json, the manifest of a dataset folder (docs/formats.md, "dataset.json"): what the
// folder is, how its pose file spells a pose, the targets on the tool and the pose ids. The one
// reader and writer of the file: `tcpcal simulate` (dataset_writer.h), the live capture
// (capture/capture_session.h) and the calibration (pipeline/image_dataset.h) all go through it.
#pragma once

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "tcpcal/tool/tool_target.h"

namespace tcpcal {

// The `format` value that marks a folder as a tcpcal dataset, and the newest `version` this
// build writes and reads. A reader refuses a newer version (a newer tcpcal wrote it, and what
// it added may change the meaning of what this build would read) and reads every older one.
inline constexpr const char* kDatasetFormatName = "tcpcal-dataset";
inline constexpr int kDatasetFormatVersion = 1;

struct DatasetManifest {
  // Who wrote the folder ("tcpcal simulate", "tcpcal serve"); empty when not said.
  std::string source;
  // How the pose file spells a pose (a PoseFileFormat name) and what a pose is.
  std::string pose_format = "abb";
  std::string pose_frame = "base_from_flange";
  // File names inside the folder.
  std::string poses_file = "poses.csv";
  std::string rig_file = "rig.yaml";
  std::string rig_name;  // the rig's own name, for people; not read back
  // The targets on the tool, the first being the TCP target (the one the TCP solvers use).
  // Without `targets` (or the older `markers`) in the file: one default 6 mm disk at the TCP,
  // and declares_targets is false.
  std::vector<ToolTarget> targets = {ToolTarget{}};
  bool declares_targets = false;
  // The pose ids in order; empty when not given (the pose file is then the list).
  std::vector<std::string> ids;
  // What reading had to decide ("only the first of 3 markers is used ...").
  std::vector<std::string> notes;
};

// Reads a dataset.json. A missing file gives the defaults above (a folder of a pose file,
// rig.yaml and images is a dataset too). Throws InputError naming the file and key for
// malformed JSON, a `version` newer than kDatasetFormatVersion, a `targets` entry without id,
// type, diameter_mm or position_in_tool_mm, a duplicate id, a non-positive diameter, both
// `targets` and the older `markers`, ...
DatasetManifest ReadDatasetManifest(const std::filesystem::path& path);
// The same for the text of a dataset.json; `file` names it in every message.
DatasetManifest ParseDatasetManifest(std::string_view contents, const std::string& file);

// The JSON text of a manifest as tcpcal writes it: format, version, source, pose_format,
// pose_frame, rig, rig_name, targets (never the older key), ids. Ends with a newline.
std::string FormatDatasetManifest(const DatasetManifest& manifest);

// FormatDatasetManifest written atomically (util/atomic_file.h).
void WriteDatasetManifest(const std::filesystem::path& path, const DatasetManifest& manifest);

// `targets` as dataset.json and truth.json write them.
nlohmann::ordered_json TargetsJson(const std::vector<ToolTarget>& targets);

}  // namespace tcpcal
