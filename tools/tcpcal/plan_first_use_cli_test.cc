// Planning a first calibration as a new user does: a plan outside the useful range (a target
// too small to measure, a predicted radius far above useful) is refused unless forced, the
// example start the help prints is accepted, and the tilts of a check are planned against a
// stored cell.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>

#include "cli_test_support.h"

namespace tcpcal::cli::plan_first_use_test {
namespace {

namespace fs = std::filesystem;
using namespace tcpcal::cli::testing;  // NOLINT: the shared harness

// The paper-2015 cell, seed 1 (the demo's), simulated once per build.
fs::path PaperCell() { return SimulatedDataset("fc_paper_seed1", "--seed 1"); }

const char* const kPlanStart = "'[[1037.526042,0,1384.185389],[0.382683,0,0.923880,0]]'";

TEST(CliPlanFirstUse, PlanRefusesATargetTooSmallToMeasureUnlessForced) {
  const fs::path out = ScratchDir("fc_plan_small");
  const std::string args = std::string("plan --preset paper-2015 --start ") + kPlanStart +
                           " --tcp-mm 0,0,165 --marker-diameter-mm 0.4 --out " + out.string();
  const Result r = Tcpcal(args);
  EXPECT_EQ(r.exit_code, 1) << Describe(r);
  EXPECT_NE(r.err.find("px across in the left image"), std::string::npos) << Describe(r);
  EXPECT_NE(r.err.find("a larger target (at least"), std::string::npos) << Describe(r);
  EXPECT_NE(r.err.find("pass --force"), std::string::npos) << Describe(r);
  EXPECT_FALSE(fs::exists(out / "poses.csv"));
  const Result forced = Tcpcal(args + " --force");
  EXPECT_EQ(forced.exit_code, 0) << Describe(forced);
  EXPECT_TRUE(fs::exists(out / "poses.csv"));
}

TEST(CliPlanFirstUse, PlanRefusesAPredictedRadiusFarAboveUseful) {
  const Result r = Tcpcal(std::string("plan --preset paper-2015 --start ") + kPlanStart +
                          " --tcp-mm 0,0,165 --robot-sigma-mm 0.5");
  EXPECT_EQ(r.exit_code, 1) << Describe(r);
  EXPECT_NE(r.err.find("the predicted 95 % radius is"), std::string::npos) << Describe(r);
  const Result fine =
      Tcpcal(std::string("plan --preset paper-2015 --start ") + kPlanStart + " --tcp-mm 0,0,165");
  EXPECT_EQ(fine.exit_code, 0) << Describe(fine);
  EXPECT_EQ(fine.err.find("warning"), std::string::npos) << Describe(fine);
}

TEST(CliPlanFirstUse, PlanHelpsStartExampleIsAccepted) {
  const Result help = Tcpcal("plan --help");
  ASSERT_EQ(help.exit_code, 0) << Describe(help);
  std::smatch m;
  const std::string text = help.out;
  ASSERT_TRUE(std::regex_search(text, m, std::regex("e\\.g\\.\\s+('[^']+')\\s+\\(abb\\)")))
      << help.out;
  const Result r = Tcpcal("plan --preset paper-2015 --tcp-mm 0,0,165 --start " + m[1].str());
  EXPECT_EQ(r.exit_code, 0) << "the help's example " << m[1].str() << "\n" << Describe(r);
}

TEST(CliPlanFirstUse, PlanPlansTheTiltsOfACheckAgainstAStoredCell) {
  const std::string tilts = std::string("plan --start ") + kPlanStart +
                            " --tcp-mm 0,0,165 --translations 0 --orientations 3";
  const Result singular = Tcpcal(tilts + " --preset paper-2015");
  EXPECT_EQ(singular.exit_code, 2) << Describe(singular);
  EXPECT_NE(singular.err.find("tilts alone cannot tell where the sensor is"), std::string::npos)
      << Describe(singular);
  EXPECT_NE(singular.err.find("--cell cell.json"), std::string::npos) << Describe(singular);

  const fs::path dir = ScratchDir("fc_plan_cell");
  const Result cal =
      Tcpcal("calibrate " + PaperCell().string() + " --cell " + (dir / "cell.json").string());
  ASSERT_EQ(cal.exit_code, 0) << Describe(cal);
  const Result check = Tcpcal(tilts + " --cell " + (dir / "cell.json").string());
  EXPECT_EQ(check.exit_code, 0) << Describe(check);
  EXPECT_NE(check.out.find("plan: 3 poses (0 translations, 3 tilts)"), std::string::npos)
      << Describe(check);
  EXPECT_NE(check.out.find("95 % radius"), std::string::npos) << Describe(check);
}

}  // namespace
}  // namespace tcpcal::cli::plan_first_use_test
