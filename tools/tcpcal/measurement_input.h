// The measurement input `check` and `verify` share: a dataset folder of images DIR, or --poses
// with exactly one of --observations (pixels) and --points (3-D points in the sensor frame).
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/dataset/measurement_file.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/pipeline/history_record.h"
#include "tcpcal/pipeline/image_dataset.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal::cli {

// The flags that name the measurements, as both commands bind them.
struct MeasurementFlags {
  std::string dataset_dir;  // positional
  std::string poses_path, pose_format, observations_path, points_path;

  // The history record's account of the input: the folder, or the measurement file used.
  HistoryInput AsHistoryInput() const {
    HistoryInput input;
    input.source = !dataset_dir.empty()   ? dataset_dir
                   : !points_path.empty() ? points_path
                                          : observations_path;
    input.dataset_dir = dataset_dir;
    input.files = {poses_path, observations_path, points_path};
    return input;
  }
};

// DIR, --poses, --pose-format, --observations (with `observations_help`) and --points.
inline void AddMeasurementFlags(CLI::App* cmd, MeasurementFlags* flags,
                                const std::string& observations_help) {
  cmd->add_option("dir", flags->dataset_dir,
                  "dataset folder of images: rig.yaml, poses.csv, left/, right/, dataset.json");
  cmd->add_option("--poses", flags->poses_path, "poses.csv (instead of DIR)");
  cmd->add_option("--pose-format", flags->pose_format, "pose file format (default abb)");
  cmd->add_option("--observations", flags->observations_path, observations_help);
  cmd->add_option("--points", flags->points_path, "points.csv: id,x_mm,y_mm,z_mm (sensor frame)");
}

struct MeasurementInput {
  std::optional<ImageDataset> images;         // DIR
  std::vector<PixelSample> pixels;            // --observations
  std::vector<PointSample> points;            // --points
  std::vector<std::string> notes;             // DIR: the loader's notes and "skipped ID: why"
  std::vector<std::string> unmeasured_poses;  // pose file ids without a measurement
};

// Throws InputError "COMMAND: give ..." for a folder and files together, or a pose file without
// exactly one of the measurement files; the readers' InputErrors for bad files.
inline MeasurementInput LoadMeasurementInput(const std::string& command,
                                             const MeasurementFlags& flags) {
  const auto& [dataset_dir, poses_path, pose_format, observations_path, points_path] = flags;
  MeasurementInput m;
  if (!dataset_dir.empty()) {
    if (!poses_path.empty() || !observations_path.empty() || !points_path.empty())
      throw InputError(command +
                       ": give either a dataset folder DIR or --poses with "
                       "--observations/--points, not both");
    ImageDatasetOptions options;
    if (!pose_format.empty()) options.pose_format = pose_format;
    m.images = LoadImageDataset(dataset_dir, options);
    m.notes = m.images->notes;
    for (const std::string& s : m.images->SkippedPoses()) m.notes.push_back("skipped " + s);
    return m;
  }
  if (poses_path.empty() || observations_path.empty() == points_path.empty())
    throw InputError(command +
                     ": give a dataset folder DIR, or --poses FILE with exactly one of "
                     "--observations FILE and --points FILE");
  const std::vector<RobotPose> poses = ReadPoseFile(
      poses_path, ParsePoseFileFormat(pose_format.empty() ? "abb" : pose_format, "--pose-format"));
  if (!points_path.empty()) {
    m.points = JoinByPoseId(poses, ReadPointsCsv(points_path), points_path, &m.unmeasured_poses);
  } else {
    m.pixels = JoinByPoseId(poses, ReadObservationsCsv(observations_path), observations_path,
                            &m.unmeasured_poses);
  }
  return m;
}

}  // namespace tcpcal::cli
