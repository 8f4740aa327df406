// The command line as a user meets it: build/tcpcal run as a process, its exit code, stdout,
// stderr and the files it writes. One simulated dataset folder (6 + 6 poses of the
// paper-2015 cell, written once per build by `tcpcal simulate`) is shared by the tests; each
// test that changes a dataset works on its own copy.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_test_support.h"

namespace {

namespace fs = std::filesystem;

using namespace tcpcal::cli::testing;  // NOLINT: the shared harness

// The shared dataset: simulated once per build into a unique folder and renamed into place,
// so that tests running in parallel never see it half-written.
const fs::path& SharedDataset(const std::string& marker = "disk") {
  static std::map<std::string, fs::path> cache;
  auto it = cache.find(marker);
  if (it != cache.end()) return it->second;
  const fs::path final_dir = fs::path(TCPCAL_BINARY_DIR) / "cli_test_data" / marker;
  if (!fs::exists(final_dir / "truth.json")) {
    const fs::path tmp = fs::path(TCPCAL_BINARY_DIR) / "cli_test_data" /
                         (marker + ".tmp" + std::to_string(::getpid()));
    fs::remove_all(tmp);
    fs::create_directories(tmp.parent_path());
    const std::string extra = marker == "sphere" ? " --marker sphere --marker-diameter-mm 10" : "";
    const Result r = Tcpcal("simulate --seed 5 --out " + tmp.string() + extra);
    EXPECT_EQ(r.exit_code, 0) << Describe(r);
    std::error_code ec;
    fs::rename(tmp, final_dir, ec);  // fails harmlessly when another test was first
    if (ec) fs::remove_all(tmp);
  }
  return cache[marker] = final_dir;
}

fs::path CopyOfDataset(const std::string& name) {
  const fs::path dir = ScratchDir(name);
  fs::copy(SharedDataset(), dir,
           fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  return dir;
}

void ExpectBadInput(const Result& r, const std::string& message) {
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find(message), std::string::npos) << "stderr lacks \"" << message << "\"\n"
                                                    << Describe(r);
}

// Within 3 sigma per axis of the simulator's truth.
void ExpectTcpNearTruth(const nlohmann::json& result, const fs::path& dataset) {
  const nlohmann::json truth = nlohmann::json::parse(ReadAll(dataset / "truth.json"));
  const nlohmann::json& gt = truth.at("tcp_mm");
  for (int i = 0; i < 3; ++i) {
    const double error = result.at("tcp_mm")[i].get<double>() - gt[i].get<double>();
    const double sigma = result.at("tcp_sigma_mm")[i].get<double>();
    EXPECT_GT(sigma, 0.0);
    EXPECT_LT(std::abs(error), 3.0 * sigma) << "axis " << i;
  }
}

TEST(CliCalibrate, DatasetFolderCompareWritesToolJsonAndReportNearTruth) {
  const fs::path dir = ScratchDir("compare");
  const fs::path tool_json = dir / "tool.json", report = dir / "report.html";
  const Result r = Tcpcal("calibrate " + SharedDataset().string() + " --compare --json --out " +
                          tool_json.string() + " --report " + report.string());
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const nlohmann::json printed = nlohmann::json::parse(r.out);
  const nlohmann::json written = nlohmann::json::parse(ReadAll(tool_json));
  EXPECT_EQ(printed.at("tcp_mm"), written.at("tcp_mm"));
  EXPECT_EQ(written.at("method"), "ml");
  EXPECT_EQ(written.at("status"), "ok");
  for (const char* key : {"tcp_sigma_mm", "tcp_95_radius_mm", "sensor_from_base", "rms_px",
                          "poses_used", "rejected_poses", "warnings", "tool_data"})
    EXPECT_TRUE(written.contains(key)) << key;
  EXPECT_EQ(written.at("poses_used"), 12);
  ASSERT_EQ(written.at("compare").size(), 3u);
  EXPECT_EQ(written.at("compare")[1].at("method"), "paper");
  EXPECT_EQ(written.at("compare")[2].at("method"), "linear");
  EXPECT_NE(written.at("tool_data").at("abb").get<std::string>().find("PERS tooldata"),
            std::string::npos);
  ExpectTcpNearTruth(written, SharedDataset());
  const std::string html = ReadAll(report);
  EXPECT_NE(html.find("</html>"), std::string::npos);
  EXPECT_NE(html.find("paper"), std::string::npos);  // the comparison table
}

TEST(CliCalibrate, SphereTargetFolderWithinThreeSigmaOfTruth) {
  const fs::path& dataset = SharedDataset("sphere");
  const Result r = Tcpcal("calibrate " + dataset.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  ExpectTcpNearTruth(nlohmann::json::parse(r.out), dataset);
}

TEST(CliCalibrate, FailedQualityGateExitsOneAndStillWritesTheResultMarkedFailed) {
  const fs::path dir = ScratchDir("gate");
  const fs::path tool_json = dir / "tool.json";
  const Result r = Tcpcal("calibrate " + SharedDataset().string() +
                          " --max-sigma-mm 0.0001 --out " + tool_json.string());
  EXPECT_EQ(r.exit_code, 1) << Describe(r);
  EXPECT_NE(r.out.find("quality gate FAILED"), std::string::npos) << Describe(r);
  const nlohmann::json written = nlohmann::json::parse(ReadAll(tool_json));
  EXPECT_EQ(written.at("status"), "failed");
  EXPECT_FALSE(written.at("quality_gate").at("passed").get<bool>());
}

TEST(CliCalibrate, ExistingAbbTooldataKeepsItsLoad) {
  const std::string existing =
      "PERS tooldata torch := [TRUE,[[0,0,100],[1,0,0,0]],[2.5,[10,0,50],[1,0,0,0],0,0,0]];";
  const Result r =
      Tcpcal("calibrate " + SharedDataset().string() + " --json --abb-tooldata '" + existing + "'");
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const std::string abb = nlohmann::json::parse(r.out).at("tool_data").at("abb");
  EXPECT_NE(abb.find("PERS tooldata torch"), std::string::npos) << abb;
  EXPECT_NE(abb.find("[2.5,[10,0,50],[1,0,0,0],0,0,0]]"), std::string::npos) << abb;
  EXPECT_EQ(abb.find("[0,0,100]"), std::string::npos) << abb;
}

TEST(CliCalibrate, MissingImageSkipsThatPoseByNameAndGoesOn) {
  const fs::path dir = CopyOfDataset("missing_image");
  fs::remove(dir / "left" / "o03.png");
  const Result r = Tcpcal("calibrate " + dir.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("poses_used"), 11);
  ASSERT_EQ(j.at("skipped_poses").size(), 1u);
  EXPECT_EQ(j.at("skipped_poses")[0].at("id"), "o03");
  EXPECT_NE(j.at("skipped_poses")[0].at("reason").get<std::string>().find("o03.png"),
            std::string::npos);
}

// ---- bad input: exit 2, a message naming what is wrong, and no output file touched --------

TEST(CliBadInput, MissingDatasetFolder) {
  ExpectBadInput(Tcpcal("calibrate /nonexistent/tcpcal-dataset"), "/nonexistent/tcpcal-dataset");
}

TEST(CliBadInput, MissingRigYaml) {
  const fs::path dir = CopyOfDataset("no_rig");
  fs::remove(dir / "rig.yaml");
  ExpectBadInput(Tcpcal("calibrate " + dir.string()), "rig.yaml");
}

TEST(CliBadInput, NonUnitQuaternionNamesFileLineAndField) {
  const fs::path dir = CopyOfDataset("bad_quaternion");
  std::string poses = ReadAll(dir / "poses.csv");
  // Line 2 is the first pose: scale its q1 so the quaternion is no longer unit.
  const size_t line2 = poses.find('\n') + 1;
  const size_t end2 = poses.find('\n', line2);
  std::string row = poses.substr(line2, end2 - line2);
  std::vector<std::string> cells;
  std::stringstream ss(row);
  for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  cells[4] = "0.9";
  row.clear();
  for (size_t i = 0; i < cells.size(); ++i) row += (i ? "," : "") + cells[i];
  poses.replace(line2, end2 - line2, row);
  WriteAll(dir / "poses.csv", poses);
  const Result r = Tcpcal("calibrate " + dir.string());
  ExpectBadInput(r, "poses.csv:2");
  EXPECT_NE(r.err.find("unit"), std::string::npos) << Describe(r);
}

TEST(CliBadInput, UrPosesInMillimetres) {
  const fs::path dir = ScratchDir("ur_mm");
  WriteAll(dir / "poses.csv",
           "id,x_m,y_m,z_m,rx_rad,ry_rad,rz_rad\n"
           "t00,940.0,0.0,1455.0,0,1.5708,0\n");
  WriteAll(dir / "obs.csv", "id,u_left,v_left,u_right,v_right\nt00,640,512,640,512\n");
  const Result r =
      Tcpcal("calibrate --preset paper-2015 --pose-format ur --poses " +
             (dir / "poses.csv").string() + " --observations " + (dir / "obs.csv").string());
  ExpectBadInput(r, "poses.csv:2");
  EXPECT_NE(r.err.find("metres"), std::string::npos) << Describe(r);
}

TEST(CliBadInput, JointsWithoutRobot) {
  const fs::path dir = ScratchDir("joints");
  WriteAll(dir / "poses.csv", "id,j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg\nt00,0,0,0,0,30,0\n");
  WriteAll(dir / "obs.csv", "id,u_left,v_left,u_right,v_right\nt00,640,512,640,512\n");
  ExpectBadInput(
      Tcpcal("calibrate --preset paper-2015 --pose-format joints --poses " +
             (dir / "poses.csv").string() + " --observations " + (dir / "obs.csv").string()),
      "robot");
}

TEST(CliBadInput, UnknownRobot) {
  ExpectBadInput(Tcpcal("calibrate " + SharedDataset().string() + " --robot irb9999"),
                 "--robot: expected irb2400");
}

TEST(CliBadInput, MalformedObservationNamesLineAndField) {
  const fs::path dir = ScratchDir("bad_obs");
  WriteAll(dir / "obs.csv", "id,u_left,v_left,u_right,v_right\nt00,640,abc,640,512\n");
  ExpectBadInput(
      Tcpcal("calibrate --preset paper-2015 --poses " + (SharedDataset() / "poses.csv").string() +
             " --observations " + (dir / "obs.csv").string()),
      "obs.csv:2");
}

TEST(CliBadInput, NegativeMarkerDiameter) {
  ExpectBadInput(Tcpcal("calibrate " + SharedDataset().string() + " --marker-diameter-mm -1"),
                 "--marker-diameter-mm");
}

TEST(CliBadInput, ZeroToolMassIsRefusedAsAbbDoes) {
  ExpectBadInput(Tcpcal("calibrate " + SharedDataset().string() + " --mass-kg 0"), "mass");
}

TEST(CliBadInput, OutputIntoMissingFolderFailsBeforeWork) {
  ExpectBadInput(
      Tcpcal("calibrate " + SharedDataset().string() + " --out /nonexistent/dir/tool.json"),
      "/nonexistent/dir");
}

TEST(CliBadInput, ExistingOutputFileSurvivesBadInput) {
  const fs::path dir = ScratchDir("keep");
  WriteAll(dir / "tool.json", "previous result\n");
  const Result r = Tcpcal("calibrate " + SharedDataset().string() +
                          " --pose-format nonsense --out " + (dir / "tool.json").string());
  ExpectBadInput(r, "nonsense");
  EXPECT_EQ(ReadAll(dir / "tool.json"), "previous result\n");
}

TEST(CliBadInput, TooFewPosesForThePaperMethodIsRefused) {
  const fs::path dir = CopyOfDataset("no_translations");
  // Keep only the orientation poses: the paper's method needs pure translations.
  std::istringstream in(ReadAll(dir / "poses.csv"));
  std::string line, out;
  std::getline(in, line);
  out = line + "\n";
  while (std::getline(in, line))
    if (line.rfind("o", 0) == 0) out += line + "\n";
  WriteAll(dir / "poses.csv", out);
  const Result r = Tcpcal("calibrate " + dir.string() + " --method paper");
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("translation"), std::string::npos) << Describe(r);
}

TEST(CliBadInput, UnknownFlagIsExitTwo) {
  EXPECT_EQ(Tcpcal("calibrate --no-such-flag").exit_code, 2);
}

}  // namespace
