// A dataset folder of images (docs/formats.md, the layout `tcpcal simulate` writes and a real
// cell's capture produces): rig.yaml, poses.csv (or another pose file), left/<id>.png,
// right/<id>.png and an optional dataset.json with the target's type and diameter and the
// pose format. Loading it detects the target in every image (vision/target_detector.h),
// corrects the perspective bias of its centre (vision/circle_pose.h) and gives the pixel
// samples the TCP solvers consume, with every skipped pose named with its reason.
//
// Centre correction (docs/vision.md): the ellipse a tilted disk projects to is not centred on
// the image of the disk's centre (Heikkila 2000). From each camera's conic (undistorted,
// normalised coordinates) the two possible supporting planes give two candidate true centres;
// the pair whose plane normals agree between the two cameras is the real one
// (ChooseDiskPosesByStereo). A sphere's outline gives its centre's image directly
// (SphereCentreFromConic), with no ambiguity and no diameter needed.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/sim/marker.h"
#include "tcpcal/vision/target_detector.h"

namespace tcpcal {

struct ImageDatasetOptions {
  // Overrides dataset.json's "pose_format" (a PoseFileFormat name); default "abb".
  std::optional<std::string> pose_format;
  // Overrides dataset.json's marker: its type and physical diameter (mm).
  std::optional<MarkerType> marker_type;
  std::optional<double> marker_diameter_mm;
  // Correct the perspective bias of each centre. Off: the raw ellipse centres are used (for
  // comparisons; biased by up to ~0.4 px at 30-50 deg tilt at the paper's geometry).
  bool correct_bias = true;
  // For the `joints` pose format: the robot whose nominal FK turns joints into flange poses.
  const SerialChain* robot = nullptr;
  // Detector settings (the ROI, expected size and the camera are set per image).
  TargetDetectorOptions detector;
  // Margin around the target kept as a crop for the report, px.
  int crop_margin_px = 12;
  // Called after each pose with (poses done, poses in all): a progress bar on a TTY.
  std::function<void(int, int)> progress;
  void Check() const;
};

// What one camera saw at one pose.
struct CameraDetection {
  bool found = false;
  CircularTarget target;                                     // valid when found
  Eigen::Vector2d raw_center_px = Eigen::Vector2d::Zero();   // ellipse centre (image pixels)
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();       // bias-corrected (or raw) centre
  Eigen::Matrix2d covariance_px2 = Eigen::Matrix2d::Zero();  // of center_px
  cv::Mat crop;           // the image around the target (CV_8UC1), for the report
  cv::Point crop_origin;  // pixel of crop(0, 0) in the image
  std::string message;    // why not found, when !found
};

struct DatasetPose {
  RobotPose pose;
  CameraDetection left;
  CameraDetection right;
  // Angle between the disk's normal and the left camera's line of sight (deg), from the
  // chosen candidate plane; NaN for a sphere or when not found.
  double tilt_deg = 0.0;
  // Empty when the pose is usable; else why it was skipped ("left/o03.png: no target found").
  std::string skip_reason;
  bool used() const { return skip_reason.empty(); }
};

struct ImageDataset {
  std::filesystem::path dir;
  StereoRig rig;
  Marker marker;
  std::string pose_format;  // the PoseFileFormat name used
  std::vector<DatasetPose> poses;
  // What loading had to decide or assume ("image size taken from the images: 1280x1024").
  std::vector<std::string> notes;

  // The usable poses as solver input: centres and their 4x4 covariance (left, right).
  std::vector<PixelSample> Samples() const;
  std::vector<std::string> SkippedPoses() const;  // "id: reason"
};

// Reads and detects a dataset folder. Throws InputError (naming the file and key) for a
// missing folder, rig.yaml or pose file, malformed dataset.json, a bad pose file. Images that
// are missing, unreadable or show no or two targets do not throw: their pose is skipped with
// its reason.
ImageDataset LoadImageDataset(const std::filesystem::path& dir,
                              const ImageDatasetOptions& options = {});

}  // namespace tcpcal
