#include "tcpcal/controller/tool_data.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "tcpcal/controller/testing/printed_pose_tolerance.h"
#include "tcpcal/controller/vendor_pose.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/testing/input_error_message.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using testing::ErrorOf;
using ::testing::HasSubstr;
using testing::PrintedPoseTolerance;
using testing::PrintedPoseToleranceFor;
using ::testing::StartsWith;

void ExpectNear(const Rigid3& a, const Rigid3& b, PoseConvention c) {
  const PrintedPoseTolerance tol = PrintedPoseToleranceFor(c);
  EXPECT_LE(TranslationDistance(a, b), tol.translation_mm) << PoseConventionName(c);
  EXPECT_LE(RotationDistance(a, b), tol.rotation_rad) << PoseConventionName(c);
}

// Realistic tools (up to 400 mm, any orientation), each parsed back from every vendor's text.
TEST(ToolData, EveryControllerParsesBackToTheSameTool) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> length(-400.0, 400.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
    const Rigid3 flange_from_tool(q.normalized(),
                                  Eigen::Vector3d(length(rng), length(rng), length(rng)));
    const ToolData data = FormatToolData(flange_from_tool);
    ExpectNear(ParseVendorPose(PoseConvention::kAbb, data.abb), flange_from_tool,
               PoseConvention::kAbb);
    ExpectNear(ParseVendorPose(PoseConvention::kKuka, data.kuka), flange_from_tool,
               PoseConvention::kKuka);
    ExpectNear(ParseVendorPose(PoseConvention::kFanuc, data.fanuc), flange_from_tool,
               PoseConvention::kFanuc);
    ExpectNear(ParseVendorPose(PoseConvention::kYaskawa, data.yaskawa), flange_from_tool,
               PoseConvention::kYaskawa);
    ExpectNear(ParseVendorPose(PoseConvention::kUr, data.ur), flange_from_tool,
               PoseConvention::kUr);
    if (HasFailure()) break;
  }
}

// The paper's TCP (Table 1, run 1), written out: the exact texts a user pastes.
TEST(ToolData, PaperTcpTexts) {
  const Rigid3 tool = Rigid3::Translation(Eigen::Vector3d(0.1245, 0.2543, 165.5307));
  ToolDataOptions options;
  options.abb_name = "tStereo";
  options.abb_mass_kg = 0.8;
  options.abb_cog_mm = Eigen::Vector3d(0, 0, 80);
  options.kuka_tool_number = 3;
  options.fanuc_utool_number = 2;
  options.yaskawa_tool_number = 5;
  const ToolData d = FormatToolData(tool, options);
  EXPECT_EQ(d.abb,
            "PERS tooldata tStereo := [TRUE,[[0.124500,0.254300,165.530700],[1.000000,0.000000,"
            "0.000000,0.000000]],[0.800000,[0.000000,0.000000,80.000000],[1,0,0,0],0,0,0]];");
  EXPECT_EQ(d.kuka,
            "TOOL_DATA[3]={X 0.124500,Y 0.254300,Z 165.530700,A 0.000000,B 0.000000,C 0.000000}");
  EXPECT_EQ(d.fanuc, "X 0.124500 Y 0.254300 Z 165.530700 W 0.000000 P 0.000000 R 0.000000");
  EXPECT_EQ(d.yaskawa, "X 0.124500 Y 0.254300 Z 165.530700 Rx 0.000000 Ry 0.000000 Rz 0.000000");
  EXPECT_EQ(d.ur, "set_tcp(p[0.000124,0.000254,0.165531,0.000000,0.000000,0.000000])");

  const nlohmann::ordered_json j = ToolDataJson(d);
  EXPECT_EQ(j["abb"], d.abb);
  EXPECT_EQ(j["kuka"], d.kuka);
  EXPECT_EQ(j["fanuc"]["utool"], 2);
  EXPECT_EQ(j["fanuc"]["text"], d.fanuc);
  EXPECT_EQ(j["yaskawa"]["tool"], 5);
  EXPECT_EQ(j["ur"], d.ur);
  EXPECT_THAT(ToolDataText(d), HasSubstr("Fanuc    UTOOL 2: X 0.124500"));
}

TEST(ToolData, ExistingAbbTooldataKeepsEverythingButTheTframe) {
  const std::string existing =
      "TASK PERS tooldata tWeld:=[TRUE,[[0,0,160],[1,0,0,0]],"
      "[2.35,[12.5,-3,95],[0.9,0,0.435890,0],0.01,0.02,0.03]]; ! torch v2";
  const Rigid3 tool(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())),
                    Eigen::Vector3d(1.5, -2.25, 161.75));
  ToolDataOptions options;
  options.abb_existing_tooldata = existing;
  const ToolData d = FormatToolData(tool, options);
  const std::string tframe = FormatVendorPose(tool, PoseConvention::kAbb);
  EXPECT_EQ(d.abb, "TASK PERS tooldata tWeld:=[TRUE," + tframe +
                       ",[2.35,[12.5,-3,95],[0.9,0,0.435890,0],0.01,0.02,0.03]]; ! torch v2");
  ExpectNear(ParseVendorPose(PoseConvention::kAbb, d.abb), tool, PoseConvention::kAbb);

  // A bare aggregate gets a declaration with the configured name.
  options.abb_existing_tooldata = "[FALSE,[[0,0,0],[1,0,0,0]],[5,[0,0,50],[1,0,0,0],0,0,0]]";
  options.abb_name = "tGripper";
  EXPECT_EQ(FormatToolData(tool, options).abb,
            "PERS tooldata tGripper := [FALSE," + tframe + ",[5,[0,0,50],[1,0,0,0],0,0,0]];");
}

TEST(ToolData, KukaToolAlongX) {
  const Rigid3 tool = Rigid3::Translation(Eigen::Vector3d(0, 0, 200));
  ToolDataOptions options;
  options.kuka_tool_along_x = true;
  const Rigid3 kuka = ParseVendorPose(PoseConvention::kKuka, FormatToolData(tool, options).kuka);
  // The KUKA frame's +X is our tool's +Z; the TCP itself is unchanged.
  EXPECT_LT(
      (kuka.rotation * Eigen::Vector3d::UnitX() - tool.rotation * Eigen::Vector3d::UnitZ()).norm(),
      1e-8);
  EXPECT_LT((kuka.translation - tool.translation).norm(), 1e-9);
}

TEST(ToolData, RefusesWhatTheControllerRefuses) {
  const Rigid3 tool = Rigid3::Translation(Eigen::Vector3d(0, 0, 165));
  auto error = [&](const std::string& existing, double mass = 1.0, std::string name = "t1") {
    ToolDataOptions options;
    options.abb_existing_tooldata = existing;
    options.abb_mass_kg = mass;
    options.abb_name = name;
    return ErrorOf([&] { FormatToolData(tool, options); });
  };
  EXPECT_THAT(error("", 0.0), StartsWith("ABB tooldata: mass 0.000000 kg; the controller refuses "
                                         "a tool whose load mass is <= 0"));
  EXPECT_THAT(error("", -1.0), HasSubstr("mass -1.000000 kg"));
  EXPECT_THAT(error("PERS tooldata t:=[TRUE,[[0,0,1],[1,0,0,0]],[0,[0,0,0],[1,0,0,0],0,0,0]];"),
              HasSubstr("ABB tooldata: field tload.mass: 0.000000 kg; the controller refuses"));
  EXPECT_THAT(error("PERS tooldata t:=[TRUE,[[0,0,1],[1,0,0,0]],[-2,[0,0,0],[1,0,0,0],0,0,0]];"),
              HasSubstr("field tload.mass: -2.000000 kg"));
  EXPECT_THAT(error("CONST robtarget p:=[[1,2,3],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];"),
              HasSubstr("ABB tooldata: the declaration is not of type tooldata"));
  EXPECT_THAT(error("[[1,2,3],[1,0,0,0]]"), HasSubstr("a pose or robtarget is no tooldata"));
  EXPECT_THAT(error("PERS tooldata t:=[TRUE,[[0,0,1],[1,0,0,0]],[1,[0,0,0],[1,0,0,0],0,0]];"),
              HasSubstr("field tload: expected [mass,[cx,cy,cz],[q1,q2,q3,q4],ix,iy,iz], got 5"));
  EXPECT_THAT(error("PERS tooldata t:=[TRUE,[[0,0,1],[0.5,0,0,0]],[1,[0,0,0],[1,0,0,0],0,0,0]];"),
              HasSubstr("ABB tooldata: ABB pose: quaternion"));
  EXPECT_THAT(error("", 1.0, "1tool"), HasSubstr("name '1tool' is no RAPID identifier"));
}

// The user's settings: converted as given, a bad one named as the caller names its field.
TEST(ToolDataRequestTest, ConvertsAndNamesBadFieldsAsTheCaller) {
  ToolDataRequest r;
  r.kuka_tool = 3;
  r.kuka_x_forward = true;
  r.mass_kg = 2.5;
  r.cog_mm = Eigen::Vector3d(1, 2, 3);
  const auto bracketed = [](const std::string& field) { return "<" + field + ">"; };
  const ToolDataOptions o = ToToolDataOptions(r, bracketed);
  EXPECT_EQ(o.kuka_tool_number, 3);
  EXPECT_TRUE(o.kuka_tool_along_x);
  EXPECT_EQ(o.abb_mass_kg, 2.5);
  EXPECT_EQ(o.abb_cog_mm, Eigen::Vector3d(1, 2, 3));
  const auto message = [&](const ToolDataRequest& bad) {
    try {
      ToToolDataOptions(bad, bracketed);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  r.kuka_tool = 17;
  EXPECT_EQ(message(r), "<kuka_tool>: must be in 1..16");
  r.kuka_tool = 1;
  r.yaskawa_tool = 64;
  EXPECT_EQ(message(r), "<yaskawa_tool>: must be in 0..63");
  r.yaskawa_tool = 0;
  r.cog_mm.y() = std::nan("");
  EXPECT_EQ(message(r), "<cog_mm>: must be finite");
}

}  // namespace
}  // namespace tcpcal
