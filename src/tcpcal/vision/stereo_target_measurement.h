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
//
// Identification (docs/vision.md, "Cluttered scenes"). When an image holds other candidates
// than the declared targets (screw heads, bolt heads, round parts, glints), each declared target
// is chosen from every left/right pair of accepted candidates by evidence, strongest first, and
// the evidence that left exactly one pair is recorded (IdentificationEvidence):
//  1. stereo: the pair's ellipse centres lie on each other's epipolar lines (distance <=
//     max_epipolar_px + epipolar_sigmas * sigma, sigma from both centre covariances) and
//     triangulate in front of both cameras inside the working volume: a depth (left camera z)
//     within [min_depth_fraction, max_depth_fraction] of the depth at which the two optical axes
//     pass closest (the rig's working distance), or only in front of both when they do not
//     converge in front of the cameras;
//  2. metric size: the 3-D diameter from each camera's conic and the triangulated distance is
//     the declared one within max_diameter_mismatch (screws 2.5 mm are not a 6 mm disk);
//  3. normals (disks): the two cameras' supporting-plane normals agree within
//     max_normal_disagreement_deg (ChooseDiskPosesByStereo);
//  4. prediction: when StereoTargetOptions::predictions gives where a target should image in a
//     camera (from the robot's poses after a first solve), a pair outside prediction_sigmas of
//     it is refused;
//  5. tool geometry (several targets): the chosen pairs' 3-D distances must be the tool's
//     (ToolTarget::p_in_tool) within max_tool_distance_mismatch_mm; among the assignments that
//     are, the ones naming the most of the targets the robot predicted win, then those naming
//     the most targets, and a target they name differently is refused.
// A target with no pair left is not found; one with several that no evidence tells apart is
// ambiguous and left out, never picked. Before the refinement, the stereo screen keeps the
// candidates no declared target can be out of it (docs/vision.md, "The stereo screen"): in a
// pair with more target-like candidates than declared targets, a candidate is refined only when
// its coarse ellipse (TargetCandidateSearch) passes loose versions of checks 1 and 2 with some
// candidate of the other image; the others get the verdict kScreened and count in the account
// with the stage that refused them. It changes no choice, only the time. Each camera gets a
// one-line account of its candidates (CameraDetection::identification).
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

// Where a target is expected in one camera's image (image pixels), with its uncertainty.
struct PredictedImage {
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance_px2 = Eigen::Matrix2d::Identity();  // of center_px, px^2
};

// A declared target's predicted images; either camera may be missing.
struct TargetPrediction {
  std::string target_id;  // ToolTarget::id
  std::optional<PredictedImage> left;
  std::optional<PredictedImage> right;
};

// Which evidence chose a target's left/right pair (file comment).
enum class IdentificationEvidence {
  kNone,           // not chosen: TargetDetection::skip_reason says why
  kOnlyCandidate,  // one target declared and one candidate in each image: nothing to choose
  kImageSize,      // several targets, as many candidates as targets: named by size order
  kStereo,         // the only pair on each other's epipolar lines inside the working volume
  kMetricSize,     // the only stereo pair of the declared 3-D diameter
  kNormals,        // the only such pair whose two disk normals agree
  kPrediction,     // the only such pair inside the predicted image region
  kToolGeometry,   // the only assignment with the tool's distances between targets
};
// "none", "only_candidate", "image_size", "stereo", "metric_size", "normals", "prediction",
// "tool_geometry" (the JSON spelling).
const char* IdentificationEvidenceName(IdentificationEvidence evidence);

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
  // The crop kept for the report (CameraDetection::crop): the target and the target-like
  // candidates whose centres lie within report_context_radii of its semi-major axis (the screws
  // of its plate), plus crop_margin_px; where no target was found, every target-like candidate,
  // at most max_report_crop_px across.
  int crop_margin_px = 12;
  double report_context_radii = 4.5;
  int max_report_crop_px = 400;
  // Identification (file comment). Epipolar distance allowed beyond the centres' own noise:
  // the raw ellipse centres carry up to ~0.4 px of perspective bias each, and a rig
  // calibration is good to a few tenths of a pixel.
  double max_epipolar_px = 2.0;
  double epipolar_sigmas = 3.0;  // plus this many sigmas of the distance
  // Working volume: depth between these fractions of the optical axes' closest approach.
  double min_depth_fraction = 0.3;
  double max_depth_fraction = 3.0;
  // Angle allowed between the two cameras' disk normals (deg). On clean 6 mm disks at the
  // paper's geometry the agreement is a few degrees; a near-frontal disk's normal is poorly
  // determined, hence the margin.
  double max_normal_disagreement_deg = 30.0;
  // Tool geometry: a 3-D distance between two chosen targets may differ from the tool's by
  // this much (mm) plus max_tool_distance_fraction of it.
  double max_tool_distance_mismatch_mm = 1.0;
  double max_tool_distance_fraction = 0.05;
  // Predicted images (the seam for the pipeline's re-detection after a first solve); a pair
  // whose centre is farther than prediction_sigmas (Mahalanobis, with the prediction's and the
  // centre's covariances) from a prediction is refused for that target.
  std::vector<TargetPrediction> predictions;
  double prediction_sigmas = 4.0;
  // The stereo screen (file comment): in a pair with more target-like candidates than declared
  // targets, a candidate is refined only when its coarse ellipse has a partner in the other
  // image within max_epipolar_px + screen_epipolar_fraction of the larger major axis of its
  // epipolar line, inside the working volume, and both are there a declared target's size
  // within screen_size_tolerance. The coarse ellipse is the blob's (a few tenths of a pixel off
  // the edge, a few percent in size), hence tolerances several times the refined checks'; the
  // screws of 0.3-0.6 times the disk's diameter are screened out, most of the refinement time
  // in a cluttered scene (BENCHMARKS.md). false: every candidate is refined (for comparisons).
  bool screen_candidates = true;
  double screen_epipolar_fraction = 0.1;
  double screen_size_tolerance = 0.35;
  void Check() const;
};

// What one camera saw of one target.
struct CameraDetection {
  bool found = false;
  CircularTarget target;                                     // valid when found
  Eigen::Vector2d raw_center_px = Eigen::Vector2d::Zero();   // ellipse centre (image pixels)
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();       // bias-corrected (or raw) centre
  Eigen::Matrix2d covariance_px2 = Eigen::Matrix2d::Zero();  // of center_px
  // The image around the target and its neighbouring candidates, or around the target-like
  // candidates when none was found (CV_8UC1; StereoTargetOptions::crop_margin_px), for the
  // report; empty when there is nothing to show.
  cv::Mat crop;
  cv::Point crop_origin;  // pixel of crop(0, 0) in the image
  std::string message;    // why not found, when !found
  // Quality signals for the user: every blob the detector saw in this image, how many it
  // accepted as target-like, and the one-line account of how this target was chosen among
  // them ("left/o03.png: 5 candidates; 4 rejected as 2.4-2.6 mm across (declared 6 mm), 1
  // accepted"). Contrast, edge width (focus) and saturation are in target.quality.
  int num_candidates = 0;
  int num_accepted = 0;
  // Every candidate with the detector's verdict and reason; a refined candidate that
  // identification did not choose keeps the verdict kAccepted with a reason naming the check
  // that refused it ("refused by identification: 2.5 mm across (declared 6.0 mm)").
  std::vector<TargetCandidate> candidates;
  std::string identification;
};

// A left/right pair of candidates that passed every image check for a target.
struct CandidatePair {
  Eigen::Vector2d left_px = Eigen::Vector2d::Zero();  // ellipse centres (image pixels)
  Eigen::Vector2d right_px = Eigen::Vector2d::Zero();
  Eigen::Vector3d p_in_sensor = Eigen::Vector3d::Zero();  // triangulated (linear), mm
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
  // Which evidence chose this target's pair, and how it went, in words ("7 x 6 pairs: 6 on
  // epipolar lines, 1 of 6 mm across").
  IdentificationEvidence evidence = IdentificationEvidence::kNone;
  std::string evidence_text;
  // The chosen pair's epipolar distance (px, right image) and its sigma; NaN when not measured.
  double epipolar_px = std::numeric_limits<double>::quiet_NaN();
  double epipolar_sigma_px = std::numeric_limits<double>::quiet_NaN();
  // When the target is ambiguous (several pairs pass every check and nothing in the images tells
  // them apart): those pairs, for evidence from outside the images (the robot's consistency
  // across poses, calib/pose_consensus.h). Empty otherwise.
  std::vector<CandidatePair> tied_pairs;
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
