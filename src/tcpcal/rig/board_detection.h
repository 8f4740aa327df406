// Finding a calibration board (board_spec.h) in one image with OpenCV: chessboard corners
// (cv::findChessboardCorners + cv::cornerSubPix, or cv::findChessboardCornersSB) and circle-grid
// centres (cv::findCirclesGrid, dark-on-light first, then the inverted image for bright circles).
// The image points come back in BoardSpec::ObjectPoints() order, in pixels, OpenCV's convention
// (integer coordinates are pixel centres).
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "tcpcal/rig/board_spec.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct BoardDetectionOptions {
  // Chessboards only. false: cv::findChessboardCorners, then cv::cornerSubPix (the pair OpenCV's
  // stereo_calib sample uses); true: cv::findChessboardCornersSB with CALIB_CB_ACCURACY.
  bool chessboard_sector_based = false;
  // cornerSubPix half window, px. 0 = automatic: 0.3 x the shortest distance between
  // neighbouring corners, clamped to [3, 15], so the window never reaches the next corner.
  int subpix_half_window_px = 0;
  // cornerSubPix stops after this many iterations or when a step is below this, px.
  int subpix_max_iterations = 100;
  double subpix_epsilon_px = 1e-4;
  void Check() const;
};

// The board's points in an 8-bit image (grayscale; 3-channel images are converted).
// kNotFound when the full pattern is not found (a partly visible board is not found).
StatusOr<std::vector<Eigen::Vector2d>> DetectBoard(const cv::Mat& image, const BoardSpec& board,
                                                   const BoardDetectionOptions& options = {});

}  // namespace tcpcal
