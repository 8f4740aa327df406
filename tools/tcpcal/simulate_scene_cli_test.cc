// `tcpcal simulate --scene` and the cluttered scene's flags, run as a user runs them.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_test_support.h"

namespace tcpcal::cli {
namespace {

using testing::Describe;
using testing::ReadAll;
using testing::ScratchDir;
using testing::Tcpcal;
using json = nlohmann::json;

TEST(CliSimulateScene, ClutteredTruthRecordsTheSceneAndWhatEachCameraSaw) {
  const auto dir = ScratchDir("scene_cluttered");
  // A clean image of the cell is a picture like any other for the background.
  const auto clean = dir / "clean";
  auto r = Tcpcal("simulate --out " + clean.string() + " --translations 1 --orientations 0");
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  EXPECT_FALSE(json::parse(ReadAll(clean / "truth.json")).contains("scene"));

  const auto out = dir / "ds";
  r = Tcpcal("simulate --out " + out.string() +
             " --translations 1 --orientations 0 --scene cluttered --occlusion-fraction 1"
             " --rim-glint-fraction 1 --background " +
             (clean / "left" / "t01.png").string());
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const json truth = json::parse(ReadAll(out / "truth.json"));
  const json& scene = truth.at("scene");
  EXPECT_EQ(scene.at("kind"), "cluttered");
  EXPECT_EQ(scene.at("background"), "t01.png");
  EXPECT_EQ(scene.at("occlusion_fraction"), 1.0);
  EXPECT_EQ(scene.at("focus_depth_mm").size(), 2u);
  const json& pose = truth.at("poses")[0].at("scene");
  EXPECT_EQ(pose.at("cable"), true);
  EXPECT_NE(pose.at("rim_glint"), "none");
  EXPECT_GT(pose.at("occluded_fraction_left").get<double>(), 0.0);
  int screws = 0;
  for (const json& item : pose.at("items_left")) screws += item.at("kind") == "screw";
  EXPECT_EQ(screws, 4);
}

TEST(CliSimulateScene, BadSceneFlagsAreExitTwoNamingTheFlag) {
  const auto dir = ScratchDir("scene_bad");
  const std::string out = " --out " + (dir / "ds").string() + " --translations 1 --orientations 0";
  auto r = Tcpcal("simulate" + out + " --scene foggy");
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("--scene: expected clean or cluttered"), std::string::npos) << r.err;
  r = Tcpcal("simulate" + out + " --occlusion-fraction 0.1");
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("--occlusion-fraction: only with --scene cluttered"), std::string::npos)
      << r.err;
  r = Tcpcal("simulate" + out + " --scene cluttered --rim-glint-fraction 2");
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("--rim-glint-fraction: must be in [0, 1]"), std::string::npos) << r.err;
  r = Tcpcal("simulate" + out + " --scene cluttered --background " + (dir / "none.png").string());
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("none.png: --background: cannot read"), std::string::npos) << r.err;
  r = Tcpcal("simulate" + out + " --scene cluttered --marker sphere");
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("the first target must be a disk"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace tcpcal::cli
