#include "tcpcal/sim/board_views.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "tcpcal/camera/stereo_geometry.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/number_format.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

// Whether the whole paper sheet is inside the camera's image with a margin.
bool SheetInView(const Camera& camera, const Rigid3& camera_from_board, const Board& board,
                 double margin_px) {
  for (const Eigen::Vector3d& corner : BoardSheetCorners(board)) {
    const std::optional<Eigen::Vector2d> uv = camera.Project(camera_from_board * corner);
    if (!uv || !camera.IsInImage(*uv, margin_px)) return false;
  }
  return true;
}

Eigen::Vector3d PatternCentre(const Board& board) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  const std::vector<Eigen::Vector3d> points = BoardObjectPoints(board);
  for (const Eigen::Vector3d& p : points) sum += p;
  return sum / static_cast<double>(points.size());
}

}  // namespace

Board BoardFromSpec(const BoardSpec& spec, double margin_mm) {
  Board board;
  board.type = spec.type == BoardSpec::Type::kChessboard         ? BoardType::kChessboard
               : spec.type == BoardSpec::Type::kSymmetricCircles ? BoardType::kSymmetricCircles
                                                                 : BoardType::kAsymmetricCircles;
  board.cols = spec.cols;
  board.rows = spec.rows;
  board.spacing_mm = spec.pitch_mm;
  board.dot_diameter_mm = 0.5 * spec.pitch_mm;
  // A circle grid's margin counts from the outermost dot centres: at least one spacing keeps a
  // quiet zone beyond the dots.
  board.margin_mm =
      spec.type == BoardSpec::Type::kChessboard ? margin_mm : std::max(margin_mm, spec.pitch_mm);
  board.Check();
  return board;
}

void BoardPoseOptions::Check() const {
  TCPCAL_CHECK_MSG(num_views >= 1, "num_views=" << num_views);
  TCPCAL_CHECK_MSG(distance_mm >= 0.0 && std::isfinite(distance_mm), "distance_mm=" << distance_mm);
  TCPCAL_CHECK_MSG(0.0 <= min_tilt_deg && min_tilt_deg <= max_tilt_deg && max_tilt_deg < 90.0,
                   "tilt range [" << min_tilt_deg << ", " << max_tilt_deg << "] deg");
  TCPCAL_CHECK_MSG(max_roll_rad >= 0.0 && shift_x_mm >= 0.0 && shift_y_mm >= 0.0 &&
                       depth_spread_mm >= 0.0 && margin_px >= 0.0,
                   "negative spread or margin");
  TCPCAL_CHECK_MSG(max_draws_per_view >= 1, "max_draws_per_view=" << max_draws_per_view);
}

StatusOr<std::vector<Rigid3>> GenerateBoardPoses(const StereoRig& rig, const Board& board,
                                                 const BoardPoseOptions& options,
                                                 std::mt19937_64& rng) {
  options.Check();
  double distance_mm = options.distance_mm;
  if (distance_mm == 0.0) {
    const StereoGeometry geometry = DescribeStereoRig(rig);
    if (!geometry.closest_approach.has_value()) {
      return OutOfRange(
          "the optical axes do not pass closest in front of the rig: give the distance");
    }
    distance_mm = geometry.closest_approach->distance_along_left_mm;
  }
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const Eigen::Vector3d right_axis_in_left =
      rig.right_from_left.rotation.inverse() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d bisector = (Eigen::Vector3d::UnitZ() + right_axis_in_left).normalized();
  // Seen face-on the board's z points away from the camera (board.h), so facing the rig turns
  // z onto the bisector of the two optical axes.
  const Eigen::Quaterniond facing = RotationBetween(Eigen::Vector3d::UnitZ(), bisector);
  const Eigen::Vector3d centre_in_board = PatternCentre(board);
  const double tilt_span_deg = options.max_tilt_deg - options.min_tilt_deg;
  std::vector<Rigid3> poses;
  const long max_draws = static_cast<long>(options.max_draws_per_view) * options.num_views;
  for (long draw = 0; draw < max_draws && static_cast<int>(poses.size()) < options.num_views;
       ++draw) {
    const double tilt_rad =
        (options.min_tilt_deg + tilt_span_deg * std::abs(uniform(rng))) * kDegToRad;
    const double tilt_axis_angle = M_PI * uniform(rng);
    const double roll_rad = options.max_roll_rad * uniform(rng);
    const Eigen::Vector3d tilt_axis(std::cos(tilt_axis_angle), std::sin(tilt_axis_angle), 0.0);
    const Eigen::Quaterniond rotation =
        (facing * Eigen::Quaterniond(Eigen::AngleAxisd(tilt_rad, tilt_axis)) *
         Eigen::Quaterniond(Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ())))
            .normalized();
    const Eigen::Vector3d centre_in_left(options.shift_x_mm * uniform(rng),
                                         options.shift_y_mm * uniform(rng),
                                         distance_mm + options.depth_spread_mm * uniform(rng));
    const Rigid3 left_from_board(rotation, centre_in_left - rotation * centre_in_board);
    if (SheetInView(rig.left, left_from_board, board, options.margin_px) &&
        SheetInView(rig.right, rig.right_from_left * left_from_board, board, options.margin_px)) {
      poses.push_back(left_from_board);
    }
  }
  if (static_cast<int>(poses.size()) < options.num_views) {
    return OutOfRange("the board does not fit in both images at " + FormatFixed(distance_mm, 1) +
                      " mm: " + std::to_string(poses.size()) + " of " +
                      std::to_string(options.num_views) + " views found in " +
                      std::to_string(max_draws) + " draws (a smaller board, or farther away)");
  }
  return poses;
}

std::vector<StereoBoardImages> RenderStereoBoardViews(const StereoRig& rig, const Board& board,
                                                      const std::vector<Rigid3>& left_from_board,
                                                      const RenderOptions& render, double motion_mm,
                                                      std::mt19937_64& rng) {
  TCPCAL_CHECK_MSG(motion_mm >= 0.0, "motion_mm=" << motion_mm);
  std::normal_distribution<double> motion(0.0, motion_mm);
  std::vector<StereoBoardImages> views;
  views.reserve(left_from_board.size());
  for (const Rigid3& pose : left_from_board) {
    StereoBoardImages view;
    view.left = RenderBoard(rig.left, board, pose, render, rng);
    Rigid3 right_pose = pose;
    if (motion_mm > 0.0) {
      const Eigen::Vector3d shift_in_board(motion(rng), motion(rng), motion(rng));
      right_pose.translation += pose.rotation * shift_in_board;
    }
    view.right = RenderBoard(rig.right, board, rig.right_from_left * right_pose, render, rng);
    views.push_back(std::move(view));
  }
  return views;
}

}  // namespace tcpcal
