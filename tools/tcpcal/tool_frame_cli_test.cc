// The full tool frame as a user runs it: a three-disk tool simulated with a turned
// tool frame -> `calibrate` gives the TCP and the orientation within their sigmas of the truth,
// with tool data carrying the rotation; the frame convention flags; then the after-collision
// loop with orientation: `calibrate --cell`, `check` of the unchanged tool (PASS) and of a tool
// bumped by 0.8 mm and 0.5 deg (FAIL, the turn measured within its sigma), and the
// re-calibration that restores the bumped truth.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_test_support.h"

namespace {

namespace fs = std::filesystem;
using namespace tcpcal::cli::testing;  // NOLINT: the shared harness
using nlohmann::json;

fs::path Reference() {
  return SimulatedDataset("tf_reference",
                          "--seed 21 --tool three-disks --tool-rotation-deg 0,0,30");
}
fs::path Unbumped() {
  return SimulatedDataset("tf_unbumped",
                          "--seed 22 --tool three-disks --tool-rotation-deg 0,0,30 "
                          "--translations 0 --orientations 3");
}
fs::path Bumped() {
  return SimulatedDataset("tf_bumped",
                          "--seed 23 --tool three-disks --tool-rotation-deg 0,0,30 "
                          "--translations 0 --orientations 3 --bump-mm 0.8,0,0 --bump-deg 0.5");
}

Eigen::Quaterniond Quaternion(const json& wxyz) {
  return Eigen::Quaterniond(wxyz[0].get<double>(), wxyz[1].get<double>(), wxyz[2].get<double>(),
                            wxyz[3].get<double>());
}

Eigen::Vector3d Vector(const json& v) {
  return Eigen::Vector3d(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

// The estimate in tool.json against truth.json: TCP per axis within 3 sigma, the tool's z and
// x directions within 3.7 sigma (the 99.9 % radius of a 2-D Gaussian in sigma units).
void ExpectFrameWithinSigma(const json& tool, const json& truth) {
  const json& frame = tool.at("tool_frame");
  EXPECT_EQ(frame.at("frame"), "full");
  const Eigen::Vector3d tcp = Vector(frame["flange_from_tool"]["translation_mm"]);
  const Eigen::Vector3d gt_tcp = Vector(truth["flange_from_tool"]["translation_mm"]);
  for (int k = 0; k < 3; ++k)
    EXPECT_LT(std::abs(tcp(k) - gt_tcp(k)), 3.0 * tool["tcp_sigma_mm"][k].get<double>())
        << "axis " << k;
  const Eigen::Quaterniond q = Quaternion(frame["flange_from_tool"]["rotation_wxyz"]);
  const Eigen::Quaterniond gt_q = Quaternion(truth["flange_from_tool"]["rotation_wxyz"]);
  EXPECT_LT(AngleDeg(q * Eigen::Vector3d::UnitZ(), gt_q * Eigen::Vector3d::UnitZ()),
            3.7 * frame["axes_sigma_deg"]["z"].get<double>());
  EXPECT_LT(AngleDeg(q * Eigen::Vector3d::UnitX(), gt_q * Eigen::Vector3d::UnitX()),
            3.7 * frame["axes_sigma_deg"]["x"].get<double>());
}

TEST(ToolFrameCli, ThreeDisksGiveTheFullFrameWithinItsSigma) {
  const fs::path dir = ScratchDir("tf_full");
  const Result r =
      Tcpcal("calibrate " + Reference().string() + " --out " + (dir / "tool.json").string() +
             " --report " + (dir / "report.html").string());
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  EXPECT_NE(r.out.find("tool frame (all targets in one fit)"), std::string::npos);
  const json tool = json::parse(ReadAll(dir / "tool.json"));
  const json truth = json::parse(ReadAll(Reference() / "truth.json"));
  ExpectFrameWithinSigma(tool, truth);
  EXPECT_LT(tool["tool_frame"]["axes_sigma_deg"]["z"].get<double>(), 0.02);
  // The tool data carry the rotation: tool.json's flange_from_tool is the frame's.
  EXPECT_EQ(tool["flange_from_tool"]["rotation_wxyz"],
            tool["tool_frame"]["flange_from_tool"]["rotation_wxyz"]);
  const std::string abb = tool["tool_data"]["abb"];
  EXPECT_NE(abb.find("[0.96"), std::string::npos) << abb;  // q1 = cos(15 deg) = 0.9659
  EXPECT_NE(ReadAll(dir / "report.html").find("<h2>Tool frame</h2>"), std::string::npos);
  fs::remove_all(dir);
}

TEST(ToolFrameCli, ConventionFlagsTurnTheOutputFrame) {
  const fs::path dir = ScratchDir("tf_convention");
  const Result r = Tcpcal("calibrate " + Reference().string() + " --tool-x-toward a --out " +
                          (dir / "tool.json").string());
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const json tool = json::parse(ReadAll(dir / "tool.json"));
  const json truth = json::parse(ReadAll(Reference() / "truth.json"));
  // Target a sits at 60 deg from the declared x in the tool's xy plane: the user's x is the
  // true tool x turned 60 deg about z.
  const Eigen::Quaterniond q = Quaternion(tool["tool_frame"]["flange_from_tool"]["rotation_wxyz"]);
  const Eigen::Quaterniond gt_q = Quaternion(truth["flange_from_tool"]["rotation_wxyz"]);
  const Eigen::Vector3d expected_x =
      gt_q * Eigen::Vector3d(std::cos(M_PI / 3), std::sin(M_PI / 3), 0.0);
  EXPECT_LT(AngleDeg(q * Eigen::Vector3d::UnitX(), expected_x), 0.05);
  EXPECT_EQ(tool["tool_frame"]["x_toward"], "a");

  const Result unknown = Tcpcal("calibrate " + Reference().string() + " --tool-z-from nose");
  EXPECT_EQ(unknown.exit_code, 2) << Describe(unknown);
  EXPECT_NE(unknown.err.find("no target 'nose' (the tool has: tip, a, b)"), std::string::npos)
      << unknown.err;
  const Result at_tcp = Tcpcal("calibrate " + Reference().string() + " --tool-x-toward tip");
  EXPECT_EQ(at_tcp.exit_code, 2);
  EXPECT_NE(at_tcp.err.find("is at the TCP"), std::string::npos) << at_tcp.err;
  fs::remove_all(dir);
}

TEST(ToolFrameCli, CheckFindsTheTurnAndRecalibrationRestoresTheTruth) {
  const fs::path dir = ScratchDir("tf_after_collision");
  const std::string cell = (dir / "cell.json").string();
  const Result full = Tcpcal("calibrate " + Reference().string() + " --cell " + cell);
  ASSERT_EQ(full.exit_code, 0) << Describe(full);
  const json stored = json::parse(ReadAll(cell));
  EXPECT_EQ(stored["tool"]["frame"], "full");

  const Result same = Tcpcal("check " + Unbumped().string() + " --cell " + cell + " --json");
  ASSERT_EQ(same.exit_code, 0) << Describe(same);
  const json pass = json::parse(same.out);
  EXPECT_EQ(pass["status"], "pass");
  ASSERT_TRUE(pass["axis"].is_object());
  EXPECT_TRUE(pass["axis"]["passed"].get<bool>());
  EXPECT_DOUBLE_EQ(pass["significance_per_test"].get<double>(), 0.005);

  const Result hit = Tcpcal("check " + Bumped().string() + " --cell " + cell + " --json");
  ASSERT_EQ(hit.exit_code, 1) << Describe(hit);
  const json fail = json::parse(hit.out);
  EXPECT_EQ(fail["status"], "fail");
  EXPECT_FALSE(fail["axis"]["passed"].get<bool>());
  EXPECT_NEAR(fail["axis"]["angle_deg"].get<double>(), 0.5,
              4.0 * fail["axis"]["sigma_along_deviation_deg"].get<double>());
  EXPECT_NEAR(fail["deviation_norm_mm"].get<double>(), 0.8,
              4.0 * fail["sigma_along_deviation_mm"].get<double>());
  EXPECT_TRUE(fail.contains("tool_data"));

  const Result recal = Tcpcal("calibrate " + Bumped().string() + " --cell " + cell + " --out " +
                              (dir / "tool.json").string());
  ASSERT_EQ(recal.exit_code, 0) << Describe(recal);
  ExpectFrameWithinSigma(json::parse(ReadAll(dir / "tool.json")),
                         json::parse(ReadAll(Bumped() / "truth.json")));
  EXPECT_EQ(json::parse(ReadAll(cell))["tool"]["frame"], "full");

  fs::remove_all(dir);
}

}  // namespace
