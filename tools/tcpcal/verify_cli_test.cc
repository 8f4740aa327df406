// tcpcal plan --verify, simulate --verify and verify, run as a user runs them.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_test_support.h"

namespace tcpcal::cli::testing {
namespace {

namespace fs = std::filesystem;

// The simulator's true TCP (sim/cell.h kPaperTcpInFlangeMm); its default nominal TCP,
// [0, 0, 165], is 0.6 mm from it.
constexpr const char* kTrueTcp = "0.1245 0.2543 165.5307";

TEST(VerifyCli, ATcpThatIsRightPassesAndOneThatIsOffFails) {
  const fs::path good = SimulatedDataset(
      "verify_good", std::string("--verify --seed 3 --nominal-tcp-mm ") + kTrueTcp);
  const fs::path off = SimulatedDataset("verify_off", "--verify --seed 3");
  const fs::path dir = ScratchDir("verify");
  const std::string history = (dir / "h.sqlite").string();

  const Result pass = Tcpcal("verify " + good.string() + " --history " + history +
                             " --tool-name torch --tcp-mm 0.1245,0.2543,165.5307");
  EXPECT_EQ(pass.exit_code, 0) << Describe(pass);
  EXPECT_NE(pass.out.find("PASS: the tip stayed within"), std::string::npos) << pass.out;
  EXPECT_NE(pass.out.find("along axis: RMS"), std::string::npos) << pass.out;
  EXPECT_NE(pass.out.find("history: record 1"), std::string::npos) << pass.out;

  const fs::path report = dir / "verify.html";
  const Result fail = Tcpcal("verify " + off.string() + " --json --history " + history +
                             " --report " + report.string());
  EXPECT_EQ(fail.exit_code, 1) << Describe(fail);
  const nlohmann::json j = nlohmann::json::parse(fail.out);
  EXPECT_EQ(j["status"], "fail");
  EXPECT_EQ(j["tolerance_mm"], 0.1);
  ASSERT_EQ(j["work_points"].size(), 1u);
  const nlohmann::json& w = j["work_points"][0];
  EXPECT_EQ(w["work_point"], "v");
  EXPECT_EQ(w["poses"].size(), 8u);
  EXPECT_GT(w["max_mm"].get<double>(), 0.1);
  EXPECT_GE(w["max_mm"].get<double>(), w["rms_mm"].get<double>());
  EXPECT_TRUE(w["along_axis_rms_mm"].is_number());
  EXPECT_TRUE(w["poses"][0]["deviation_in_sensor_mm"].is_array());
  EXPECT_EQ(j["history_record"], 2);
  EXPECT_TRUE(j["tcp_mm"].is_null());

  // The measured wander is the simulator's, within 10 % (truth.json's verification figures).
  const nlohmann::json truth = nlohmann::json::parse(ReadAll(off / "truth.json"));
  EXPECT_NEAR(w["rms_mm"].get<double>() / truth["verification"]["gt_wander_rms_mm"].get<double>(),
              1.0, 0.10);

  const std::string html = ReadAll(report);
  EXPECT_NE(html.find("FAIL"), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);

  const Result listed = Tcpcal("history --history " + history);
  EXPECT_EQ(listed.exit_code, 0) << Describe(listed);
  EXPECT_NE(listed.out.find("verify"), std::string::npos) << listed.out;
}

TEST(VerifyCli, BadInputIsExitTwo) {
  const Result no_input = Tcpcal("verify");
  EXPECT_EQ(no_input.exit_code, 2) << Describe(no_input);
  EXPECT_NE(no_input.err.find("give a dataset folder DIR"), std::string::npos) << no_input.err;
  const fs::path good = SimulatedDataset(
      "verify_good", std::string("--verify --seed 3 --nominal-tcp-mm ") + kTrueTcp);
  const Result tolerance = Tcpcal("verify " + good.string() + " --tolerance-mm -1");
  EXPECT_EQ(tolerance.exit_code, 2) << Describe(tolerance);
  EXPECT_NE(tolerance.err.find("--tolerance-mm"), std::string::npos) << tolerance.err;
  const Result poses =
      Tcpcal("simulate --out " + ScratchDir("v2").string() + " --verify --verify-poses 2");
  EXPECT_EQ(poses.exit_code, 2) << Describe(poses);
  EXPECT_NE(poses.err.find("--verify-poses"), std::string::npos) << poses.err;
  const Result without =
      Tcpcal("simulate --out " + ScratchDir("v3").string() + " --verify-max-deg 20");
  EXPECT_EQ(without.exit_code, 2) << Describe(without);
  EXPECT_NE(without.err.find("only with --verify"), std::string::npos) << without.err;
}

TEST(VerifyCli, PlanWritesTheVerificationProgramsAtTwoWorkPoints) {
  const fs::path dir = ScratchDir("plan_verify");
  const std::string start = "'[[1037.53,0,1384.19],[0.382683,0,0.923880,0]]'";
  const std::string second = "'[[1037.53,40,1384.19],[0.382683,0,0.923880,0]]'";
  const Result r = Tcpcal("plan --verify --start " + start + " --second-start " + second +
                          " --preset paper-2015 --tcp-mm 0.1,0.25,165.5 --robot irb2400 --out " +
                          dir.string() + " --name tcpcal_verify");
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  EXPECT_NE(r.out.find("16 reorientations within 30.0 deg"), std::string::npos) << r.out;
  const std::string poses = ReadAll(dir / "poses.csv");
  EXPECT_NE(poses.find("v08,"), std::string::npos) << poses;
  EXPECT_NE(poses.find("w01,"), std::string::npos) << poses;
  const std::string rapid = ReadAll(dir / "tcpcal_verify.mod");
  EXPECT_NE(rapid.find("verification: 8 reorientations within 30.000 deg about the TCP "
                       "[0.100,0.250,165.500] mm at 2 work points"),
            std::string::npos)
      << rapid;
  EXPECT_TRUE(fs::exists(dir / "tcpcal_verify.src"));
  EXPECT_TRUE(fs::exists(dir / "tcpcal_verify.script"));

  const Result socket = Tcpcal("plan --verify --start " + start +
                               " --preset paper-2015 --tcp-mm 0,0,165 --capture socket --json");
  ASSERT_EQ(socket.exit_code, 0) << Describe(socket);
  const nlohmann::json j = nlohmann::json::parse(socket.out);
  EXPECT_EQ(j["work_points"][0]["poses"].size(), 8u);
  const Result lonely = Tcpcal("plan --start " + start + " --second-start " + second +
                               " --preset paper-2015 --tcp-mm 0,0,165");
  EXPECT_EQ(lonely.exit_code, 2) << Describe(lonely);
}

}  // namespace
}  // namespace tcpcal::cli::testing
