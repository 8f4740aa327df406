// The tool's targets measured in one stereo pair of images: detected in each image
// (target_detector.h), named (which ellipse is which declared target), checked across the two
// cameras, and with each centre corrected for the perspective bias (circle_pose.h), giving the
// centres and their covariances the solvers consume (docs/vision.md).
//
// Centre correction: the ellipse a tilted disk projects to is not centred on the image of the
// disk's centre (Heikkila 2000). From each camera's conic (undistorted, normalised coordinates)
// the two possible supporting planes give two candidate true centres; the pair whose plane
// normals agree between the two cameras is the real one (ChooseDiskPosesByStereo). A sphere's
// outline gives its centre's image directly (SphereCentreFromConic), with no ambiguity and no
// diameter needed.
//
// Several targets (docs/vision.md, "Several targets"): every target is detected in each image and
// named by size: the k-th largest image ellipse is the target with the k-th largest declared
// diameter. Declared diameters closer than min_diameter_difference cannot be told apart (every
// pair is refused, named). When an image shows another count than declared (a target hidden, a
// reflection), each declared target is instead the one left/right pair of ellipses whose
// triangulated distance makes it the declared size; a target no single pair matches is left
// out. Each named target is then checked across the cameras: triangulated, its distance must
// agree with the distance its ellipse implies for the declared diameter, within
// max_diameter_mismatch (a wrong pairing or a wrong declaration shows as a wrong size); a target
// that fails is left out. The first target is the TCP target.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/tool/tool_target.h"
#include "tcpcal/vision/target_detector.h"

namespace tcpcal {

struct StereoTargetOptions {
  // Correct the perspective bias of each centre. Off: the raw ellipse centres are used (for
  // comparisons; biased by up to ~0.4 px at 30-50 deg tilt at the paper's geometry).
  bool correct_bias = true;
  // Detector settings (the camera is set per image).
  TargetDetectorOptions detector;
  // Several targets: two declared diameters must differ by at least this fraction of the
  // larger one to be told apart by apparent size (at the paper's geometry the targets' distances
  // to a camera differ by up to ~8 %, so their image sizes do too).
  double min_diameter_difference = 0.15;
  // Several targets: a named target's diameter measured from its triangulated distance and its
  // left ellipse may differ from the declared one by this fraction; beyond, the target is left
  // out (wrong pairing or identity). Measured error on the 3-disk simulation: below 1 %
  // (docs/vision.md).
  double max_diameter_mismatch = 0.07;
  // Margin around the target kept as a crop for the report, px.
  int crop_margin_px = 12;
  void Check() const;
};

// What one camera saw of one target.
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

// One declared target in one stereo pair.
struct TargetDetection {
  std::string target_id;  // ToolTarget::id
  CameraDetection left;
  CameraDetection right;
  // Angle between the disk's normal and the left camera's line of sight (deg), from the chosen
  // candidate plane; NaN for a sphere or when not measured.
  double tilt_deg = std::numeric_limits<double>::quiet_NaN();
  // The disk's normal in the sensor (left camera) frame, unit, pointing from the disk towards
  // the cameras (its bright front side): the stereo-chosen supporting planes of both cameras,
  // averaged in the sensor frame. Set when the bias was corrected for a disk.
  std::optional<Eigen::Vector3d> normal_in_sensor;
  // Several targets: the diameter implied by the triangulated distance and the left ellipse
  // (mm), the identity check; NaN when not measured.
  double measured_diameter_mm = std::numeric_limits<double>::quiet_NaN();
  // Empty when both centres are usable; else why this target is left out of this pair.
  std::string skip_reason;
  bool used() const { return skip_reason.empty(); }
};

// Every declared target of one stereo pair, in the declared order.
struct StereoTargetMeasurement {
  std::vector<TargetDetection> targets;
  // Empty when at least the pair is usable; else why no target of it is ("left/o03.png: no
  // target found").
  std::string skip_reason;
  bool used() const { return skip_reason.empty(); }
};

// Detects, names, checks and corrects the declared targets in one pair of images of the rig's
// cameras (CV_8UC1; the caller checked their sizes). image_name names the images in messages
// ("o03.png" gives "left/o03.png: ..."). A target that cannot be measured is named with its
// reason, never dropped; with one declared target the pair is unusable exactly when it is.
StereoTargetMeasurement MeasureStereoTargets(const cv::Mat& left, const cv::Mat& right,
                                             const StereoRig& rig,
                                             const std::vector<ToolTarget>& targets,
                                             const StereoTargetOptions& options,
                                             const std::string& image_name);

// Empty when every pair of declared diameters differs by at least min_difference (of the
// larger); else the pair that does not, in words.
std::string TooSimilarDiameters(const std::vector<ToolTarget>& targets, double min_difference);

}  // namespace tcpcal
