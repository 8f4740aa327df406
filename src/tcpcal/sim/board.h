// Planar calibration boards as OpenCV detects them (rig/rig_calibration.h calibrates the rig from
// these): chessboards (cv::findChessboardCorners) and symmetric / asymmetric circle grids
// (cv::findCirclesGrid), rendered with the renderer's exact area coverage (renderer.h).
//
// Board frame (`target` in docs/conventions.md): origin at the first object point OpenCV
// returns, x along a row of the pattern, y from row to row, z = x cross y. The printed side is
// the one seen from -z: a camera with camera_from_board = (identity, [0, 0, d]), d > 0, sees it
// upright, x to the right and y down, exactly as OpenCV's object points (x, y, 0) assume.
//
// Colours: the paper is RenderOptions::foreground_dn, the ink (black squares, dots) and
// everything off the board is background_dn. Default levels give a white board with black
// squares/dots in a dark room.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <random>
#include <vector>

#include "tcpcal/camera/camera.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/sim/renderer.h"

namespace tcpcal {

enum class BoardType {
  kChessboard,         // cols x rows inner corners; squares of side spacing_mm
  kSymmetricCircles,   // cols x rows dots on a square grid of pitch spacing_mm
  kAsymmetricCircles,  // OpenCV's asymmetric grid: row i has dots at x = (2 j + i % 2) spacing
};

struct Board {
  BoardType type = BoardType::kChessboard;
  // OpenCV's patternSize (width = cols, height = rows): inner corners of a chessboard, dots per
  // row and rows of a circle grid. For an asymmetric grid, rows counts the staggered rows (e.g.
  // OpenCV's sample board is cols 4, rows 11).
  int cols = 9;
  int rows = 6;
  double spacing_mm = 20.0;       // chessboard square side; circle grid spacing (OpenCV squareSize)
  double dot_diameter_mm = 10.0;  // circle grids only: dot diameter
  // White paper beyond the pattern: beyond the outer squares of a chessboard (OpenCV needs a
  // light border around the black squares), beyond the outermost dot centres of a circle grid.
  double margin_mm = 20.0;
  // CHECKs counts >= 2, positive sizes, dots narrower than the spacing, a margin that keeps the
  // outer dots on the paper.
  void Check() const;
  cv::Size PatternSize() const { return {cols, rows}; }
};

// The pattern's points in the board frame (mm, z = 0) in OpenCV's order: row by row, each row
// left to right, point (j, i) at (j s, i s) for chessboards and symmetric grids and at
// ((2 j + i % 2) s, i s) for asymmetric grids, s = spacing_mm. This is the order
// cv::findChessboardCorners / cv::findCirclesGrid report for a board seen upright (see the
// frame above); board_test.cc detects rendered boards and checks it.
std::vector<Eigen::Vector3d> BoardObjectPoints(const Board& board);

// The corners of the paper sheet in the board frame (mm, z = 0): the pattern's extent (one
// square beyond the inner corners of a chessboard, the outermost dot centres of a circle grid)
// plus margin_mm on every side, in the order (x0, y0), (x1, y0), (x1, y1), (x0, y1).
std::array<Eigen::Vector3d, 4> BoardSheetCorners(const Board& board);

// The board as a scene primitive (its outline, the chessboard lines or dot outlines as edges;
// colour by the board-plane point each ray hits). nullopt when the board is seen from behind
// or edge-on, or wholly behind the camera. CHECKs it does not straddle the camera plane.
std::optional<ScenePrimitive> MakeBoardPrimitive(const Camera& camera, const Board& board,
                                                 const Rigid3& camera_from_board,
                                                 const RenderOptions& options);

// One image of a board: MakeBoardPrimitive, then RenderScene (blur, noise, quantisation).
cv::Mat RenderBoard(const Camera& camera, const Board& board, const Rigid3& camera_from_board,
                    const RenderOptions& options, std::mt19937_64& rng);

}  // namespace tcpcal
