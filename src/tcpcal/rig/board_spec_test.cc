#include "tcpcal/rig/board_spec.h"

#include <gtest/gtest.h>

#include <string>

#include "tcpcal/util/input_error.h"

namespace tcpcal {
namespace {

TEST(BoardSpecTest, ParsesEveryKind) {
  const BoardSpec chessboard = ParseBoardSpec("chessboard:9x6:25");
  EXPECT_EQ(chessboard.type, BoardSpec::Type::kChessboard);
  EXPECT_EQ(chessboard.cols, 9);
  EXPECT_EQ(chessboard.rows, 6);
  EXPECT_EQ(chessboard.pitch_mm, 25.0);
  const BoardSpec circles = ParseBoardSpec("circles:7x5:2.5");
  EXPECT_EQ(circles.type, BoardSpec::Type::kSymmetricCircles);
  EXPECT_EQ(circles.pitch_mm, 2.5);
  const BoardSpec asym = ParseBoardSpec("circles:4x11:1.5e1:asym");
  EXPECT_EQ(asym.type, BoardSpec::Type::kAsymmetricCircles);
  EXPECT_EQ(asym.cols, 4);
  EXPECT_EQ(asym.rows, 11);
  EXPECT_EQ(asym.pitch_mm, 15.0);
}

TEST(BoardSpecTest, ToStringRoundTrips) {
  for (const char* text : {"chessboard:9x6:6", "circles:7x5:2.5", "circles:4x11:0.1:asym"}) {
    const BoardSpec board = ParseBoardSpec(text);
    const BoardSpec again = ParseBoardSpec(board.ToString());
    EXPECT_EQ(again.type, board.type) << text;
    EXPECT_EQ(again.cols, board.cols) << text;
    EXPECT_EQ(again.rows, board.rows) << text;
    EXPECT_EQ(again.pitch_mm, board.pitch_mm) << text;
  }
  EXPECT_EQ(ParseBoardSpec("circles:4x11:0.1:asym").ToString(), "circles:4x11:0.1:asym");
}

// Each malformed text is rejected with a message naming the field and the offending part.
TEST(BoardSpecTest, RejectsMalformedTextNamingThePart) {
  const std::pair<const char*, const char*> cases[] = {
      {"chessboard:9x6", "expected chessboard:COLSxROWS"},
      {"chessboard:9x6:25:asym", "only circles boards"},
      {"checkerboard:9x6:25", "unknown board type 'checkerboard'"},
      {"chessboard:9*6:25", "size '9*6'"},
      {"chessboard:9x1:25", "size '9x1'"},
      {"chessboard:9x-6:25", "size '9x-6'"},
      {"chessboard:9x6:0", "pitch '0'"},
      {"chessboard:9x6:25mm", "pitch '25mm'"},
      {"circles:4x11:15:asymm", "unexpected 'asymm'"},
      {"", "expected chessboard"},
      {"chessboard:100000x100000:25", "has a side beyond 1000"},
      {"chessboard:99999999999x6:25", "size '99999999999x6'"},
      {"chessboard:9x6:1e308", "outside [0.1, 1000] mm"},
      {"chessboard:9x6:-1e308", "pitch '-1e308'"},
      {"chessboard:9x6:1e-320", "pitch '1e-320'"},
      {"chessboard:9x6:nan", "pitch 'nan'"},
      {"chessboard:9x6:inf", "pitch 'inf'"},
  };
  for (const auto& [text, expected] : cases) {
    try {
      ParseBoardSpec(text, "--board");
      ADD_FAILURE() << "accepted '" << text << "'";
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("field --board"), std::string::npos) << message;
      EXPECT_NE(message.find(expected), std::string::npos) << message;
    }
  }
}

// OpenCV's order (samples/cpp/tutorial_code/calib3d/camera_calibration): row-major, x along a
// row; the asymmetric grid shifts odd rows by one spacing.
TEST(BoardSpecTest, ObjectPointsInOpenCvOrder) {
  const std::vector<Eigen::Vector3d> chessboard =
      ParseBoardSpec("chessboard:9x6:25").ObjectPoints();
  ASSERT_EQ(chessboard.size(), 54u);
  EXPECT_EQ(chessboard[0], Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(chessboard[1], Eigen::Vector3d(25, 0, 0));
  EXPECT_EQ(chessboard[9], Eigen::Vector3d(0, 25, 0));
  EXPECT_EQ(chessboard[53], Eigen::Vector3d(200, 125, 0));
  const std::vector<Eigen::Vector3d> asym = ParseBoardSpec("circles:4x11:10:asym").ObjectPoints();
  ASSERT_EQ(asym.size(), 44u);
  EXPECT_EQ(asym[1], Eigen::Vector3d(20, 0, 0));
  EXPECT_EQ(asym[4], Eigen::Vector3d(10, 10, 0));
  EXPECT_EQ(asym[43], Eigen::Vector3d(60, 100, 0));
}

}  // namespace
}  // namespace tcpcal
