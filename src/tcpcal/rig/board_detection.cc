#include "tcpcal/rig/board_detection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

// The shortest distance between neighbours along rows and columns of the detected grid, px.
double ShortestNeighbourDistance(const std::vector<cv::Point2f>& corners, int cols, int rows) {
  double shortest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const cv::Point2f& p = corners[i * cols + j];
      if (j + 1 < cols) shortest = std::min(shortest, cv::norm(corners[i * cols + j + 1] - p));
      if (i + 1 < rows) shortest = std::min(shortest, cv::norm(corners[(i + 1) * cols + j] - p));
    }
  }
  return shortest;
}

std::vector<Eigen::Vector2d> ToEigen(const std::vector<cv::Point2f>& points) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(points.size());
  for (const cv::Point2f& p : points) out.emplace_back(p.x, p.y);
  return out;
}

std::optional<std::vector<cv::Point2f>> FindChessboard(const cv::Mat& gray, const BoardSpec& board,
                                                       const BoardDetectionOptions& options) {
  const cv::Size pattern(board.cols, board.rows);
  std::vector<cv::Point2f> corners;
  if (options.chessboard_sector_based) {
    if (!cv::findChessboardCornersSB(
            gray, pattern, corners,
            cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY)) {
      return std::nullopt;
    }
    return corners;
  }
  if (!cv::findChessboardCorners(gray, pattern, corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    return std::nullopt;
  }
  int half_window = options.subpix_half_window_px;
  if (half_window == 0) {
    const double spacing = ShortestNeighbourDistance(corners, board.cols, board.rows);
    half_window = std::clamp(static_cast<int>(0.3 * spacing), 3, 15);
  }
  cv::cornerSubPix(gray, corners, cv::Size(half_window, half_window), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                    options.subpix_max_iterations, options.subpix_epsilon_px));
  return corners;
}

std::optional<std::vector<cv::Point2f>> FindCircles(const cv::Mat& gray, const BoardSpec& board) {
  const cv::Size pattern(board.cols, board.rows);
  const int flags = board.type == BoardSpec::Type::kAsymmetricCircles ? cv::CALIB_CB_ASYMMETRIC_GRID
                                                                      : cv::CALIB_CB_SYMMETRIC_GRID;
  // The default blob detector caps blobs at 5000 px^2: close-up circles (a few mm at 165 mm
  // through a 12 mm lens) are larger than that.
  cv::SimpleBlobDetector::Params params;
  params.maxArea = static_cast<float>(gray.total()) / 4.0f;
  params.minArea = 9.0f;
  const cv::Ptr<cv::FeatureDetector> detector = cv::SimpleBlobDetector::create(params);
  std::vector<cv::Point2f> centres;
  if (cv::findCirclesGrid(gray, pattern, centres, flags, detector)) return centres;
  // The blob detector looks for dark blobs; retro-reflective or back-lit targets are bright.
  cv::Mat inverted;
  cv::bitwise_not(gray, inverted);
  if (cv::findCirclesGrid(inverted, pattern, centres, flags, detector)) return centres;
  return std::nullopt;
}

}  // namespace

void BoardDetectionOptions::Check() const {
  TCPCAL_CHECK_MSG(subpix_half_window_px >= 0, "subpix_half_window_px=" << subpix_half_window_px);
  TCPCAL_CHECK_MSG(subpix_max_iterations > 0, "subpix_max_iterations=" << subpix_max_iterations);
  TCPCAL_CHECK_MSG(subpix_epsilon_px > 0.0, "subpix_epsilon_px=" << subpix_epsilon_px);
}

StatusOr<std::vector<Eigen::Vector2d>> DetectBoard(const cv::Mat& image, const BoardSpec& board,
                                                   const BoardDetectionOptions& options) {
  board.Check();
  options.Check();
  TCPCAL_CHECK_MSG(
      !image.empty() && image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3),
      "DetectBoard needs an 8-bit 1- or 3-channel image");
  cv::Mat gray = image;
  if (image.channels() == 3) cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  const std::optional<std::vector<cv::Point2f>> points = board.type == BoardSpec::Type::kChessboard
                                                             ? FindChessboard(gray, board, options)
                                                             : FindCircles(gray, board);
  if (!points) {
    return NotFound((board.type == BoardSpec::Type::kChessboard ? "chessboard " : "circle grid ") +
                    std::to_string(board.cols) + "x" + std::to_string(board.rows) + " not found");
  }
  TCPCAL_CHECK(static_cast<int>(points->size()) == board.NumPoints());
  return ToEigen(*points);
}

}  // namespace tcpcal
