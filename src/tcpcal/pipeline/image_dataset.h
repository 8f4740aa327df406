// A dataset folder of images measured (docs/formats.md, the layout `tcpcal simulate` writes and a
// real cell's capture produces): rig.yaml, poses.csv (or another pose file), left/<id>.png,
// right/<id>.png and an optional dataset.json (dataset/dataset_manifest.h) with the targets and
// the pose format. Loading reads the files (dataset/), decodes the images of all poses in
// parallel, measures the targets in every stereo pair (vision/stereo_target_measurement.h:
// detection, naming, the stereo check and the perspective-bias correction) and gives the pixel
// samples the TCP solvers consume, with every skipped pose named with its reason. The first
// target is the TCP target: Samples() gives it alone, exactly as for a one-target dataset;
// ToolSamples() gives every target.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/calib/tool_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/tool/tool_target.h"
#include "tcpcal/vision/stereo_target_measurement.h"

namespace tcpcal {

struct ImageDatasetOptions {
  // Overrides dataset.json's "pose_format" (a PoseFileFormat name); default "abb".
  std::optional<std::string> pose_format;
  // Overrides dataset.json's TCP target (the first): its type and physical diameter (mm).
  std::optional<TargetType> marker_type;
  std::optional<double> marker_diameter_mm;
  // For the `joints` pose format: the robot whose nominal FK turns joints into flange poses.
  const SerialChain* robot = nullptr;
  // How the targets are measured in each stereo pair.
  StereoTargetOptions measurement;
  // Threads that decode and measure the poses' images; 0: one per available core. The result
  // does not depend on it.
  int threads = 0;
  // Called after each pose with (poses done, poses in all), on the caller's thread: a progress
  // bar on a TTY.
  std::function<void(int, int)> progress;
  void Check() const;
};

struct DatasetPose {
  RobotPose pose;
  // The TCP target (the first declared): what Samples() uses.
  CameraDetection left;
  CameraDetection right;
  // Angle between the disk's normal and the left camera's line of sight (deg), from the
  // chosen candidate plane; NaN for a sphere or when not found.
  double tilt_deg = 0.0;
  // The TCP disk's normal in the sensor (left camera) frame, unit, pointing from the disk
  // towards the cameras (its bright front side: normal_in_tool mapped into the sensor): the
  // stereo-chosen supporting planes (ChooseDiskPosesByStereo) of both cameras, averaged in the
  // sensor frame. Set when the bias was corrected for a disk; nullopt for a sphere, when
  // correct_bias is off or the target was not found.
  std::optional<Eigen::Vector3d> normal_in_sensor;
  // Every declared target, in dataset.json's order (one entry for a one-target dataset, equal
  // to left/right above).
  std::vector<TargetDetection> targets;
  // Both images were read and decoded (then a skip is the measurement's verdict).
  bool images_read = false;
  // Empty when the pose is usable; else why it was skipped ("left/o03.png: no target found").
  std::string skip_reason;
  bool used() const { return skip_reason.empty(); }
};

// One pose's two images held in memory (CV_8UC1, the rig's size), for a dataset measured
// without a folder (MeasureImageDataset). The Mats may wrap a caller's buffer: they are read only.
struct StereoImages {
  cv::Mat left;
  cv::Mat right;
};

struct ImageDataset {
  std::filesystem::path dir;  // empty for a dataset measured from memory
  StereoRig rig;
  ToolTarget marker;                // the TCP target: targets[0]
  std::vector<ToolTarget> targets;  // every declared target (dataset.json `targets`)
  std::string pose_format;          // the PoseFileFormat name used
  std::vector<DatasetPose> poses;
  // What loading had to decide or assume ("image size taken from the images: 1280x1024").
  std::vector<std::string> notes;
  // MeasureImageDataset: the images, one pair per pose, read again by RemeasurePoses; empty for
  // a folder (its files are read again instead).
  std::vector<StereoImages> images;

  // The usable poses as solver input: centres and their 4x4 covariance (left, right).
  // Unchanged by other targets: a pose is in it when the TCP target is usable.
  std::vector<PixelSample> Samples() const;
  // The usable poses with every usable target, for the tool-frame calibration (calib/
  // tool_sample.h); a pose with no usable target is left out.
  std::vector<ToolPixelSample> ToolSamples() const;
  std::vector<std::string> SkippedPoses() const;  // "id: reason"
  // " (12 of 36 poses usable; skipped ...)" for a solver's failure message: the skipped poses
  // grouped by reason when there are many (util/message_list.h), so the message stays short.
  std::string UsableNote(size_t usable) const;
};

// The targets a dataset folder's dataset.json declares (the default 6 mm disk without one), read
// without touching the images: for checking flags that name targets before minutes of
// detection. Throws InputError as LoadImageDataset does for a malformed dataset.json.
std::vector<ToolTarget> DeclaredTargets(const std::filesystem::path& dir);

// Reads and measures a dataset folder. Throws InputError (naming the file and key) for a
// missing folder, rig.yaml or pose file, malformed dataset.json (ReadDatasetManifest), a bad
// pose file. Images that
// are missing, unreadable or show no or two targets do not throw: their pose is skipped with
// its reason.
ImageDataset LoadImageDataset(const std::filesystem::path& dir,
                              const ImageDatasetOptions& options = {});

// The same measurement of images already in memory (an integrator's own capture): images[i]
// belongs to poses[i]; targets[0] is the TCP target. A pair of another size than the rig's is
// skipped as a folder's would be ("<id>: image size differs from the rig's"); without an image
// size in the rig, the first pair sets it (with a note). Messages name a pose's images by its id
// ("left/o03: no target found").
// Throws InputError when images and poses differ in number, or there are no poses or targets.
ImageDataset MeasureImageDataset(const StereoRig& rig, const std::vector<ToolTarget>& targets,
                                 const std::vector<RobotPose>& poses,
                                 std::vector<StereoImages> images,
                                 const ImageDatasetOptions& options = {});

// Measures again, from ds->dir (or ds->images), every pose i with predictions[i] not empty (one
// entry per pose), with those predictions of its targets added to
// options.measurement.predictions: a candidate pair outside a target's predicted region is
// refused for it (vision/stereo_target_measurement.h). The pose's measurement is replaced by the
// new one, whose account says the prediction was used. The images are read again (the first
// pass keeps none). options as given to LoadImageDataset.
void RemeasurePoses(const std::vector<std::vector<TargetPrediction>>& predictions,
                    const ImageDatasetOptions& options, ImageDataset* ds);

}  // namespace tcpcal
