#include "tcpcal/sim/board_views.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "tcpcal/camera/stereo_geometry.h"
#include "tcpcal/camera/testing/paper_rig.h"
#include "tcpcal/rig/board_spec.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

// Every drawn pose as documented: its tilt away from facing the rig in [20, 40] degrees, its
// depth within the spread of the rig's working distance, its whole sheet inside both images.
TEST(BoardViewsTest, PosesAreTiltedWithinTheRangeAndTheSheetIsInBothImages) {
  const StereoRig rig = testing::PaperRig();
  const Board board = BoardFromSpec(ParseBoardSpec("chessboard:9x6:6"));
  BoardPoseOptions options;
  options.num_views = 40;
  std::mt19937_64 rng(3);
  const StatusOr<std::vector<Rigid3>> poses = GenerateBoardPoses(rig, board, options, rng);
  ASSERT_TRUE(poses.ok()) << poses.status().ToString();
  ASSERT_EQ(poses->size(), 40u);
  const double working_distance_mm =
      DescribeStereoRig(rig).closest_approach->distance_along_left_mm;
  const Eigen::Vector3d bisector =
      (Eigen::Vector3d::UnitZ() + rig.right_from_left.rotation.inverse() * Eigen::Vector3d::UnitZ())
          .normalized();
  const Eigen::Vector3d centre_in_board(4.0 * 6.0, 2.5 * 6.0, 0.0);
  for (const Rigid3& left_from_board : *poses) {
    const Eigen::Vector3d normal = left_from_board.rotation * Eigen::Vector3d::UnitZ();
    const double tilt_deg = std::acos(std::clamp(normal.dot(bisector), -1.0, 1.0)) * kRadToDeg;
    EXPECT_GE(tilt_deg, 20.0 - 1e-9);
    EXPECT_LE(tilt_deg, 40.0 + 1e-9);
    const Eigen::Vector3d centre_in_left = left_from_board * centre_in_board;
    EXPECT_LE(std::abs(centre_in_left.z() - working_distance_mm), 12.0);
    for (const Eigen::Vector3d& corner : BoardSheetCorners(board)) {
      EXPECT_TRUE(rig.left.IsInImage(*rig.left.Project(left_from_board * corner), 10.0));
      EXPECT_TRUE(rig.right.IsInImage(
          *rig.right.Project(rig.right_from_left * left_from_board * corner), 10.0));
    }
  }
}

TEST(BoardViewsTest, ABoardLargerThanTheFieldOfViewIsOutOfRange) {
  const StereoRig rig = testing::PaperRig();
  BoardPoseOptions options;
  options.num_views = 2;
  options.max_draws_per_view = 50;
  std::mt19937_64 rng(1);
  const StatusOr<std::vector<Rigid3>> poses =
      GenerateBoardPoses(rig, BoardFromSpec(ParseBoardSpec("chessboard:9x6:20")), options, rng);
  ASSERT_FALSE(poses.ok());
  EXPECT_EQ(poses.status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(poses.status().message(),
            "the board does not fit in both images at 165.4 mm: 0 of 2 views found in 100 draws "
            "(a smaller board, or farther away)");
}

TEST(BoardViewsTest, ACircleGridKeepsAQuietZoneOfOneSpacing) {
  const Board board = BoardFromSpec(ParseBoardSpec("circles:4x11:3:asym"));
  EXPECT_EQ(board.type, BoardType::kAsymmetricCircles);
  EXPECT_EQ(board.margin_mm, 4.0);
  EXPECT_EQ(BoardFromSpec(ParseBoardSpec("circles:4x5:10")).margin_mm, 10.0);
  EXPECT_EQ(BoardFromSpec(ParseBoardSpec("circles:4x5:10")).dot_diameter_mm, 5.0);
}

}  // namespace
}  // namespace tcpcal
