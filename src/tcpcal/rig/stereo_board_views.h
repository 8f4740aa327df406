// The input of a stereo rig calibration: the same board pose seen by the left and the right
// camera. PairStereoImages() matches left and right image files, DetectStereoBoards() reads them
// and finds the board (board_detection.h) in both. Neither stops at a bad file: each skipped
// file gets one message naming it, and the rest goes on (issue 4: "named per-file messages").
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

#include "tcpcal/rig/board_detection.h"
#include "tcpcal/rig/board_spec.h"

namespace tcpcal {

// One board pose seen by both cameras. Points are in BoardSpec::ObjectPoints() order, px.
struct StereoBoardView {
  std::string name;  // for messages and the per-view table, e.g. "left03.png|right03.png"
  std::vector<Eigen::Vector2d> left_px;
  std::vector<Eigen::Vector2d> right_px;
};

// A view from the two cameras' detections (each in its detector's order). For chessboards and
// symmetric grids the right points are reversed when their first-to-last direction opposes the
// left one's: their 180-degree ambiguity would otherwise pair different physical points. This
// assumes the cameras are not rolled by more than 90 degrees against each other (true of
// side-by-side rigs). OpenCV orders asymmetric grids uniquely, so those are left as they are.
StereoBoardView MakeStereoBoardView(std::string name, std::vector<Eigen::Vector2d> left_px,
                                    std::vector<Eigen::Vector2d> right_px, const BoardSpec& board);

struct StereoImagePair {
  std::filesystem::path left;
  std::filesystem::path right;
};

struct StereoImagePairing {
  std::vector<StereoImagePair> pairs;
  std::vector<std::string> messages;  // one per file left without a partner, and how we paired
};

// Pairs left and right image files. Both lists are sorted first (by path, lexicographically).
// - Equal counts: the i-th left file goes with the i-th right file (sorted file order, as
//   OpenCV's stereo_calib sample does with left01..left14 / right01..right14).
// - Different counts: a message says so, then files are matched by identical file name
//   (left/img07.png with right/img07.png) when any names are shared, else by the frame number
//   (the last run of digits in the file stem: left07.png with right07.png). Every file without a
//   partner gets a message naming it. Files whose stems have no digits stay unpaired.
StereoImagePairing PairStereoImages(std::vector<std::filesystem::path> left,
                                    std::vector<std::filesystem::path> right);

struct StereoBoardDetections {
  std::vector<StereoBoardView> views;
  cv::Size left_size;   // image size of the first readable left image, px
  cv::Size right_size;  // and right image
  // One per bad file (both files of a pair are examined), naming it and why: unreadable image,
  // board not found, image size differing from the first image of that camera.
  std::vector<std::string> messages;
};

// Reads every pair (grayscale) and detects the board in both images; a pair is kept only when
// both detections succeed, and becomes a view by MakeStereoBoardView (named
// "LEFT_FILE|RIGHT_FILE", file names without directories).
StereoBoardDetections DetectStereoBoards(const std::vector<StereoImagePair>& pairs,
                                         const BoardSpec& board,
                                         const BoardDetectionOptions& options = {});

}  // namespace tcpcal
