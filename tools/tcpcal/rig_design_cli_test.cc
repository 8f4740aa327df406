// `tcpcal rig design` as a user runs it: the paper's cell, a target too small to be useful
// (exit 1, with the target sizes that would be), and bad flags (exit 2).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cli_test_support.h"

namespace tcpcal::cli::testing {
namespace {

TEST(RigDesignCli, ThePaperCell) {
  const Result r = Tcpcal("rig design --distance-mm 165 --fov-mm 90");
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  EXPECT_NE(r.out.find("focal length:         2346.7 px"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the 6 mm disk is 85.3 px across: useful"), std::string::npos) << r.out;
  const Result json = Tcpcal("rig design --distance-mm 165 --fov-mm 90 --json");
  ASSERT_EQ(json.exit_code, 0) << Describe(json);
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_NEAR(j["focal_px"].get<double>(), 2346.667, 1e-3);
  EXPECT_EQ(j["target_useful"], true);
  EXPECT_NEAR(j["sigma_mm"]["along"].get<double>(), 0.01806, 1e-5);
}

// A wide lens far away: a 6 mm disk at 1354 mm is 2.4 px across, too small to calibrate with.
TEST(RigDesignCli, ATargetTooSmallIsExitOneWithTheSizesThatWouldDo) {
  const Result r = Tcpcal("rig design --distance-mm 1354 --fov-mm 3200");
  EXPECT_EQ(r.exit_code, 1) << Describe(r);
  EXPECT_NE(r.out.find("the 6 mm disk is 2.4 px across: NOT useful"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("a disk of 20.00 mm to"), std::string::npos) << r.out;
}

TEST(RigDesignCli, BadFlagsAreExitTwo) {
  const Result pixels = Tcpcal("rig design --distance-mm 165 --fov-mm 90 --pixels 1280");
  EXPECT_EQ(pixels.exit_code, 2) << Describe(pixels);
  EXPECT_NE(pixels.err.find("--pixels: expected WIDTHxHEIGHT"), std::string::npos) << pixels.err;
  const Result fov = Tcpcal("rig design --distance-mm 165 --fov-mm 0");
  EXPECT_EQ(fov.exit_code, 2) << Describe(fov);
  EXPECT_NE(fov.err.find("--fov-mm: must be a positive number"), std::string::npos) << fov.err;
}

}  // namespace
}  // namespace tcpcal::cli::testing
