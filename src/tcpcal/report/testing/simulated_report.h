// Test and example data for the report: a simulated cell (sim/Simulate, with images) run through
// the chain `tcpcal calibrate` runs — target detection in both images, perspective-bias
// correction of each centre, the TCP solvers — and put into a CalibrationReport. Header-only so
// that the report's unit test and its Chromium check (which also makes docs/report-screenshot.png)
// share it without it being part of the library.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "tcpcal/calib/linear_method.h"
#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/calib/paper_method.h"
#include "tcpcal/controller/tool_data.h"
#include "tcpcal/report/calibration_report.h"
#include "tcpcal/report/html.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/util/check.h"
#include "tcpcal/vision/circle_pose.h"
#include "tcpcal/vision/target_detector.h"

namespace tcpcal::testing {

struct SimulatedReportOptions {
  std::uint64_t seed = 1;
  int num_translations = 6;  // the paper's 6 + 6 by default
  int num_orientations = 6;
  double sigma_px = 0.05;        // pixel noise assumed by the solvers
  double robot_sigma_mm = 0.02;  // the simulator's default repeatability
  double robot_sigma_deg = 0.002;
  // This pose's measured left pixel is moved by outlier_shift_px (a blunder the ML rejects);
  // empty: none.
  std::string outlier_pose;
  Eigen::Vector2d outlier_shift_px = Eigen::Vector2d(2.0, -1.5);
  // Run paper and linear too (the --compare table).
  bool compare = true;
  // Append a pose whose images are "missing" (skipped with this id and reason); empty: none.
  std::string skipped_pose_id;
};

// Detection and bias correction of one image (the disk's two candidate poses resolved by the
// stereo pair). CHECKs that the target is found: the simulated images always show it.
inline void DetectAndCorrect(const StereoRig& rig, const cv::Mat& left, const cv::Mat& right,
                             const Eigen::Vector2d& expected_left,
                             const Eigen::Vector2d& expected_right, double radius_mm,
                             ReportTargetView* left_view, ReportTargetView* right_view) {
  auto detect = [](const cv::Mat& image, const Camera& camera, const Eigen::Vector2d& expected) {
    TargetDetectorOptions options;
    constexpr int kHalf = 90;  // px, the ROI a calibrate run would take around the expectation
    options.roi = cv::Rect(static_cast<int>(expected.x()) - kHalf,
                           static_cast<int>(expected.y()) - kHalf, 2 * kHalf, 2 * kHalf);
    StatusOr<CircularTarget> found = DetectCircularTarget(image, &camera, options);
    TCPCAL_CHECK_MSG(found.ok(), found.status().ToString());
    return *found;
  };
  const CircularTarget l = detect(left, rig.left, expected_left);
  const CircularTarget r = detect(right, rig.right, expected_right);
  const auto left_poses = DiskPosesFromConic(NormalizedConic(l.conic, rig.left), radius_mm);
  const auto right_poses = DiskPosesFromConic(NormalizedConic(r.conic, rig.right), radius_mm);
  TCPCAL_CHECK(left_poses.ok() && right_poses.ok());
  const StereoDiskChoice choice =
      ChooseDiskPosesByStereo(*left_poses, *right_poses, rig.right_from_left);
  *left_view = MakeReportTargetView(
      left, l, PixelFromNormalized(rig.left, (*left_poses)[choice.left].center_xn), 0.6);
  *right_view = MakeReportTargetView(
      right, r, PixelFromNormalized(rig.right, (*right_poses)[choice.right].center_xn), 0.6);
}

inline CalibrationReport MakeSimulatedReport(const SimulatedReportOptions& options) {
  SimulationOptions sim;
  sim.seed = options.seed;
  sim.trajectory.num_translations = options.num_translations;
  sim.trajectory.num_orientations = options.num_orientations;
  const StatusOr<SimulatedDataset> dataset = Simulate(sim);
  TCPCAL_CHECK_MSG(dataset.ok(), dataset.status().ToString());
  const Cell& cell = dataset->cell;
  const double radius_mm = 0.5 * cell.markers.front().diameter_mm;

  CalibrationReport report;
  report.dataset = "simulated paper-2015 cell, seed " + std::to_string(options.seed);
  report.rig = cell.rig;
  report.gt_tcp_in_flange = cell.gt_flange_from_tool.translation;
  report.sigma_px = options.sigma_px;
  std::vector<PixelSample> samples;
  for (const SimulatedPose& pose : dataset->poses) {
    ReportPose rp;
    rp.id = pose.id;
    rp.kind = pose.kind;
    rp.base_from_flange = pose.base_from_flange;
    DetectAndCorrect(cell.rig, pose.left_image, pose.right_image, pose.gt_uv_left, pose.gt_uv_right,
                     radius_mm, &rp.left, &rp.right);
    if (pose.id == options.outlier_pose) {
      *rp.left.corrected_center_px += options.outlier_shift_px;
    }
    PixelSample sample;
    sample.id = pose.id;
    sample.base_from_flange = pose.base_from_flange;
    sample.kind = pose.kind;
    sample.uv_left = *rp.left.MeasuredPx();
    sample.uv_right = *rp.right.MeasuredPx();
    samples.push_back(sample);
    report.poses.push_back(std::move(rp));
  }
  if (!options.skipped_pose_id.empty()) {
    ReportPose skipped;
    skipped.id = options.skipped_pose_id;
    skipped.skip_reason = "left/" + options.skipped_pose_id + ".png: missing file";
    skipped.left.failure = "missing file";
    skipped.right.failure = "not read";
    skipped.base_from_flange = dataset->poses.front().base_from_flange;
    report.poses.push_back(skipped);
  }

  NoiseModel noise;
  noise.sigma_px = options.sigma_px;
  noise.robot_sigma_mm = options.robot_sigma_mm;
  noise.robot_sigma_deg = options.robot_sigma_deg;
  StatusOr<TcpEstimate> ml = EstimateTcpMaximumLikelihood(cell.rig, samples, noise);
  TCPCAL_CHECK_MSG(ml.ok(), ml.status().ToString());
  report.estimates.push_back(*ml);
  if (options.compare) {
    StatusOr<TcpEstimate> paper = EstimateTcpPaper(cell.rig, samples, noise);
    TCPCAL_CHECK_MSG(paper.ok(), paper.status().ToString());
    StatusOr<TcpEstimate> linear = EstimateTcpLinear(cell.rig, samples, noise);
    TCPCAL_CHECK_MSG(linear.ok(), linear.status().ToString());
    report.estimates.push_back(*paper);
    report.estimates.push_back(*linear);
  }

  const ToolData tool = FormatToolData(Rigid3::Translation(ml->tcp_in_flange));
  report.tool_data = {{"ABB (RAPID)", tool.abb},
                      {"KUKA (KRL)", tool.kuka},
                      {"Fanuc UTOOL " + std::to_string(tool.fanuc_utool_number), tool.fanuc},
                      {"Yaskawa tool " + std::to_string(tool.yaskawa_tool_number), tool.yaskawa},
                      {"Universal Robots (URScript, metres)", tool.ur}};
  const double worst_sigma = ml->tcp_sigma_mm.maxCoeff();
  report.quality_gate =
      QualityGateResult{worst_sigma <= 0.06, "max TCP \xCF\x83 \xE2\x89\xA4 0.060 mm",
                        "largest \xCF\x83 " + FormatFixed(worst_sigma, 4) + " mm"};
  report.versions = {{"tcpcal", "0.1.0"}, {"OpenCV", CV_VERSION}};
  report.settings = {{"--method", "ml"},
                     {"--compare", options.compare ? "yes" : "no"},
                     {"--sigma-px", FormatFixed(options.sigma_px, 3)},
                     {"--robot-sigma-mm", FormatFixed(options.robot_sigma_mm, 3)}};
  report.timestamps = {{"calibrated", "2026-12-14T03:00:00Z"}};
  report.inputs = {{"rig.yaml", "sha256:(simulated, not read from disk)"},
                   {"poses.csv", "sha256:(simulated, not read from disk)"}};
  return report;
}

}  // namespace tcpcal::testing
