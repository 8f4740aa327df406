// Stereo rig calibration from views of a planar board (Zhang 2000, then a joint bundle
// adjustment as in OpenCV's stereoCalibrate and mrcal).
//
// 1. Initialisation: cv::calibrateCamera for each camera on its own (Zhang's closed form plus
//    OpenCV's refinement) gives intrinsics and left_from_board_i, right_from_board_i;
//    right_from_left starts at the chordal mean of right_from_board_i * board_from_left_i.
// 2. Joint refinement (Ceres, automatic differentiation through ProjectPinholeBrown): both
//    cameras' fx fy cx cy k1 k2 p1 p2 [k3], right_from_left and every left_from_board_i, minimising
//      sum_i,j |left(left_from_board_i * X_j) - u_ij|^2
//              + |right(right_from_left * left_from_board_i * X_j) - v_ij|^2.
//    The left camera is the sensor frame, so the problem has no gauge freedom.
// 3. Outlier views: a view whose RMS (the larger of its left and right RMS) exceeds
//    drop_factor x the median of that figure over the views in use is dropped and the solve
//    repeated, until none is dropped.
// 4. Uncertainty: covariance = s^2 (J^T J)^-1 at the optimum, with s^2 = sum r^2 / (m - n) the
//    residual variance per image coordinate (m residuals, n free parameters), so sigmas hold for
//    the noise actually present (a first-order, Gaussian-noise, unbiased-detector estimate).
// Units: px, mm, rad. Rotation uncertainty is of right_from_left's rotation vector (rad).
#pragma once

#include <Eigen/Core>
#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

#include "tcpcal/camera/camera.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/rig/board_spec.h"
#include "tcpcal/rig/stereo_board_views.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct RigCalibrationOptions {
  // Hold k3 at zero in both cameras (OpenCV's CALIB_FIX_K3). A 12 mm lens over a small field
  // cannot separate k3 from k1, k2; free it only for wide-angle lenses.
  bool fix_k3 = true;
  // A view is dropped when its RMS exceeds drop_factor x the median view RMS...
  double drop_factor = 3.0;
  // ...and also exceeds this, px: differences between views below it are noise, not outliers.
  double drop_min_rms_px = 0.1;
  // Fewer views than this (after dropping) cannot pin down two cameras: kDegenerate.
  int min_views = 6;
  // Ceres iterations per solve.
  int max_iterations = 200;
  void Check() const;
};

// Reprojection error of one stereo view at the solution (or, for a dropped view, when dropped).
struct RigViewError {
  std::string name;
  double left_rms_px = 0.0;      // RMS of the 2-D reprojection error over the view's left points
  double right_rms_px = 0.0;     // and right points
  double epipolar_rms_px = 0.0;  // symmetric epipolar distance (see RigCalibrationSummary)
  bool used = true;
  std::string drop_reason;  // why it was dropped; empty when used
};

struct RigCalibrationSummary {
  // The calibrated rig; image sizes from the input, name left empty for the caller.
  StereoRig rig;
  // 1-sigma of Camera::GetParams() (fx fy cx cy k1 k2 p1 p2 k3); 0 for held parameters.
  Camera::Params left_sigma = Camera::Params::Zero();
  Camera::Params right_sigma = Camera::Params::Zero();
  Eigen::Vector3d rotation_vector_rad = Eigen::Vector3d::Zero();  // of right_from_left
  Eigen::Vector3d rotation_vector_sigma_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation_sigma_mm = Eigen::Vector3d::Zero();  // of right_from_left
  double baseline_mm = 0.0;                                        // |right_from_left.translation|
  double baseline_sigma_mm = 0.0;
  // Covariance of [left params (9), right params (9), rotation vector (3), translation (3)],
  // scaled by the residual variance.
  Eigen::Matrix<double, 24, 24> covariance = Eigen::Matrix<double, 24, 24>::Zero();

  // RMS of the 2-D reprojection error over every point of every used view in both cameras,
  // sqrt(sum |e|^2 / (2 N)) as cv::stereoCalibrate returns it.
  double rms_px = 0.0;
  // sqrt(sum r^2 / (m - n)): the residual standard deviation per image coordinate.
  double residual_sigma_px = 0.0;
  // Epipolar error of the used views: for each point, the distance (in undistorted pixels) of
  // the right point from the epipolar line of the left point and vice versa, averaged; the RMS
  // and the largest over all points. It does not depend on the board poses.
  double epipolar_rms_px = 0.0;
  double epipolar_max_px = 0.0;
  // cv::calibrateCamera's RMS for each camera alone (the initialisation), px.
  double left_initial_rms_px = 0.0;
  double right_initial_rms_px = 0.0;

  std::vector<RigViewError> views;  // every input view, in input order
  int num_views_used = 0;
  int num_residuals = 0;
  int num_free_parameters = 0;
  std::string solver_report;  // Ceres' BriefReport of the last solve

  // The names of the dropped views.
  std::vector<std::string> DroppedViews() const;
  // Several lines: RMS and its grade, epipolar error, parameters with sigmas, baseline, dropped
  // views.
  std::string BriefReport() const;
  // BriefReport plus the per-view error table.
  std::string FullReport() const;
};

// What a stereo rig calibration's RMS reprojection error says (rules of thumb for a printed or
// etched board seen sharp; the TCP's sigma depends on the rig only through it):
//   good        <= kGoodRigRmsPx: a flat board, sharp views, a lens the model fits
//   acceptable  <= kAcceptableRigRmsPx: some blur or board unflatness; usable
//   poor        <= kPoorRigRmsPx: blur, motion or a warped board: take the views again
//   bad         above: a wrong board spec, mismatched pairs or a lens the model does not fit
inline constexpr double kGoodRigRmsPx = 0.1;
inline constexpr double kAcceptableRigRmsPx = 0.3;
inline constexpr double kPoorRigRmsPx = 1.0;
struct RigRmsGrade {
  std::string grade;    // "good", "acceptable", "poor", "bad"
  std::string meaning;  // what it says and, when not good, what to do
};
RigRmsGrade GradeRigRms(double rms_px);

// Calibrates a stereo rig from views of `board`. Every view must hold board.NumPoints() points
// per camera (CHECKed). Returns kDegenerate when fewer than options.min_views views are given or
// remain after dropping (the message names the dropped views), or when the initialisation or the
// covariance fails; kNotConverged when Ceres does not converge.
StatusOr<RigCalibrationSummary> CalibrateRig(const std::vector<StereoBoardView>& views,
                                             const BoardSpec& board, const cv::Size& left_size,
                                             const cv::Size& right_size,
                                             const RigCalibrationOptions& options = {});

}  // namespace tcpcal
