#include "tcpcal/sim/board.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace tcpcal {
namespace {

// A VGA camera with mild barrel distortion, to keep the tests fast.
Camera SmallCamera(bool distorted) {
  Camera camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = 800.0;
  camera.fy = 801.0;
  camera.cx = 321.3;
  camera.cy = 238.6;
  if (distorted) camera.dist << -0.08, 0.05, 0.0004, -0.0003, 0.0;
  return camera;
}

// The board centred in front of the camera at `distance_mm`, tilted about its axes.
Rigid3 CameraFromBoard(const Board& board, double distance_mm, double tilt_x_rad,
                       double tilt_y_rad) {
  const std::vector<Eigen::Vector3d> points = BoardObjectPoints(board);
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) center += p;
  center /= static_cast<double>(points.size());
  const Eigen::Quaterniond rotation(Eigen::AngleAxisd(tilt_x_rad, Eigen::Vector3d::UnitX()) *
                                    Eigen::AngleAxisd(tilt_y_rad, Eigen::Vector3d::UnitY()));
  // Put the pattern's centre on the optical axis.
  return Rigid3(rotation, Eigen::Vector3d(0, 0, distance_mm) - (rotation * center));
}

std::vector<Eigen::Vector2d> ProjectedObjectPoints(const Camera& camera, const Board& board,
                                                   const Rigid3& camera_from_board) {
  std::vector<Eigen::Vector2d> uv;
  for (const Eigen::Vector3d& p : BoardObjectPoints(board)) {
    uv.push_back(*camera.Project(camera_from_board * p));
  }
  return uv;
}

double MaxError(const std::vector<cv::Point2f>& detected,
                const std::vector<Eigen::Vector2d>& truth) {
  EXPECT_EQ(detected.size(), truth.size());
  double max_error = 0.0;
  for (size_t k = 0; k < std::min(detected.size(), truth.size()); ++k) {
    max_error =
        std::max(max_error, std::hypot(detected[k].x - truth[k].x(), detected[k].y - truth[k].y()));
  }
  return max_error;
}

TEST(BoardTest, ObjectPointsFollowOpenCvOrder) {
  Board board;
  board.cols = 3;
  board.rows = 2;
  board.spacing_mm = 10.0;
  const std::vector<Eigen::Vector3d> chess = BoardObjectPoints(board);
  ASSERT_EQ(chess.size(), 6u);
  EXPECT_EQ(chess[1], Eigen::Vector3d(10, 0, 0));
  EXPECT_EQ(chess[3], Eigen::Vector3d(0, 10, 0));
  board.type = BoardType::kAsymmetricCircles;
  board.dot_diameter_mm = 5.0;
  const std::vector<Eigen::Vector3d> asym = BoardObjectPoints(board);
  EXPECT_EQ(asym[1], Eigen::Vector3d(20, 0, 0));
  EXPECT_EQ(asym[3], Eigen::Vector3d(10, 10, 0));
  EXPECT_EQ(asym[5], Eigen::Vector3d(50, 10, 0));
}

// Fronto-parallel through a pinhole, the board's image is a similarity of it: the paper that
// shows (paper minus ink) covers (f / z)^2 times its area in mm^2.
double LitAreaPx2(const cv::Mat& image, const RenderOptions& options) {
  double area = 0.0;
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      area += (image.at<uint8_t>(v, u) - options.background_dn) /
              (options.foreground_dn - options.background_dn);
    }
  }
  return area;
}

TEST(BoardTest, ChessboardCoverageIsExact) {
  Camera camera = SmallCamera(false);
  camera.fy = camera.fx;
  Board board;
  board.cols = 5;
  board.rows = 4;
  board.spacing_mm = 12.0;
  board.margin_mm = 8.0;
  const double z = 400.0;
  const RenderOptions options;
  std::mt19937_64 rng(1);
  const cv::Mat image = RenderBoard(camera, board, CameraFromBoard(board, z, 0, 0), options, rng);
  const double s = board.spacing_mm;
  int black = 0;
  for (int i = -1; i <= board.cols - 1; ++i) {
    for (int j = -1; j <= board.rows - 1; ++j) black += (i + j) % 2 == 0 ? 1 : 0;
  }
  const double paper_mm2 =
      ((board.cols + 1) * s + 2 * board.margin_mm) * ((board.rows + 1) * s + 2 * board.margin_mm);
  const double gt_px2 = (paper_mm2 - black * s * s) * std::pow(camera.fx / z, 2);
  EXPECT_NEAR(LitAreaPx2(image, options), gt_px2, 1e-3 * gt_px2);
}

TEST(BoardTest, CircleGridCoverageIsExact) {
  Camera camera = SmallCamera(false);
  camera.fy = camera.fx;
  Board board;
  board.type = BoardType::kSymmetricCircles;
  board.cols = 6;
  board.rows = 5;
  board.spacing_mm = 15.0;
  board.dot_diameter_mm = 8.0;
  board.margin_mm = 10.0;
  const double z = 450.0;
  const RenderOptions options;
  std::mt19937_64 rng(2);
  const cv::Mat image = RenderBoard(camera, board, CameraFromBoard(board, z, 0, 0), options, rng);
  const double paper_mm2 = ((board.cols - 1) * board.spacing_mm + 2 * board.margin_mm) *
                           ((board.rows - 1) * board.spacing_mm + 2 * board.margin_mm);
  const double ink_mm2 = board.cols * board.rows * M_PI * 16.0;
  const double gt_px2 = (paper_mm2 - ink_mm2) * std::pow(camera.fx / z, 2);
  EXPECT_NEAR(LitAreaPx2(image, options), gt_px2, 1e-3 * gt_px2);
}

TEST(BoardTest, DetectedChessboardCornersMatchProjectedObjectPoints) {
  const Camera camera = SmallCamera(true);
  Board board;  // 9 x 6 inner corners
  board.spacing_mm = 12.0;
  board.margin_mm = 12.0;
  const Rigid3 camera_from_board = CameraFromBoard(board, 330.0, 0.25, -0.35);
  RenderOptions options;
  options.blur_sigma_px = 0.7;
  options.read_noise_dn = 1.0;
  std::mt19937_64 rng(3);
  const cv::Mat image = RenderBoard(camera, board, camera_from_board, options, rng);
  std::vector<cv::Point2f> corners;
  ASSERT_TRUE(
      cv::findChessboardCorners(image, board.PatternSize(), corners, cv::CALIB_CB_ADAPTIVE_THRESH));
  cv::cornerSubPix(image, corners, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
  EXPECT_LT(MaxError(corners, ProjectedObjectPoints(camera, board, camera_from_board)), 0.1);
}

TEST(BoardTest, DetectedCircleGridsMatchProjectedObjectPoints) {
  const Camera camera = SmallCamera(true);
  RenderOptions options;
  options.blur_sigma_px = 0.7;
  options.read_noise_dn = 1.0;
  std::mt19937_64 rng(4);
  for (const BoardType type : {BoardType::kSymmetricCircles, BoardType::kAsymmetricCircles}) {
    Board board;
    board.type = type;
    board.cols = type == BoardType::kSymmetricCircles ? 7 : 4;
    board.rows = type == BoardType::kSymmetricCircles ? 5 : 11;
    board.spacing_mm = type == BoardType::kSymmetricCircles ? 15.0 : 10.0;
    board.dot_diameter_mm = 0.5 * board.spacing_mm;
    board.margin_mm = board.spacing_mm;
    const Rigid3 camera_from_board = CameraFromBoard(board, 380.0, -0.2, 0.15);
    const cv::Mat image = RenderBoard(camera, board, camera_from_board, options, rng);
    std::vector<cv::Point2f> centers;
    const int flags = type == BoardType::kSymmetricCircles ? cv::CALIB_CB_SYMMETRIC_GRID
                                                           : cv::CALIB_CB_ASYMMETRIC_GRID;
    ASSERT_TRUE(cv::findCirclesGrid(image, board.PatternSize(), centers, flags));
    // Blob centroids carry the perspective bias of a tilted circle (opencv#7312), a few
    // hundredths of a pixel for these small dots; a wrong order would be off by the spacing.
    EXPECT_LT(MaxError(centers, ProjectedObjectPoints(camera, board, camera_from_board)), 0.3)
        << "board type " << static_cast<int>(type);
  }
}

TEST(BoardTest, BoardSeenFromBehindIsNotDrawn) {
  const Camera camera = SmallCamera(false);
  const Board board;
  const Rigid3 behind = CameraFromBoard(board, 400.0, M_PI, 0.0);  // printed side away
  const RenderOptions options;
  std::mt19937_64 rng(5);
  const cv::Mat image = RenderBoard(camera, board, behind, options, rng);
  double max_dn = 0.0;
  cv::minMaxLoc(image, nullptr, &max_dn);
  EXPECT_EQ(max_dn, options.background_dn);
}

}  // namespace
}  // namespace tcpcal
