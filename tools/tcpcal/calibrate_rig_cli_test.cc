// `tcpcal simulate-boards` then `tcpcal calibrate-rig` as a user runs them: the RMS grade of
// sharp views, and of views whose board moved between the two cameras' exposures. Few views
// (calibrate-rig's minimum of 6): a 1280 x 1024 board rendering is the expensive part.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_test_support.h"

namespace tcpcal::cli::testing {
namespace {

namespace fs = std::filesystem;

// calibrate-rig on DIR's pairs of the acceptance board (9x6 inner corners, 6 mm squares).
Result CalibrateRig(const fs::path& dir, const std::string& extra = "") {
  return Tcpcal("calibrate-rig --left '" + (dir / "left/*.png").string() + "' --right '" +
                (dir / "right/*.png").string() + "' --board chessboard:9x6:6 -o " +
                (dir / "rig.yaml").string() + " " + extra);
}

TEST(CalibrateRigCli, SharpViewsOfAFlatBoardAreGradedGood) {
  const fs::path dir = ScratchDir("boards_sharp") / "boards";
  const Result simulated =
      Tcpcal("simulate-boards --out " + dir.string() + " --board chessboard:9x6:6 --views 6");
  ASSERT_EQ(simulated.exit_code, 0) << Describe(simulated);
  EXPECT_EQ(simulated.out, "wrote 6 stereo pairs of chessboard:9x6:6 to " + dir.string() +
                               " (rig paper-2015, seed 1; truth_rig.yaml is the true rig)\n");
  for (const char* file : {"left/left01.png", "left/left06.png", "right/right06.png",
                           "truth_rig.yaml", "truth.json"}) {
    EXPECT_TRUE(fs::exists(dir / file)) << file;
  }
  const Result r = CalibrateRig(dir);
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  EXPECT_NE(r.out.find("stereo rig from 6 of 6 views"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\nRMS grade: good (at most 0.1 px"), std::string::npos) << r.out;
  // The truth is the paper-2015 rig: baseline 105.010 mm.
  const Result json = CalibrateRig(dir, "--json");
  ASSERT_EQ(json.exit_code, 0) << Describe(json);
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["rms_grade"], "good");
  EXPECT_NEAR(j["right_from_left"]["baseline_mm"].get<double>(), 105.010, 0.1);
}

// A board held by hand between free-running cameras: it moves between the left and the right
// exposure, no rig fits both, and the grade says to take the views again.
TEST(CalibrateRigCli, ABoardThatMovedBetweenTheExposuresIsGradedPoor) {
  const fs::path dir = ScratchDir("boards_moved") / "boards";
  const Result simulated = Tcpcal("simulate-boards --out " + dir.string() +
                                  " --board chessboard:9x6:6 --views 6 --motion-mm 0.15");
  ASSERT_EQ(simulated.exit_code, 0) << Describe(simulated);
  const Result r = CalibrateRig(dir);
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  EXPECT_NE(r.out.find("\nRMS grade: poor"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("take the views again"), std::string::npos) << r.out;
}

TEST(CalibrateRigCli, SimulateBoardsRefusesABoardLargerThanTheFieldOfView) {
  const fs::path dir = ScratchDir("boards_large") / "boards";
  const Result r =
      Tcpcal("simulate-boards --out " + dir.string() + " --board chessboard:9x6:20 --views 2");
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("the board does not fit in both images at 165.4 mm"), std::string::npos)
      << r.err;
  // A folder that is not its own is never written into.
  const Result refused = Tcpcal("simulate-boards --out " + fs::path(TCPCAL_SOURCE_DIR).string() +
                                " --board chessboard:9x6:6 --views 1");
  EXPECT_EQ(refused.exit_code, 2) << Describe(refused);
  EXPECT_NE(refused.err.find("is not a simulate-boards folder"), std::string::npos) << refused.err;
}

}  // namespace
}  // namespace tcpcal::cli::testing
