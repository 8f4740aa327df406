// Simulated views of a calibration board held in front of a stereo rig, as a person takes them
// for `tcpcal calibrate-rig` (docs/first-calibration.md, section 2): the board near the point
// where the optical axes pass closest, turned towards the rig, tilted 20-40 degrees in varied
// directions, rolled a little and shifted within the common field of view, the whole sheet in
// both images. GenerateBoardPoses() draws the poses, RenderStereoBoardViews() renders them
// through the rig (board.h, renderer.h).
#pragma once

#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/rig/board_spec.h"
#include "tcpcal/sim/board.h"
#include "tcpcal/sim/renderer.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

// The simulator's board for a board spec as `calibrate-rig --board` names it: dots half the
// spacing across, paper margin_mm beyond the pattern (a quiet zone the detectors need; for a
// circle grid, whose margin counts from the outer dot centres, at least one spacing).
Board BoardFromSpec(const BoardSpec& spec, double margin_mm = 4.0);

struct BoardPoseOptions {
  int num_views = 15;  // poses to draw, >= 1
  // Distance of the board's centre in front of the left camera (sensor z), mm. 0: the depth at
  // which the optical axes pass closest (camera/stereo_geometry.h), the rig's working distance.
  double distance_mm = 0.0;
  double min_tilt_deg = 20.0;  // tilt of the board out of facing the rig, drawn uniformly in
  double max_tilt_deg = 40.0;  // [min, max] about an in-plane axis of uniform direction
  double max_roll_rad = 0.3;   // roll about the board normal, uniform in [-max, max]
  // Half-widths of the uniform shift of the board's centre in the sensor frame (x, y) and of its
  // depth about distance_mm, mm; the defaults suit the paper's 90 x 72 mm field of view.
  double shift_x_mm = 8.0;
  double shift_y_mm = 6.0;
  double depth_spread_mm = 12.0;
  // The whole sheet (board.h BoardSheetCorners) must be this far inside both images, px.
  double margin_px = 10.0;
  // Draws per requested pose before giving up (a board too large for the field of view).
  int max_draws_per_view = 1000;
  // CHECKs the counts, the tilt range within [0, 90) degrees, non-negative spreads and margin.
  void Check() const;
};

// left_from_board for each view, in the order drawn. The board frame is board.h's: seen
// face-on, x runs right and y down the image. kOutOfRange naming the distance when
// options.max_draws_per_view * num_views draws found too few poses whose sheet is in both
// images (the board too large, or the rig's images too small, for that distance), or when
// distance_mm is 0 and the optical axes never pass closest in front of the rig.
StatusOr<std::vector<Rigid3>> GenerateBoardPoses(const StereoRig& rig, const Board& board,
                                                 const BoardPoseOptions& options,
                                                 std::mt19937_64& rng);

struct StereoBoardImages {
  cv::Mat left;   // CV_8UC1, the left camera's size
  cv::Mat right;  // and the right camera's
};

// One stereo pair per pose: the board at left_from_board in the left image and at
// right_from_left * left_from_board (moved by motion_mm, below) in the right one, each through
// RenderBoard with `render` (blur, noise, quantisation). motion_mm > 0 moves the board between the
// two exposures by a Gaussian translation of that sigma per axis (mm, in the board frame), as a
// hand-held board does between free-running cameras: the views then disagree with any rig.
std::vector<StereoBoardImages> RenderStereoBoardViews(const StereoRig& rig, const Board& board,
                                                      const std::vector<Rigid3>& left_from_board,
                                                      const RenderOptions& render, double motion_mm,
                                                      std::mt19937_64& rng);

}  // namespace tcpcal
