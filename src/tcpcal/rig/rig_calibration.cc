#include "tcpcal/rig/rig_calibration.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <sstream>

#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/robust_statistics.h"

namespace tcpcal {
namespace {

using Pose6 = Eigen::Matrix<double, 6, 1>;  // rotation vector (rad), then translation (mm)

constexpr int kK3Index = 8;  // in Camera::Params

// p_in_target = target_from_source * p_in_source for a Pose6 block.
template <typename T>
void TransformPoint(const T* target_from_source, const T* p_in_source, T* p_in_target) {
  ceres::AngleAxisRotatePoint(target_from_source, p_in_source, p_in_target);
  for (int k = 0; k < 3; ++k) p_in_target[k] += target_from_source[3 + k];
}

// A board point seen by the left camera: residual = projection - observation, px.
struct LeftCornerCost {
  Eigen::Vector3d p_in_board;
  Eigen::Vector2d uv;

  template <typename T>
  bool operator()(const T* intrinsics, const T* left_from_board, T* residual) const {
    const T p[3] = {T(p_in_board.x()), T(p_in_board.y()), T(p_in_board.z())};
    T p_in_left[3];
    TransformPoint(left_from_board, p, p_in_left);
    if (!(p_in_left[2] > T(0))) return false;
    T projected[2];
    ProjectPinholeBrown(intrinsics, p_in_left, projected);
    residual[0] = projected[0] - uv.x();
    residual[1] = projected[1] - uv.y();
    return true;
  }
};

// The same point seen by the right camera, through right_from_left.
struct RightCornerCost {
  Eigen::Vector3d p_in_board;
  Eigen::Vector2d uv;

  template <typename T>
  bool operator()(const T* intrinsics, const T* right_from_left, const T* left_from_board,
                  T* residual) const {
    const T p[3] = {T(p_in_board.x()), T(p_in_board.y()), T(p_in_board.z())};
    T p_in_left[3];
    TransformPoint(left_from_board, p, p_in_left);
    T p_in_right[3];
    TransformPoint(right_from_left, p_in_left, p_in_right);
    if (!(p_in_right[2] > T(0))) return false;
    T projected[2];
    ProjectPinholeBrown(intrinsics, p_in_right, projected);
    residual[0] = projected[0] - uv.x();
    residual[1] = projected[1] - uv.y();
    return true;
  }
};

Pose6 ToPose6(const Rigid3& transform) {
  Pose6 pose;
  pose << transform.RotationVector(), transform.translation;
  return pose;
}

Rigid3 FromPose6(const Pose6& pose) {
  return Rigid3::FromRotationVector(pose.head<3>(), pose.tail<3>());
}

struct ZhangResult {
  Camera camera;
  std::vector<Rigid3> camera_from_board;
  double rms_px = 0.0;
};

// cv::calibrateCamera on one camera's points.
StatusOr<ZhangResult> CalibrateOneCamera(const std::vector<std::vector<cv::Point3f>>& object,
                                         const std::vector<std::vector<cv::Point2f>>& image,
                                         const cv::Size& size, bool fix_k3,
                                         const std::string& which) {
  cv::Mat k, d;
  std::vector<cv::Mat> rvecs, tvecs;
  ZhangResult result;
  try {
    result.rms_px =
        cv::calibrateCamera(object, image, size, k, d, rvecs, tvecs, fix_k3 ? cv::CALIB_FIX_K3 : 0);
  } catch (const cv::Exception& e) {
    return Degenerate(which + " camera: cv::calibrateCamera failed: " + e.what());
  }
  if (!std::isfinite(result.rms_px) || !cv::checkRange(k) || !cv::checkRange(d)) {
    return Degenerate(which + " camera: cv::calibrateCamera returned non-finite values");
  }
  result.camera.width = size.width;
  result.camera.height = size.height;
  result.camera.fx = k.at<double>(0, 0);
  result.camera.fy = k.at<double>(1, 1);
  result.camera.cx = k.at<double>(0, 2);
  result.camera.cy = k.at<double>(1, 2);
  for (int i = 0; i < 5; ++i) result.camera.dist[i] = d.at<double>(i);
  for (size_t i = 0; i < rvecs.size(); ++i) {
    const Eigen::Vector3d rvec(rvecs[i].at<double>(0), rvecs[i].at<double>(1),
                               rvecs[i].at<double>(2));
    const Eigen::Vector3d t(tvecs[i].at<double>(0), tvecs[i].at<double>(1), tvecs[i].at<double>(2));
    result.camera_from_board.push_back(Rigid3::FromRotationVector(rvec, t));
  }
  return result;
}

// The working state of the joint problem: parameter blocks Ceres optimises in place.
struct RigState {
  Camera::Params left;
  Camera::Params right;
  Pose6 right_from_left;
  std::vector<Pose6> left_from_board;  // one per input view
};

struct ViewResidualStats {
  double left_sum_sq = 0.0;
  double right_sum_sq = 0.0;
};

// Squared reprojection errors of view i under `state`.
ViewResidualStats EvaluateView(const RigState& state, const StereoBoardView& view,
                               const std::vector<Eigen::Vector3d>& object_points, size_t i) {
  ViewResidualStats stats;
  for (size_t j = 0; j < object_points.size(); ++j) {
    double residual[2];
    const LeftCornerCost left{object_points[j], view.left_px[j]};
    if (left(state.left.data(), state.left_from_board[i].data(), residual)) {
      stats.left_sum_sq += residual[0] * residual[0] + residual[1] * residual[1];
    } else {
      stats.left_sum_sq = std::numeric_limits<double>::infinity();
    }
    const RightCornerCost right{object_points[j], view.right_px[j]};
    if (right(state.right.data(), state.right_from_left.data(), state.left_from_board[i].data(),
              residual)) {
      stats.right_sum_sq += residual[0] * residual[0] + residual[1] * residual[1];
    } else {
      stats.right_sum_sq = std::numeric_limits<double>::infinity();
    }
  }
  return stats;
}

std::string FormatPx(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.4f", value);
  return buffer;
}

// Symmetric epipolar distance (undistorted px) of one left/right point pair, or nullopt when a
// point cannot be undistorted. f_right_from_left maps ideal left pixels to right epipolar lines.
std::optional<double> EpipolarDistance(const Camera& left, const Camera& right,
                                       const Eigen::Matrix3d& fundamental,
                                       const Eigen::Vector2d& uv_left,
                                       const Eigen::Vector2d& uv_right) {
  const StatusOr<Eigen::Vector2d> xl = left.Undistort(uv_left);
  const StatusOr<Eigen::Vector2d> xr = right.Undistort(uv_right);
  if (!xl.ok() || !xr.ok()) return std::nullopt;
  const Eigen::Vector3d pl = left.K() * xl->homogeneous();
  const Eigen::Vector3d pr = right.K() * xr->homogeneous();
  const Eigen::Vector3d line_in_right = fundamental * pl;
  const Eigen::Vector3d line_in_left = fundamental.transpose() * pr;
  const double algebraic = std::abs(pr.dot(line_in_right));
  return 0.5 *
         (algebraic / line_in_right.head<2>().norm() + algebraic / line_in_left.head<2>().norm());
}

}  // namespace

void RigCalibrationOptions::Check() const {
  TCPCAL_CHECK_MSG(std::isfinite(drop_factor) && drop_factor > 1.0, "drop_factor=" << drop_factor);
  TCPCAL_CHECK_MSG(std::isfinite(drop_min_rms_px) && drop_min_rms_px >= 0.0,
                   "drop_min_rms_px=" << drop_min_rms_px);
  TCPCAL_CHECK_MSG(min_views >= 3, "min_views=" << min_views);
  TCPCAL_CHECK_MSG(max_iterations > 0, "max_iterations=" << max_iterations);
}

std::vector<std::string> RigCalibrationSummary::DroppedViews() const {
  std::vector<std::string> names;
  for (const RigViewError& view : views) {
    if (!view.used) names.push_back(view.name);
  }
  return names;
}

std::string RigCalibrationSummary::BriefReport() const {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(4);
  os << "stereo rig from " << num_views_used << " of " << views.size() << " views: RMS " << rms_px
     << " px (residual sigma " << residual_sigma_px << " px per coordinate), epipolar RMS "
     << epipolar_rms_px << " px, max " << epipolar_max_px << " px\n";
  const RigRmsGrade grade = GradeRigRms(rms_px);
  os << "RMS grade: " << grade.grade << " (" << grade.meaning << ")\n";
  os << "initialisation (cv::calibrateCamera): left RMS " << left_initial_rms_px
     << " px, right RMS " << right_initial_rms_px << " px\n";
  const char* names[Camera::kNumParams] = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"};
  for (int c = 0; c < 2; ++c) {
    const Camera::Params params = (c == 0 ? rig.left : rig.right).GetParams();
    const Camera::Params& sigma = c == 0 ? left_sigma : right_sigma;
    os << (c == 0 ? "left " : "right");
    for (int k = 0; k < Camera::kNumParams; ++k) {
      os.precision(k < 4 ? 3 : 6);
      os << " " << names[k] << " " << params[k] << " +- " << sigma[k];
      if (k == 3) os << "\n     ";
    }
    os << "\n";
  }
  os.precision(6);
  os << "right_from_left rvec_rad [" << rotation_vector_rad.transpose() << "] +- ["
     << rotation_vector_sigma_rad.transpose() << "]\n";
  os.precision(4);
  os << "right_from_left t_mm [" << rig.right_from_left.translation.transpose() << "] +- ["
     << translation_sigma_mm.transpose() << "], baseline " << baseline_mm << " +- "
     << baseline_sigma_mm << " mm\n";
  for (const RigViewError& view : views) {
    if (!view.used) os << "dropped " << view.name << ": " << view.drop_reason << "\n";
  }
  return os.str();
}

std::string RigCalibrationSummary::FullReport() const {
  std::ostringstream os;
  os << BriefReport();
  os << "view                                      left_rms_px right_rms_px epipolar_px used\n";
  for (const RigViewError& view : views) {
    char line[256];
    std::snprintf(line, sizeof(line), "%-40s %12.4f %12.4f %12.4f %s\n", view.name.c_str(),
                  view.left_rms_px, view.right_rms_px, view.epipolar_rms_px,
                  view.used ? "yes" : "dropped");
    os << line;
  }
  return os.str();
}

StatusOr<RigCalibrationSummary> CalibrateRig(const std::vector<StereoBoardView>& views,
                                             const BoardSpec& board, const cv::Size& left_size,
                                             const cv::Size& right_size,
                                             const RigCalibrationOptions& options) {
  options.Check();
  board.Check();
  TCPCAL_CHECK(!left_size.empty() && !right_size.empty());
  for (const StereoBoardView& view : views) {
    TCPCAL_CHECK_MSG(static_cast<int>(view.left_px.size()) == board.NumPoints() &&
                         static_cast<int>(view.right_px.size()) == board.NumPoints(),
                     "view " << view.name << " has " << view.left_px.size() << " left and "
                             << view.right_px.size() << " right points for a board of "
                             << board.NumPoints());
  }
  const int num_views = static_cast<int>(views.size());
  if (num_views < options.min_views) {
    return Degenerate("only " + std::to_string(num_views) + " usable stereo views; need at least " +
                      std::to_string(options.min_views));
  }
  const std::vector<Eigen::Vector3d> object_points = board.ObjectPoints();
  const int num_points = board.NumPoints();

  // 1. Zhang initialisation, one camera at a time.
  std::vector<cv::Point3f> object_cv;
  for (const Eigen::Vector3d& p : object_points) object_cv.emplace_back(p.x(), p.y(), p.z());
  const std::vector<std::vector<cv::Point3f>> object_all(num_views, object_cv);
  std::vector<std::vector<cv::Point2f>> left_cv(num_views), right_cv(num_views);
  for (int i = 0; i < num_views; ++i) {
    for (int j = 0; j < num_points; ++j) {
      left_cv[i].emplace_back(views[i].left_px[j].x(), views[i].left_px[j].y());
      right_cv[i].emplace_back(views[i].right_px[j].x(), views[i].right_px[j].y());
    }
  }
  StatusOr<ZhangResult> left_zhang =
      CalibrateOneCamera(object_all, left_cv, left_size, options.fix_k3, "left");
  if (!left_zhang.ok()) return left_zhang.status();
  StatusOr<ZhangResult> right_zhang =
      CalibrateOneCamera(object_all, right_cv, right_size, options.fix_k3, "right");
  if (!right_zhang.ok()) return right_zhang.status();

  RigState state;
  state.left = left_zhang->camera.GetParams();
  state.right = right_zhang->camera.GetParams();
  // right_from_left from each view; the chordal mean (the rotation nearest to the summed
  // matrices) is robust enough as a start, and the joint solve does the rest.
  Eigen::Matrix3d rotation_sum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d translation_sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < num_views; ++i) {
    const Rigid3 right_from_left =
        right_zhang->camera_from_board[i] * left_zhang->camera_from_board[i].Inverse();
    rotation_sum += right_from_left.RotationMatrix();
    translation_sum += right_from_left.translation;
    state.left_from_board.push_back(ToPose6(left_zhang->camera_from_board[i]));
  }
  const Eigen::Matrix3d mean_rotation = FitToRotation(rotation_sum);
  state.right_from_left << LogSO3(mean_rotation), translation_sum / num_views;

  RigCalibrationSummary summary;
  summary.left_initial_rms_px = left_zhang->rms_px;
  summary.right_initial_rms_px = right_zhang->rms_px;
  summary.views.resize(num_views);
  for (int i = 0; i < num_views; ++i) summary.views[i].name = views[i].name;

  // 2-3. Joint refinement, dropping outlier views until none is left.
  std::vector<bool> used(num_views, true);
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::SubsetManifold fix_k3_manifold(Camera::kNumParams, {kK3Index});
  while (true) {
    if (options.fix_k3) {
      state.left[kK3Index] = 0.0;
      state.right[kK3Index] = 0.0;
    }
    auto problem = std::make_unique<ceres::Problem>(problem_options);
    int num_used = 0;
    for (int i = 0; i < num_views; ++i) {
      if (!used[i]) continue;
      ++num_used;
      for (int j = 0; j < num_points; ++j) {
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<LeftCornerCost, 2, 9, 6>(
                                      new LeftCornerCost{object_points[j], views[i].left_px[j]}),
                                  nullptr, state.left.data(), state.left_from_board[i].data());
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<RightCornerCost, 2, 9, 6, 6>(
                                      new RightCornerCost{object_points[j], views[i].right_px[j]}),
                                  nullptr, state.right.data(), state.right_from_left.data(),
                                  state.left_from_board[i].data());
      }
    }
    if (options.fix_k3) {
      problem->SetManifold(state.left.data(), &fix_k3_manifold);
      problem->SetManifold(state.right.data(), &fix_k3_manifold);
    }
    ceres::Solver::Options solver_options;
    solver_options.linear_solver_type = ceres::DENSE_SCHUR;
    solver_options.max_num_iterations = options.max_iterations;
    // Tight tolerances: the answer is judged at the 1e-4 relative level (focal length), and a
    // few more iterations on a problem this small cost milliseconds.
    solver_options.function_tolerance = 1e-14;
    solver_options.gradient_tolerance = 1e-14;
    solver_options.parameter_tolerance = 1e-12;
    solver_options.num_threads = 1;
    solver_options.logging_type = ceres::SILENT;
    ceres::Solver::Summary solver_summary;
    ceres::Solve(solver_options, problem.get(), &solver_summary);
    summary.solver_report = solver_summary.BriefReport();
    if (!solver_summary.IsSolutionUsable() ||
        solver_summary.termination_type == ceres::NO_CONVERGENCE) {
      return NotConverged("stereo refinement did not converge: " + summary.solver_report);
    }

    // Per-view RMS at this solution; the outlier test uses the worse camera of each view.
    std::vector<double> worst_rms;
    for (int i = 0; i < num_views; ++i) {
      if (!used[i]) continue;
      const ViewResidualStats stats = EvaluateView(state, views[i], object_points, i);
      summary.views[i].left_rms_px = std::sqrt(stats.left_sum_sq / num_points);
      summary.views[i].right_rms_px = std::sqrt(stats.right_sum_sq / num_points);
      worst_rms.push_back(std::max(summary.views[i].left_rms_px, summary.views[i].right_rms_px));
    }
    const double median_rms = Median(worst_rms);
    const double threshold = std::max(options.drop_factor * median_rms, options.drop_min_rms_px);
    int num_dropped = 0;
    for (int i = 0; i < num_views; ++i) {
      RigViewError& view = summary.views[i];
      if (!used[i] || std::max(view.left_rms_px, view.right_rms_px) <= threshold) continue;
      used[i] = false;
      view.used = false;
      view.drop_reason = "RMS left " + FormatPx(view.left_rms_px) + " px, right " +
                         FormatPx(view.right_rms_px) + " px > " + FormatPx(threshold) + " px (" +
                         FormatPx(options.drop_factor) + " x median " + FormatPx(median_rms) +
                         " px)";
      ++num_dropped;
    }
    if (num_dropped == 0) {
      summary.num_views_used = num_used;
      summary.num_residuals = solver_summary.num_residuals;
      summary.num_free_parameters = solver_summary.num_effective_parameters;
      // 4. Covariance of the rig parameters, then scaled by the residual variance.
      const int dof = summary.num_residuals - summary.num_free_parameters;
      if (dof <= 0) return Degenerate("stereo refinement has no residual degrees of freedom");
      const double residual_variance = 2.0 * solver_summary.final_cost / dof;
      summary.residual_sigma_px = std::sqrt(residual_variance);
      summary.rms_px = std::sqrt(2.0 * solver_summary.final_cost / (2.0 * num_used * num_points));
      ceres::Covariance::Options covariance_options;
      covariance_options.algorithm_type = ceres::DENSE_SVD;
      covariance_options.num_threads = 1;
      ceres::Covariance covariance(covariance_options);
      const std::vector<const double*> blocks = {state.left.data(), state.right.data(),
                                                 state.right_from_left.data()};
      std::vector<std::pair<const double*, const double*>> block_pairs;
      for (const double* a : blocks) {
        for (const double* b : blocks) block_pairs.emplace_back(a, b);
      }
      if (!covariance.Compute(block_pairs, problem.get())) {
        return Degenerate(
            "stereo refinement: the covariance is rank deficient (the views do not "
            "determine every parameter; vary the board's tilt and position)");
      }
      Eigen::Matrix<double, 24, 24, Eigen::RowMajor> covariance_rm;
      covariance.GetCovarianceMatrix(blocks, covariance_rm.data());
      summary.covariance = residual_variance * covariance_rm;
      break;
    }
    int num_left = 0;
    for (bool u : used) num_left += u ? 1 : 0;
    if (num_left < options.min_views) {
      std::string names;
      for (const RigViewError& view : summary.views) {
        if (!view.used) names += (names.empty() ? "" : ", ") + view.name;
      }
      return Degenerate("only " + std::to_string(num_left) +
                        " usable stereo views after dropping " + names + "; need at least " +
                        std::to_string(options.min_views));
    }
  }

  // The rig, its uncertainty and the epipolar error.
  Camera left, right;
  left.width = left_size.width;
  left.height = left_size.height;
  left.SetParams(state.left);
  right.width = right_size.width;
  right.height = right_size.height;
  right.SetParams(state.right);
  summary.rig.left = left;
  summary.rig.right = right;
  summary.rig.right_from_left = FromPose6(state.right_from_left);
  summary.rotation_vector_rad = state.right_from_left.head<3>();
  const Eigen::Matrix<double, 24, 1> sigma =
      summary.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  summary.left_sigma = sigma.segment<9>(0);
  summary.right_sigma = sigma.segment<9>(9);
  summary.rotation_vector_sigma_rad = sigma.segment<3>(18);
  summary.translation_sigma_mm = sigma.segment<3>(21);
  const Eigen::Vector3d t = summary.rig.right_from_left.translation;
  summary.baseline_mm = t.norm();
  const Eigen::Vector3d dbaseline_dt = t / summary.baseline_mm;
  summary.baseline_sigma_mm =
      std::sqrt(dbaseline_dt.dot(summary.covariance.block<3, 3>(21, 21) * dbaseline_dt));

  // F = K_r^-T [t]x R K_l^-1 on undistorted pixels.
  const Eigen::Matrix3d essential = Hat(t) * summary.rig.right_from_left.RotationMatrix();
  const Eigen::Matrix3d fundamental =
      right.K().inverse().transpose() * essential * left.K().inverse();
  double epipolar_sum_sq = 0.0;
  int epipolar_count = 0;
  for (int i = 0; i < num_views; ++i) {
    double view_sum_sq = 0.0;
    int view_count = 0;
    for (int j = 0; j < num_points; ++j) {
      const std::optional<double> distance =
          EpipolarDistance(left, right, fundamental, views[i].left_px[j], views[i].right_px[j]);
      if (!distance) continue;
      view_sum_sq += *distance * *distance;
      ++view_count;
      if (used[i]) summary.epipolar_max_px = std::max(summary.epipolar_max_px, *distance);
    }
    if (view_count > 0) summary.views[i].epipolar_rms_px = std::sqrt(view_sum_sq / view_count);
    if (used[i]) {
      epipolar_sum_sq += view_sum_sq;
      epipolar_count += view_count;
    }
  }
  if (epipolar_count > 0) summary.epipolar_rms_px = std::sqrt(epipolar_sum_sq / epipolar_count);
  return summary;
}

RigRmsGrade GradeRigRms(double rms_px) {
  if (rms_px <= kGoodRigRmsPx) return {"good", "at most 0.1 px: sharp views of a flat board"};
  if (rms_px <= kAcceptableRigRmsPx)
    return {"acceptable",
            "0.1-0.3 px: some blur or board unflatness; usable, sharper views do better"};
  if (rms_px <= kPoorRigRmsPx)
    return {"poor",
            "0.3-1 px: blur, motion or a warped board; take the views again (focus, a rigid "
            "flat board, the board still while grabbing)"};
  return {"bad",
          "above 1 px: check the board spec (count of inner corners, square size), that left "
          "and right images are pairs, and the lens model (a free k3)"};
}

}  // namespace tcpcal
