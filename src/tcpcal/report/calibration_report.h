// The HTML report of a TCP calibration: one self-contained file a cell engineer opens in any
// browser (inline CSS, inline SVG charts, the target crops as base64 PNG data: URIs; no network,
// no JavaScript). docs/report.md explains every section and how to read it.
//
// Sections, top to bottom: the PASS/FAILED banner (when a quality gate result is given); the
// TCP (translation of flange_from_tool, mm) with its 1-sigma per axis and the 95 % radius
// (TcpEstimate::tcp_95_radius_mm); warnings; the controllers' tool data; the method comparison
// (when several estimates are given); the per-pose reprojection residuals of both cameras
// (bars of |measured - predicted| and a scatter of the (du, dv) vectors, px); the 3-D residuals
// (triangulated measurement - predicted TCP in the sensor frame, mm); the pose table (kind,
// tilts, residuals, chi-square, rejected/skipped with why); the target crops with the fitted
// ellipse, the detected and the corrected centre drawn over them; the inputs (rig, versions,
// files and digests, timestamps).
//
// The residuals are recomputed here from the estimate (ComputePoseFits), with the solvers'
// measurement model (calib/measurement_model.h, paper eq. 3), so every method gets the same
// per-camera pixel and 3-D residuals whatever its own residual unit.
//
// The output is also well-formed XML (XHTML-compatible: every element closed, attributes quoted,
// only XML entities), and all text from the inputs is escaped.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/sim/trajectory.h"
#include "tcpcal/util/status.h"
#include "tcpcal/vision/target_detector.h"

namespace tcpcal {

// One camera's view of the target in one pose.
struct ReportTargetView {
  // A crop of the image around the target (CV_8UC1 or CV_8UC3 BGR); empty: no image shown.
  cv::Mat crop;
  // Image pixel coordinates of the crop's pixel (0, 0) (OpenCV convention: integer coordinates
  // are pixel centres), i.e. the top-left corner of the cv::Rect it was cut with.
  Eigen::Vector2i crop_origin_px = Eigen::Vector2i::Zero();
  // The detection (ellipse, centre, quality) as DetectCircularTarget returned it; when its
  // `undistorted` is true the ellipse is mapped through the rig's camera before drawing.
  std::optional<CircularTarget> target;
  // The perspective-bias-corrected centre (image pixels) the solver measured; nullopt: the
  // detected centre target->center_px was used uncorrected.
  std::optional<Eigen::Vector2d> corrected_center_px;
  // Why this camera has no detection (e.g. "no target found"); empty when detected.
  std::string failure;
  // Every candidate the detector saw in this image, with its verdict and reason
  // (CameraDetection::candidates): those inside the crop are outlined, the target-like ones
  // labelled, each with its reason as the outline's tooltip. The accepted candidate with no
  // reason is the target itself, drawn as its fitted ellipse.
  std::vector<TargetCandidate> candidates;
  // The one-line account of how the target was chosen among them, shown under the crop.
  std::string identification;

  // The pixel the solver used: corrected_center_px, else target->center_px, else nullopt.
  std::optional<Eigen::Vector2d> MeasuredPx() const;
};

// A crop of `image` around the detected target (its ellipse's bounding box plus `margin` times
// the semi-major axis on every side, clipped to the image), with the detection and corrected
// centre filled in: what `tcpcal calibrate` passes per camera. The crop shares no memory with
// `image`.
ReportTargetView MakeReportTargetView(const cv::Mat& image, const CircularTarget& target,
                                      const std::optional<Eigen::Vector2d>& corrected_center_px,
                                      double margin = 1.2);

// One pose of the dataset, in dataset order, whether it was used, rejected or skipped.
struct ReportPose {
  std::string id;
  std::optional<PoseKind> kind;
  Rigid3 base_from_flange;  // as reported by the controller (mm)
  ReportTargetView left, right;
  // Why the pose never reached the solver (images missing/unreadable, no or two targets, ...);
  // empty when it was given to the solver. Rejections by the solver come from the estimate.
  std::string skip_reason;
};

// A tool definition ready to paste into one controller.
struct ToolDataSnippet {
  std::string controller;  // "ABB", "KUKA", "Fanuc UTOOL 1", ...
  std::string text;
};

struct ReportInputFile {
  std::string path;    // as the user gave it or relative to the dataset
  std::string digest;  // e.g. "sha256:3f2a..." (any text; shown verbatim)
};

struct ReportKeyValue {
  std::string key;
  std::string value;
};

// The outcome of the CLI's quality gate (e.g. --max-sigma-mm), shown as a banner.
struct QualityGateResult {
  bool passed = false;
  std::string criterion;  // e.g. "max TCP sigma <= 0.050 mm"
  std::string detail;     // e.g. "largest sigma 0.041 mm (z)"
};

struct CalibrationReport {
  std::string title = "TCP calibration";
  std::string dataset;  // the dataset folder or name
  // The rig the poses were measured with: the residuals and the ellipse drawing use it.
  StereoRig rig;
  // Every pose of the dataset, in order.
  std::vector<ReportPose> poses;
  // At least one. The first is the result (tool data, banner, charts); with several (--compare)
  // all appear in the comparison table.
  std::vector<TcpEstimate> estimates;
  // The true TCP of a simulated dataset (mm); adds "error vs truth" columns.
  std::optional<Eigen::Vector3d> gt_tcp_in_flange;
  // The tool's working axis in the flange frame (unit), for the tilt columns. Default: the
  // flange's z axis (a tool frame with identity rotation).
  Eigen::Vector3d tool_axis_in_flange = Eigen::Vector3d::UnitZ();
  // The pixel noise assumed (px), drawn as the reference line and 1/3-sigma circles.
  std::optional<double> sigma_px;
  std::optional<QualityGateResult> quality_gate;
  std::vector<ToolDataSnippet> tool_data;
  // The tool frame's orientation when several targets gave it: rows such as
  // {"frame", "full (3 targets)"}, {"rotation q_wxyz", "..."}, {"sigma of tool z", "0.009 deg"}.
  std::vector<ReportKeyValue> tool_frame;
  std::vector<std::string> warnings;       // the run's own; the estimates' are added automatically
  std::vector<ReportKeyValue> versions;    // e.g. {"tcpcal", "0.1.0"}, {"OpenCV", "4.6.0"}
  std::vector<ReportInputFile> inputs;     // files read, with digests
  std::vector<ReportKeyValue> timestamps;  // e.g. {"calibrated", "2026-12-14T02:40:00Z"}
  std::vector<ReportKeyValue> settings;    // e.g. {"--method", "ml"}, {"--sigma-px", "0.05"}

  // CHECKs at least one estimate, unique non-empty pose ids, a unit tool axis, sigma_px > 0.
  void Check() const;
};

// The fit of one pose under one estimate.
struct PoseFit {
  std::string id;
  enum class State { kUsed, kRejected, kSkipped, kNotInEstimate } state = State::kUsed;
  // measured - predicted, px, for each camera with a measurement (nullopt: none or the
  // prediction is behind a camera).
  std::optional<Eigen::Vector2d> residual_left_px, residual_right_px;
  // Triangulated measurement (TriangulateOptimal) - predicted TCP in the sensor frame, mm;
  // nullopt without both pixels or when triangulation fails.
  std::optional<Eigen::Vector3d> residual_mm;
  // From the estimate's PoseResidual (nullopt when the estimate does not list the pose).
  std::optional<double> chi2;
  int chi2_dof = 0;  // 4 for pixel residuals, 3 for mm
  // Angle of the tool axis to its direction in the first pose (deg), and to the line of sight
  // from each camera to the predicted TCP (deg; 0 = pointing straight at the camera).
  double tilt_from_first_deg = 0.0;
  std::optional<double> facing_left_deg, facing_right_deg;
};

// Residuals, chi-square and tilts of every pose (in report.poses order) under `estimate`.
// CHECKs report.Check().
std::vector<PoseFit> ComputePoseFits(const CalibrationReport& report, const TcpEstimate& estimate);

// The HTML document (UTF-8). CHECKs report.Check().
std::string RenderCalibrationReportHtml(const CalibrationReport& report);

// RenderCalibrationReportHtml written with WriteFileAtomically (InputError naming the path when
// it cannot be written).
void WriteCalibrationReport(const std::filesystem::path& path, const CalibrationReport& report);

}  // namespace tcpcal
