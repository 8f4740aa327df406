// Detector of circular targets (printed disks, retro-reflective dots, spheres' outlines) in an
// 8-bit grey image, to a few hundredths of a pixel.
//
// Pipeline (docs/vision.md has the reasoning and measured figures):
//  1. Threshold the search region (the ROI hint, else the whole image) by Otsu's method or an
//     adaptive mean threshold; dark targets are handled by inverting the image first. With
//     Otsu, a second level splits the bright class again (threshold_levels), traced only near
//     the first level's blobs (in clutter, near its own). Specks are removed by a morphological
//     opening (opening_px; with Otsu one opening of the grey image serves both levels).
//  2. The outer boundary of every connected blob of the binary image, at every level of nesting
//     (a bright disk on a dark plate inside a bright background is a blob inside a hole inside a
//     blob; cv::findContours RETR_CCOMP lists all of them at its top level). Each is a
//     candidate, rejected with a reason when it is too small (< min_diameter_px across), too
//     large, touches the region's border, is not convex, is not elliptical (coarse fit
//     residual), lacks contrast or is saturated; every candidate and its verdict is kept
//     (TargetSearch::candidates).
//  3. Sub-pixel edge points: along the normals of the coarse ellipse, the intensity profile is
//     sampled (bilinear, 0.25 px steps); the edge is where the profile crosses the mid-level
//     between its two plateaus, by a straight-line fit over the profile's steep central part.
//     The mid-level crossing of a step blurred by any symmetric point-spread function is the
//     step itself, so the estimator is unbiased for any blur width (a gradient-peak estimator
//     is too, but its parabola interpolation is phase-biased at 0.7 px blur).
//  4. When a camera is given, edge points are undistorted (Camera::Undistort) into ideal pinhole
//     pixels u = K x_n; the perspective image of a circle is an exact conic only there.
//  5. Direct least-squares ellipse fit (Halir-Flusser), then geometric (Sampson) refinement
//     with outlier rejection (ellipse.h), which gives the centre covariance. Steps 3-5 run
//     twice, the second time along the normals of the first fit (which only places those
//     profiles, so its refinement stops at a loose minimum).
//
// The result's ellipse centre is the centre of the fitted ellipse: for a tilted disk it is NOT
// the image of the disk's centre (perspective bias; circle_pose.h corrects it).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/camera/camera.h"
#include "tcpcal/util/status.h"
#include "tcpcal/vision/ellipse.h"

namespace tcpcal {

enum class TargetPolarity {
  kBright,  // bright target on a darker background
  kDark,    // dark target on a lighter background
};

enum class ThresholdMethod {
  kOtsu,      // one global Otsu threshold over the search region
  kAdaptive,  // local mean over adaptive_block_px plus adaptive_offset_dn (uneven lighting)
};

struct TargetDetectorOptions {
  TargetPolarity polarity = TargetPolarity::kBright;
  ThresholdMethod threshold = ThresholdMethod::kOtsu;
  // Side of the adaptive threshold's window (px, odd, >= 3); should exceed the target diameter.
  int adaptive_block_px = 151;
  // A pixel is foreground when it exceeds the local mean by this (DN), adaptive only.
  double adaptive_offset_dn = 10.0;
  // Search region (pixels). Only this rectangle is thresholded and searched, which makes the
  // detector fast; edge profiles may read a few pixels beyond it. Clipped to the image.
  std::optional<cv::Rect> roi;
  // Candidates smaller than this across (minor axis of the blob's ellipse, px) are rejected;
  // below ~8 px the edge has too few points for 0.02 px (docs/vision.md).
  double min_diameter_px = 8.0;
  double max_diameter_px = 0.0;  // px across the major axis; 0 = no limit
  // Otsu only: 1 = one threshold; 2 = also Otsu's split of the pixels above it, whose blobs
  // are candidates too unless a first-level candidate is the same blob (a bright disk straight
  // on clutter as bright as the first level merges with it there). Clean scenes give the same
  // targets either way.
  int threshold_levels = 2;
  // true: blobs at every level of nesting are candidates (a target on a dark plate inside a
  // brighter background); false: only the outermost blobs (the detector before nesting, kept
  // for comparisons). Clean scenes give the same candidates either way.
  bool nested_blobs = true;
  // Blobs of fewer pixels are threshold noise and are dropped without a message.
  int min_blob_area_px = 12;
  // Each binary image is opened (eroded, then dilated) with a square of this side (px) before
  // its blobs are traced; 1 = not. Texture and noise leave thousands of specks and one-pixel
  // threads in a cluttered scene's binary image (8,000 contours in bench/speed_bench's
  // cluttered frame, 550 after the opening), and tracing them was most of the detection time;
  // no target is among them (min_diameter_px). The contour is only the coarse start of the
  // edge-profile refinement, which reads the grey image.
  int opening_px = 3;
  double min_contrast_dn = 20.0;  // foreground minus background level, DN
  double min_convexity = 0.9;     // blob area / convex hull area
  // RMS distance of the blob contour to its coarse ellipse (px): rejects non-elliptical blobs.
  double max_coarse_residual_px = 1.0;
  // A target with more than this fraction of its inner pixels at 255 (bright) or 0 (dark) is
  // saturated: the clipped edge profiles would move the mid-level, hence the edge.
  double max_saturated_fraction = 0.01;
  // Expected target (used to pick one of several, and to rank): centre and diameter in px.
  std::optional<Eigen::Vector2d> expected_center_px;
  double expected_diameter_px = 0.0;  // 0 = not given

  // Edge points.
  double edge_spacing_px = 1.0;  // arc length between edge profiles along the ellipse
  // Half length of each profile (px). 0 = automatic: 3.5 px, capped at 0.45 of the minor
  // semi-axis so the inner plateau stays on the target.
  double profile_half_length_px = 0.0;
  double profile_step_px = 0.25;  // sampling step along the profile

  EllipseFitOptions fit = {
      .max_iterations = 50, .outlier_sigma = 3.0, .min_outlier_threshold = 0.1, .max_rounds = 5};
  UndistortOptions undistort;
  void Check() const;
};

struct TargetQuality {
  double edge_rms_px = 0.0;         // RMS geometric residual of the inlier edge points
  double contrast_dn = 0.0;         // |foreground - background|, median over the edge profiles
  double foreground_dn = 0.0;       // target level (DN, in the original image)
  double background_dn = 0.0;       // background level (DN)
  int num_edge_points = 0;          // inliers of the final fit
  int num_outliers = 0;             // edge points the robust fit rejected
  double saturated_fraction = 0.0;  // see TargetDetectorOptions::max_saturated_fraction
  // Edge sharpness (focus): the median over the edge profiles of the distance between the 10 %
  // and 90 % levels of the step (px). A Gaussian blur of sigma gives 2.56 sigma; with no blur
  // the pixel's own area gives ~0.8 px. NaN when no profile was long enough to see both levels.
  double edge_width_px = 0.0;
};

struct CircularTarget {
  // True when a camera was given: conic, ellipse and covariance are then in undistorted pixel
  // coordinates (ideal pinhole with the camera's K; NormalizedConic() maps them to normalised
  // ones). Otherwise they are in raw image pixels.
  bool undistorted = false;
  Eigen::Matrix3d conic = Eigen::Matrix3d::Zero();  // NormalizeConic() scaling
  Ellipse ellipse;
  // Covariance of ellipse.center (px^2), from the fit's Jacobian and residuals.
  Eigen::Matrix2d center_covariance_px2 = Eigen::Matrix2d::Zero();
  // The ellipse centre in the image (distorted pixels): ellipse.center mapped through the
  // camera's distortion when `undistorted`, else ellipse.center itself.
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
  TargetQuality quality;
};

// Why a candidate blob is or is not a target.
enum class CandidateVerdict {
  kAccepted,       // a target: in TargetSearch::targets
  kTouchesBorder,  // cut by the image or ROI border
  kTooSmall,       // < min_diameter_px across
  kTooLarge,       // > max_diameter_px across
  kNotConvex,      // area / hull area < min_convexity
  kNotElliptical,  // contour residual to its ellipse > max_coarse_residual_px
  kLowContrast,    // inside minus around < min_contrast_dn
  kSaturated,      // > max_saturated_fraction of its pixels clipped
  kNoEdge,         // the sub-pixel edge could not be measured or fitted
  // Passed every image test but not refined: the caller's screen of the coarse ellipses
  // (TargetCandidateSearch::Refine) found it cannot be a declared target.
  kScreened,
};
// "accepted", "touches_border", "too_small", "too_large", "not_convex", "not_elliptical",
// "low_contrast", "saturated", "no_edge", "screened" (the JSON spelling).
const char* CandidateVerdictName(CandidateVerdict verdict);

// One blob of the thresholded image and what the detector made of it.
struct TargetCandidate {
  // Centre and axes (full lengths) of the blob's coarse ellipse, image pixels.
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
  double major_px = 0.0;
  double minor_px = 0.0;
  double angle_rad = 0.0;  // of the major axis from the image's u axis
  // Mean inside minus mean of a ring around it (DN), and the clipped fraction; NaN when the
  // candidate was rejected before they were measured (border, size, not convex, not
  // elliptical: the shape tests come first).
  double contrast_dn = 0.0;
  double saturated_fraction = 0.0;
  CandidateVerdict verdict = CandidateVerdict::kAccepted;
  std::string reason;  // one line naming the candidate; empty when accepted
  int target = -1;     // index into TargetSearch::targets when accepted
};

// How every verdict names a candidate: "candidate at (u, v) (n px across)", its coarse centre
// with one decimal and its major axis rounded to a pixel.
std::string CandidateLabel(const Eigen::Vector2d& center_px, double major_px);

// Everything one search found.
struct TargetSearch {
  std::vector<CircularTarget> targets;      // accepted, largest first
  std::vector<TargetCandidate> candidates;  // every candidate, largest blob first
  // OK when targets is not empty; else the error DetectCircularTargets returns.
  Status status;
};

// Thresholds, lists every candidate with its verdict and refines the accepted ones.
// camera: nullptr fits in raw pixels. image: CV_8UC1 (CHECKed).
TargetSearch SearchCircularTargets(const cv::Mat& image, const Camera* camera,
                                   const TargetDetectorOptions& options);

// The detector's two stages apart; SearchCircularTargets is both, refining every candidate that
// passes the image tests. The constructor thresholds the image and lists every candidate with
// its coarse ellipse and the verdict of the image tests (steps 1-2 of the file comment; an
// accepted one is not refined yet, its target -1). Refine measures the sub-pixel edge of the
// accepted candidates the caller keeps (steps 3-5) and marks the others kScreened. The
// refinement is most of the detection time in a cluttered scene, where most candidates are
// distractors (screw and bolt heads): a caller that can tell them from their coarse ellipses
// saves it (stereo_target_measurement.h screens them by their stereo depth and size).
class TargetCandidateSearch {
 public:
  // image: CV_8UC1 (CHECKed); it must outlive this object, whose Refine reads its pixels.
  // camera: nullptr fits in raw pixels; else it must outlive this object too.
  TargetCandidateSearch(const cv::Mat& image, const Camera* camera,
                        const TargetDetectorOptions& options);
  ~TargetCandidateSearch();
  TargetCandidateSearch(const TargetCandidateSearch&) = delete;
  TargetCandidateSearch& operator=(const TargetCandidateSearch&) = delete;

  // Every candidate, largest blob first, as TargetSearch::candidates will list them.
  const std::vector<TargetCandidate>& candidates() const;
  // Not OK when there is nothing to search (the ROI outside the image, a uniform region); Refine
  // then returns it.
  const Status& status() const;
  // screened: empty (refine every accepted candidate) or one entry per candidate; a non-empty
  // entry for an accepted candidate is the one-line reason it is not refined, and its verdict
  // becomes kScreened. When every target-like candidate is screened out, the status is
  // kNotFound with the first one's reason.
  TargetSearch Refine(const std::vector<std::string>& screened = {}) const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// All targets that pass the filters, largest first. When none passes: kNotFound (nothing
// target-like), or the reason the most target-like candidate was rejected: kOutOfRange
// (touches the image or ROI border), kFailedCheck (saturated, too small, too large, low
// contrast, not convex or not elliptical) — the message gives its position and size.
// camera: nullptr fits in raw pixels. image: CV_8UC1 (CHECKed).
StatusOr<std::vector<CircularTarget>> DetectCircularTargets(const cv::Mat& image,
                                                            const Camera* camera,
                                                            const TargetDetectorOptions& options);

// Exactly one target expected. Several accepted → the one nearest the expected centre and
// diameter when options give them, else kFailedCheck naming every target found.
StatusOr<CircularTarget> DetectCircularTarget(const cv::Mat& image, const Camera* camera,
                                              const TargetDetectorOptions& options);

}  // namespace tcpcal
