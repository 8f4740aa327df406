// The robot link's request parser and reply limit, without sockets or cameras
// (live_cell_test.cc runs them over the network).
#include "tcpcal/capture/robot_link_server.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tcpcal/controller/robot_link.h"

namespace tcpcal {
namespace {

const Rigid3 kPose(Eigen::Quaterniond(0.373612, 0.082828, 0.901980, -0.199964).normalized(),
                   Eigen::Vector3d(1048.457345, 69.732013, 1373.254060));

TEST(RobotLinkRequest, ThePoseLinesOfBothConventionsReadBackToTheirPrecision) {
  for (PoseConvention c : {PoseConvention::kAbb, PoseConvention::kUr}) {
    SCOPED_TRACE(PoseConventionName(c));
    std::string line = FormatRobotLinkPose(7, "o01", kPose, c);
    line.pop_back();  // the server splits at "\n"
    const StatusOr<RobotLinkRequest> r = ParseRobotLinkRequest(line, c);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ(r->kind, RobotLinkRequest::Kind::kPose);
    EXPECT_EQ(r->index, 7);
    EXPECT_EQ(r->id, "o01");
    // abb: 4 decimals in mm; ur: 6 decimals in m, i.e. 5e-4 mm per axis.
    const double tolerance_mm = c == PoseConvention::kAbb ? 1e-4 : 1e-3;
    EXPECT_LT((r->base_from_flange.translation - kPose.translation).norm(), tolerance_mm);
    EXPECT_LT(r->base_from_flange.rotation.angularDistance(kPose.rotation), 5e-6);
  }
}

TEST(RobotLinkRequest, UrScriptPrintsPosesWithSpacesAndARotationVector) {
  const StatusOr<RobotLinkRequest> r = ParseRobotLinkRequest(
      "POSE 2 t02 p[1.0225, 0.0, 1.3842, 0.0, 2.3562, 0.0]\r", PoseConvention::kUr);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_NEAR(r->base_from_flange.translation.x(), 1022.5, 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(r->base_from_flange.rotation).angle(), 2.3562, 1e-9);
  const StatusOr<RobotLinkRequest> mm = ParseRobotLinkRequest(
      "POSE 2 t02 p[1022.5, 0.0, 1384.2, 0.0, 2.3562, 0.0]", PoseConvention::kUr);
  ASSERT_FALSE(mm.ok());
  EXPECT_NE(mm.status().message().find("metres"), std::string::npos) << mm.status().message();
}

TEST(RobotLinkRequest, HelloAndDone) {
  StatusOr<RobotLinkRequest> r = ParseRobotLinkRequest("HELLO 12 ur", PoseConvention::kAbb);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->kind, RobotLinkRequest::Kind::kHello);
  EXPECT_EQ(r->num_poses, 12);
  EXPECT_EQ(r->convention, PoseConvention::kUr);
  EXPECT_EQ(ParseRobotLinkRequest("HELLO 0 abb", PoseConvention::kAbb).status().message(),
            "HELLO: pose count '0' is not >= 1");
  EXPECT_EQ(ParseRobotLinkRequest("HELLO 3 kuka", PoseConvention::kAbb).status().message(),
            "HELLO: convention 'kuka' (expected abb or ur)");
  EXPECT_EQ(ParseRobotLinkRequest("DONE", PoseConvention::kAbb)->kind,
            RobotLinkRequest::Kind::kDone);
  EXPECT_EQ(ParseRobotLinkRequest("", PoseConvention::kAbb).status().message(),
            "empty line (expected HELLO, POSE or DONE)");
  EXPECT_EQ(ParseRobotLinkRequest("POSE 1", PoseConvention::kAbb).status().message(),
            "POSE: expected POSE <index> <id> <pose>");
}

TEST(RobotLinkReply, AtMostEightyCharactersOnOneLine) {
  const std::string reply = FitRobotLinkReply("ERR 3 " + std::string(200, 'x') + "\nmore");
  EXPECT_EQ(reply.size(), kRobotLinkMaxReplyChars);
  EXPECT_EQ(reply.substr(reply.size() - 3), "...");
  EXPECT_EQ(reply.find('\n'), std::string::npos);
  EXPECT_EQ(FitRobotLinkReply("OK 1 t01"), "OK 1 t01");
}

}  // namespace
}  // namespace tcpcal
