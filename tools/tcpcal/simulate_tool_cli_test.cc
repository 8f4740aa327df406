// `tcpcal simulate --tool` and `--tool-rotation-deg`, run as a user runs them.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_test_support.h"

namespace tcpcal::cli {
namespace {

using testing::Describe;
using testing::ReadAll;
using testing::ScratchDir;
using testing::Tcpcal;
using json = nlohmann::json;

TEST(CliSimulateTool, ThreeDisksOnARotatedToolWriteTheirTargetsAndTheRotation) {
  const auto dir = ScratchDir("three_disks");
  const auto out = dir / "ds";
  const auto r = Tcpcal("simulate --out " + out.string() +
                        " --translations 1 --orientations 1 --tool three-disks"
                        " --tool-rotation-deg 0,0,20");
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const json meta = json::parse(ReadAll(out / "dataset.json"));
  ASSERT_EQ(meta.at("targets").size(), 3u);
  EXPECT_EQ(meta.at("targets")[0].at("id"), "tip");
  EXPECT_EQ(meta.at("targets")[1].at("id"), "a");
  EXPECT_EQ(meta.at("targets")[2].at("diameter_mm"), 8.0);
  const json truth = json::parse(ReadAll(out / "truth.json"));
  EXPECT_EQ(truth.at("targets"), meta.at("targets"));
  // A 20 deg turn about z: w = cos 10 deg, z = sin 10 deg.
  const json& q = truth.at("flange_from_tool").at("rotation_wxyz");
  EXPECT_NEAR(q[0].get<double>(), std::cos(10.0 * M_PI / 180.0), 1e-12);
  EXPECT_NEAR(q[3].get<double>(), std::sin(10.0 * M_PI / 180.0), 1e-12);
  EXPECT_EQ(truth.at("poses")[0].at("gt_targets").size(), 3u);
}

TEST(CliSimulateTool, BadToolFlagsAreExitTwoNamingTheFlag) {
  const auto dir = ScratchDir("bad_tool");
  const std::string out = " --out " + (dir / "ds").string() + " --translations 1 --orientations 0";
  auto r = Tcpcal("simulate" + out + " --tool four-disks");
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("--tool: expected one of disk, sphere, three-disks"), std::string::npos)
      << r.err;
  r = Tcpcal("simulate" + out + " --tool three-disks --marker sphere");
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("--marker: only with --tool disk"), std::string::npos) << r.err;
  r = Tcpcal("simulate" + out + " --tool-rotation-deg 0,0,200");
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("--tool-rotation-deg"), std::string::npos) << r.err;
  // A turn that takes a disk out of an image names the pose.
  r = Tcpcal("simulate --out " + (dir / "ds").string() +
             " --tool three-disks --tool-rotation-deg 0,0,-30");
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("leaves the image"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace tcpcal::cli
