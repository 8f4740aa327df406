// A first calibration as a new user runs it: results that would be wrong must not exit 0
// (the gross-misfit gate and the other readings of a pose file it tries, a tool's orientation
// kept from its existing tooldata), and what `detect`, the tool slots and `--explain` tell a
// newcomer. Planning a first calibration is plan_first_use_cli_test.cc.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_test_support.h"

namespace tcpcal::cli::first_calibration_test {
namespace {

namespace fs = std::filesystem;
using namespace tcpcal::cli::testing;  // NOLINT: the shared harness

// The paper-2015 cell, seed 1 (the demo's), simulated once per build.
fs::path PaperCell() { return SimulatedDataset("fc_paper_seed1", "--seed 1"); }

fs::path CopyOfPaperCell(const std::string& name) {
  const fs::path dir = ScratchDir(name);
  fs::copy(PaperCell(), dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  return dir;
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  return cells;
}

struct PoseRow {
  std::string id, kind;
  Eigen::Vector3d t_mm;
  Eigen::Quaterniond q;  // w, x, y, z as the abb file has it
};

std::vector<PoseRow> ReadAbbPoses(const fs::path& csv) {
  std::stringstream in(ReadAll(csv));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("id,x_mm,y_mm,z_mm,q1,q2,q3,q4", 0), 0u) << line;
  std::vector<PoseRow> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> c = SplitCsvLine(line);
    PoseRow r;
    r.id = c[0];
    r.t_mm = {std::stod(c[1]), std::stod(c[2]), std::stod(c[3])};
    r.q = Eigen::Quaterniond(std::stod(c[4]), std::stod(c[5]), std::stod(c[6]), std::stod(c[7]));
    r.kind = c.size() > 8 ? c[8] : "";
    rows.push_back(r);
  }
  return rows;
}

std::string Fixed(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6f", v);
  return buffer;
}

// The poses written as a common export does: the quaternion's numbers in the order x, y, z, w.
void WriteXyzwPoses(const std::vector<PoseRow>& rows, const fs::path& csv) {
  std::string text = "id,x_mm,y_mm,z_mm,q1,q2,q3,q4,kind\n";
  for (const PoseRow& r : rows) {
    text += r.id + "," + Fixed(r.t_mm.x()) + "," + Fixed(r.t_mm.y()) + "," + Fixed(r.t_mm.z()) +
            "," + Fixed(r.q.x()) + "," + Fixed(r.q.y()) + "," + Fixed(r.q.z()) + "," +
            Fixed(r.q.w()) + "," + r.kind + "\n";
  }
  WriteAll(csv, text);
}

nlohmann::json ReadJson(const fs::path& path) { return nlohmann::json::parse(ReadAll(path)); }

double TcpError(const nlohmann::json& tool, const fs::path& dataset) {
  const nlohmann::json truth = ReadJson(dataset / "truth.json");
  double sum2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double e = tool.at("tcp_mm")[i].get<double>() - truth.at("tcp_mm")[i].get<double>();
    sum2 += e * e;
  }
  return std::sqrt(sum2);
}

TEST(CliFirstCalibration, QuaternionWrittenXyzwIsAGrossMisfitThatNamesTheFormat) {
  const fs::path dir = CopyOfPaperCell("fc_xyzw");
  WriteXyzwPoses(ReadAbbPoses(dir / "poses.csv"), dir / "poses.csv");
  const Result r = Tcpcal("calibrate " + dir.string() + " --out " + (dir / "tool.json").string());
  EXPECT_EQ(r.exit_code, 1) << Describe(r);
  EXPECT_NE(r.out.find("result FAILED: the residuals are"), std::string::npos) << Describe(r);
  EXPECT_NE(r.out.find("1. the poses fit"), std::string::npos) << Describe(r);
  EXPECT_NE(r.out.find("with the quaternion read as x, y, z, w"), std::string::npos) << Describe(r);
  EXPECT_NE(r.out.find("pass --pose-format abb-xyzw"), std::string::npos) << Describe(r);
  EXPECT_NE(r.err.find("tcpcal: calibration failed"), std::string::npos) << Describe(r);
  const nlohmann::json tool = ReadJson(dir / "tool.json");
  EXPECT_EQ(tool.at("status"), "failed");
  EXPECT_EQ(tool.at("misfit").at("level"), "gross");
  EXPECT_GT(tool.at("misfit").at("factor").get<double>(),
            tool.at("misfit").at("gross_limit").get<double>());
  ASSERT_FALSE(tool.at("misfit").at("causes").empty());
  EXPECT_EQ(tool.at("misfit").at("causes")[0].at("pose_format"), "abb-xyzw");
  // Turned the wrong way, every tilt misfits with its rotation as a kinematic error would: only
  // the reading that fits tells them apart.
  EXPECT_GT(tool.at("misfit").at("rotation_trend_share").get<double>(), 0.9);
  EXPECT_NE(r.out.find("and another reading of the pose file fits better: the result is wrong"),
            std::string::npos)
      << Describe(r);

  // The fix it names works: the same folder read as x, y, z, w calibrates near the truth.
  const Result fixed = Tcpcal("calibrate " + dir.string() + " --pose-format abb-xyzw --out " +
                              (dir / "tool.json").string());
  ASSERT_EQ(fixed.exit_code, 0) << Describe(fixed);
  const nlohmann::json good = ReadJson(dir / "tool.json");
  EXPECT_EQ(good.at("status"), "ok");
  EXPECT_NE(good.at("misfit").at("level"), "gross");
  EXPECT_LT(TcpError(good, dir), 0.15);
}

TEST(CliFirstCalibration, KukaAnglesWithAAndCExchangedNameThatFix) {
  // The same poses as a KUKA CSV whose A and C columns were exchanged (rx, ry, rz written as
  // A, B, C), calibrated from the simulator's observations.
  const fs::path dir = CopyOfPaperCell("fc_kuka_ac");
  std::string text = "id,x_mm,y_mm,z_mm,a_deg,b_deg,c_deg,kind\n";
  for (const PoseRow& r : ReadAbbPoses(dir / "poses.csv")) {
    const Eigen::Vector3d zyx = r.q.toRotationMatrix().eulerAngles(2, 1, 0) * 180.0 / M_PI;
    text += r.id + "," + Fixed(r.t_mm.x()) + "," + Fixed(r.t_mm.y()) + "," + Fixed(r.t_mm.z()) +
            "," + Fixed(zyx.z()) + "," + Fixed(zyx.y()) + "," + Fixed(zyx.x()) + "," + r.kind +
            "\n";
  }
  WriteAll(dir / "kuka.csv", text);
  const Result r =
      Tcpcal("calibrate --preset paper-2015 --poses " + (dir / "kuka.csv").string() +
             " --pose-format kuka --observations " + (dir / "observations.csv").string());
  // The turned poses are excluded as gross outliers and the design left is refused: the refusal
  // names the misreading as the cause, not the design's fix.
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("but the likely cause is the pose file: the poses fit"), std::string::npos)
      << Describe(r);
  EXPECT_NE(r.err.find("with A and C exchanged"), std::string::npos) << Describe(r);
  EXPECT_NE(r.err.find("exchange the A and C values"), std::string::npos) << Describe(r);
}

TEST(CliFirstCalibration, ModerateKinematicErrorStaysBelowTheGrossLimit) {
  // A robot whose kinematic model is off: the residuals exceed the noise model (moderate, the
  // sigmas inflated), the result stands.
  const fs::path dir = SimulatedDataset(
      "fc_kinematic_0.3",
      "--seed 41 --kinematic-errors --kinematic-error-mm 0.3 --kinematic-error-deg 0.03");
  const Result r = Tcpcal("calibrate " + dir.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("status"), "ok");
  EXPECT_EQ(j.at("misfit").at("level"), "moderate") << j.at("misfit").dump();
  EXPECT_LT(j.at("misfit").at("factor").get<double>(),
            j.at("misfit").at("gross_limit").get<double>());
  EXPECT_TRUE(j.at("misfit").at("causes").empty());
}

TEST(CliFirstCalibration, AnArmFarOffItsKinematicModelKeepsItsResultBeyondTheGrossLimit) {
  // 1 mm / 0.1 deg per joint parameter (an arm never calibrated), twelve tilts: the residuals
  // are 34 x the noise model, beyond the gross limit, but they follow the pose's rotation.
  const fs::path dir =
      SimulatedDataset("fc_kinematic_1.0",
                       "--seed 9 --orientations 12 --kinematic-errors --kinematic-error-mm 1 "
                       "--kinematic-error-deg 0.1");
  const Result r = Tcpcal("calibrate " + dir.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("status"), "ok");
  const nlohmann::json& misfit = j.at("misfit");
  EXPECT_EQ(misfit.at("level"), "moderate") << misfit.dump();
  EXPECT_GT(misfit.at("factor").get<double>(), misfit.at("gross_limit").get<double>());
  EXPECT_GT(misfit.at("rotation_trend_share").get<double>(), 0.5);
  EXPECT_LT(misfit.at("rotation_trend_share_probability").get<double>(), 1e-3);
  bool noted = false;
  for (const auto& w : j.at("warnings"))
    noted = noted || w.get<std::string>().find("the robot's kinematic model is far off") !=
                         std::string::npos;
  EXPECT_TRUE(noted) << j.at("warnings").dump();
  // The sigma says the wander, not the noise model.
  EXPECT_GT(j.at("tcp_95_radius_mm").get<double>(), 1.0);
}

TEST(CliFirstCalibration, ARigFileOffIsGrossBecauseTheMisfitDoesNotFollowTheRotation) {
  // The right camera's principal point 40 px off its calibration: the residuals are about 50 x
  // the noise model and almost none of it grows with the pose's rotation.
  const fs::path dir = CopyOfPaperCell("fc_rig_off");
  std::string rig = ReadAll(dir / "rig.yaml");
  const std::string cx = "6.3595716900000002e+02";
  ASSERT_NE(rig.find(cx), std::string::npos);
  rig.replace(rig.find(cx), cx.size(), "6.7595716900000002e+02");
  WriteAll(dir / "rig.yaml", rig);
  const Result r = Tcpcal("calibrate " + dir.string() + " --out " + (dir / "tool.json").string());
  EXPECT_EQ(r.exit_code, 1) << Describe(r);
  EXPECT_NE(r.out.find("), where a robot's kinematic error concentrates it: the result is wrong"),
            std::string::npos)
      << Describe(r);
  EXPECT_NE(r.out.find("the rig file is not this rig's"), std::string::npos) << Describe(r);
  const nlohmann::json tool = ReadJson(dir / "tool.json");
  EXPECT_EQ(tool.at("misfit").at("level"), "gross");
  EXPECT_LT(tool.at("misfit").at("rotation_trend_share").get<double>(), 0.05);
}

TEST(CliFirstCalibration, CleanDataAreConsistent) {
  const Result r = Tcpcal("calibrate " + PaperCell().string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("misfit").at("level"), "consistent") << j.at("misfit").dump();
}

const char* const kBentTorch =
    "PERS tooldata tWeld:=[TRUE,[[1.2,0,230],[0.965926,0,0.258819,0]],"
    "[2.5,[10,0,50],[1,0,0,0],0,0,0]];";

TEST(CliFirstCalibration, AbbTooldataKeepsTheBentTorchsOrientation) {
  const fs::path dir = ScratchDir("fc_torch");
  const Result r = Tcpcal("calibrate " + PaperCell().string() + " --abb-tooldata '" + kBentTorch +
                          "' --out " + (dir / "tool.json").string());
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  EXPECT_NE(r.out.find("is kept from --abb-tooldata"), std::string::npos) << Describe(r);
  const nlohmann::json tool = ReadJson(dir / "tool.json");
  const std::string abb = tool.at("tool_data").at("abb");
  EXPECT_NE(abb.find("[0.965926,0.000000,0.258819,0.000000]"), std::string::npos) << abb;
  const std::string kuka = tool.at("tool_data").at("kuka");
  EXPECT_NE(kuka.find("B 29.9999"), std::string::npos) << kuka;
  EXPECT_NEAR(tool.at("flange_from_tool").at("rotation_wxyz")[2].get<double>(), 0.258819, 1e-6);

  const Result t =
      Tcpcal(std::string("tooldata --tcp-mm 1,2,3 --abb-tooldata '") + kBentTorch + "' --json");
  ASSERT_EQ(t.exit_code, 0) << Describe(t);
  EXPECT_NE(t.out.find("[[1.000000,2.000000,3.000000],[0.965926,0.000000,0.258819,0.000000]]"),
            std::string::npos)
      << Describe(t);
}

TEST(CliFirstCalibration, DetectSaysWhichCandidateIsTheAnswerAndWhy) {
  const std::string image = (PaperCell() / "left" / "o03.png").string();
  const std::string detect =
      "detect " + image + " --preset paper-2015 --camera left --marker-diameter-mm 6";
  const Result open = Tcpcal(detect);
  ASSERT_EQ(open.exit_code, 0) << Describe(open);
  EXPECT_NE(open.out.find("no answer: both poses fit one ellipse equally"), std::string::npos)
      << Describe(open);
  // With the disk's approximate normal (towards the camera), the answer and the evidence.
  const Result chosen = Tcpcal(detect + " --normal-in-camera 0,0,-1");
  ASSERT_EQ(chosen.exit_code, 0) << Describe(chosen);
  EXPECT_TRUE(std::regex_search(
      chosen.out, std::regex("the answer is pose [12]: its normal is [0-9.]+ deg from "
                             "--normal-in-camera \\(pose [12]: [0-9.]+ deg\\)")))
      << Describe(chosen);
  // "Towards the camera" is a vague normal for a disk seen 37 deg obliquely: the output says so.
  EXPECT_NE(chosen.out.find("a weak choice"), std::string::npos) << Describe(chosen);
}

TEST(CliFirstCalibration, ToolNumberChoosesTheSlotsAndTheDefaultsAreNamed) {
  const Result defaults = Tcpcal("calibrate " + PaperCell().string());
  ASSERT_EQ(defaults.exit_code, 0) << Describe(defaults);
  EXPECT_NE(defaults.out.find("tool data (the default slots TOOL_DATA[1], UTOOL 1, Yaskawa tool "
                              "0: pasting overwrites the tool stored there; --tool-number N"),
            std::string::npos)
      << Describe(defaults);
  const Result chosen = Tcpcal("calibrate " + PaperCell().string() + " --tool-number 4");
  ASSERT_EQ(chosen.exit_code, 0) << Describe(chosen);
  EXPECT_NE(chosen.out.find("\ntool data:\n"), std::string::npos) << Describe(chosen);
  EXPECT_NE(chosen.out.find("TOOL_DATA[4]="), std::string::npos) << Describe(chosen);
  EXPECT_NE(chosen.out.find("UTOOL 4:"), std::string::npos) << Describe(chosen);
  EXPECT_NE(chosen.out.find("tool 4:"), std::string::npos) << Describe(chosen);
  const Result bad = Tcpcal("tooldata --tcp-mm 0,0,165 --tool-number 11");
  EXPECT_EQ(bad.exit_code, 2) << Describe(bad);
  EXPECT_NE(bad.err.find("--tool-number: expected 1..10"), std::string::npos) << Describe(bad);
}

TEST(CliFirstCalibration, ExplainGlossesEachFigure) {
  const Result r = Tcpcal("calibrate " + PaperCell().string() + " --explain");
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  for (const char* term : {"tcp_95_radius_mm", "sensor_from_base", "rms_px", "misfit"})
    EXPECT_TRUE(std::regex_search(r.out, std::regex(std::string("\\n  ") + term + " +[a-z]")))
        << term << "\n"
        << Describe(r);
}

TEST(CliFirstCalibration, SimulateAndDemoRunAgainIntoAFolderHoldingTheirOwnOutputs) {
  const fs::path scratch = ScratchDir("fc_rerun");
  const fs::path dir = scratch / "cell";
  ASSERT_EQ(Tcpcal("simulate --out " + dir.string() + " --seed 7").exit_code, 0);
  const Result cal =
      Tcpcal("calibrate " + dir.string() + " --out " + (dir / "tool.json").string() + " --report " +
             (dir / "report.html").string() + " --cell " + (dir / "cell.json").string());
  ASSERT_EQ(cal.exit_code, 0) << Describe(cal);
  ASSERT_TRUE(fs::exists(dir / "tcpcal-history.sqlite"));
  const Result again = Tcpcal("simulate --out " + dir.string() + " --seed 7");
  EXPECT_EQ(again.exit_code, 0) << Describe(again);
  EXPECT_TRUE(fs::exists(dir / "tool.json"));  // the user's results are kept
  EXPECT_TRUE(fs::exists(dir / "cell.json"));

  const fs::path demo = scratch / "demo";
  const Result first = Tcpcal("demo --out " + demo.string());
  ASSERT_EQ(first.exit_code, 0) << Describe(first);
  const Result second = Tcpcal("demo --out " + demo.string());
  EXPECT_EQ(second.exit_code, 0) << Describe(second);

  // A file tcpcal did not write is still refused, and kept.
  WriteAll(dir / "notes.json", "{\"owner\": \"me\"}\n");
  const Result foreign = Tcpcal("simulate --out " + dir.string() + " --seed 7");
  EXPECT_EQ(foreign.exit_code, 2) << Describe(foreign);
  EXPECT_NE(foreign.err.find("notes.json: not written by tcpcal"), std::string::npos)
      << Describe(foreign);
  EXPECT_TRUE(fs::exists(dir / "notes.json"));
}

}  // namespace
}  // namespace tcpcal::cli::first_calibration_test
