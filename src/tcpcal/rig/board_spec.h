// A planar calibration board as the user names it on the command line (`--board`):
//   chessboard:COLSxROWS:SQUARE_MM        inner corners, as cv::findChessboardCorners counts them
//   circles:COLSxROWS:SPACING_MM          symmetric circle grid (cv::findCirclesGrid)
//   circles:COLSxROWS:SPACING_MM:asym     asymmetric circle grid (CALIB_CB_ASYMMETRIC_GRID)
// COLS is the number of points along a row (OpenCV's patternSize.width), ROWS the number of rows.
// OpenCV's own left/right sample images are chessboard:9x6:S.
//
// Object points are in the `target` frame (docs/conventions.md): origin at the first
// corner/centre, x along a row, y from row to row, z = x cross y (away from a camera that sees
// the printed side upright, as OpenCV's poses have it; sim/board.h uses the same frame),
// board plane z = 0, in mm, in exactly the order OpenCV's detectors return image points
// (row-major, as samples/cpp/tutorial_code/calib3d/camera_calibration builds them). For the
// asymmetric grid, SPACING_MM is OpenCV's `squareSize` in that sample: point (row i, col j) is at
// ((2 j + i mod 2) * s, i * s, 0), so neighbours along a row are 2 s apart and the diagonal
// neighbour is at (s, s).
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace tcpcal {

// What calibrate-rig needs to know of a board to detect it and to calibrate with it. (The
// simulator's sim/board.h Board adds what rendering needs: dot size, paper margin.)
struct BoardSpec {
  enum class Type { kChessboard, kSymmetricCircles, kAsymmetricCircles };
  Type type = Type::kChessboard;
  int cols = 9;           // points per row (inner corners for a chessboard)
  int rows = 6;           // rows of points
  double pitch_mm = 1.0;  // square size (chessboard) or circle spacing (see header comment)

  // CHECKs cols, rows >= 2 (an asymmetric grid: >= 2 as well) and a finite positive pitch.
  void Check() const;
  int NumPoints() const { return cols * rows; }
  // The cols * rows points in OpenCV's order (see the header comment), mm, z = 0.
  std::vector<Eigen::Vector3d> ObjectPoints() const;
  // The `--board` text; ParseBoardSpec(ToString()) gives the same board.
  std::string ToString() const;
};

// Parses a board spec text. Throws InputError naming `field` (the CLI passes its flag) and what is
// wrong with the text ("expected chessboard:COLSxROWS:SQUARE_MM ...").
BoardSpec ParseBoardSpec(std::string_view text, const std::string& field = "board spec");

}  // namespace tcpcal
