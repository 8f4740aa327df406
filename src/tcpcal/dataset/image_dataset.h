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
//
// Several targets (dataset.json `targets` with more than one, issue G; docs/vision.md, "Several
// targets"): every target is detected in each image and named by size: the k-th largest image
// ellipse is the target with the k-th largest declared diameter. Declared diameters closer than
// ImageDatasetOptions::min_diameter_difference cannot be told apart (every pose is skipped,
// named). When an image shows another count than declared (a target hidden, a reflection), each
// declared target is instead the one left/right pair of ellipses whose triangulated distance
// makes it the declared size; a target no single pair matches is left out of that pose only.
// Each named target is then checked across the cameras: triangulated, its distance must agree
// with the distance its ellipse implies for the declared diameter, within
// max_diameter_mismatch (a wrong pairing or a wrong declaration shows as a wrong size); a
// target that fails is left out of that pose only. The first target is the TCP target:
// Samples() gives it alone, exactly as for a one-target dataset; ToolSamples() gives every
// target.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/calib/tool_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/sim/marker.h"
#include "tcpcal/vision/target_detector.h"

namespace tcpcal {

struct ImageDatasetOptions {
  // Overrides dataset.json's "pose_format" (a PoseFileFormat name); default "abb".
  std::optional<std::string> pose_format;
  // Overrides dataset.json's marker (the first, TCP target): its type and physical diameter (mm).
  std::optional<MarkerType> marker_type;
  std::optional<double> marker_diameter_mm;
  // Correct the perspective bias of each centre. Off: the raw ellipse centres are used (for
  // comparisons; biased by up to ~0.4 px at 30-50 deg tilt at the paper's geometry).
  bool correct_bias = true;
  // For the `joints` pose format: the robot whose nominal FK turns joints into flange poses.
  const SerialChain* robot = nullptr;
  // Detector settings (the ROI, expected size and the camera are set per image).
  TargetDetectorOptions detector;
  // Several targets: two declared diameters must differ by at least this fraction of the
  // larger one to be told apart by apparent size (at the paper's geometry the targets' distances
  // to a camera differ by up to ~8 %, so their image sizes do too).
  double min_diameter_difference = 0.15;
  // Several targets: a named target's diameter measured from its triangulated distance and its
  // left ellipse may differ from the declared one by this fraction; beyond, the target is left
  // out of the pose (wrong pairing or identity). Measured error on the 3-disk simulation:
  // below 1 % (docs/vision.md).
  double max_diameter_mismatch = 0.07;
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

// One declared target at one pose: its detection in both images, named (multi-target datasets)
// or the only one.
struct TargetDetection {
  std::string target_id;  // Marker::id
  CameraDetection left;
  CameraDetection right;
  // As DatasetPose::tilt_deg and normal_in_sensor, for this target.
  double tilt_deg = std::numeric_limits<double>::quiet_NaN();
  std::optional<Eigen::Vector3d> normal_in_sensor;
  // Several targets: the diameter implied by the triangulated distance and the left ellipse
  // (mm), the identity check; NaN when not measured.
  double measured_diameter_mm = std::numeric_limits<double>::quiet_NaN();
  // Empty when both centres are usable; else why this target is left out at this pose.
  std::string skip_reason;
  bool used() const { return skip_reason.empty(); }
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
  // Empty when the pose is usable; else why it was skipped ("left/o03.png: no target found").
  std::string skip_reason;
  bool used() const { return skip_reason.empty(); }
};

struct ImageDataset {
  std::filesystem::path dir;
  StereoRig rig;
  Marker marker;                // the TCP target: targets[0]
  std::vector<Marker> targets;  // every declared target (dataset.json `targets`)
  std::string pose_format;      // the PoseFileFormat name used
  std::vector<DatasetPose> poses;
  // What loading had to decide or assume ("image size taken from the images: 1280x1024").
  std::vector<std::string> notes;

  // The usable poses as solver input: centres and their 4x4 covariance (left, right).
  // Unchanged by other targets: a pose is in it when the TCP target is usable.
  std::vector<PixelSample> Samples() const;
  // The usable poses with every usable target, for the tool-frame calibration (calib/
  // tool_sample.h); a pose with no usable target is left out.
  std::vector<ToolPixelSample> ToolSamples() const;
  // The declared targets as the tool-frame calibration names them (id, centre in the tool).
  std::vector<ToolTarget> ToolTargets() const;
  std::vector<std::string> SkippedPoses() const;  // "id: reason"
};

// The targets a dataset folder's dataset.json declares (the default 6 mm disk without one), read
// without touching the images: for checking flags that name targets before minutes of
// detection. Throws InputError as LoadImageDataset does for a malformed dataset.json.
std::vector<Marker> DeclaredTargets(const std::filesystem::path& dir);

// Reads and detects a dataset folder. Throws InputError (naming the file and key) for a
// missing folder, rig.yaml or pose file, malformed dataset.json (a `targets` entry without id,
// type or diameter_mm, a duplicate id, a non-positive diameter, ...), a bad pose file. Images that
// are missing, unreadable or show no or two targets do not throw: their pose is skipped with
// its reason.
ImageDataset LoadImageDataset(const std::filesystem::path& dir,
                              const ImageDatasetOptions& options = {});

}  // namespace tcpcal
