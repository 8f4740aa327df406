// The robot programs' socket client sends exactly the lines of controller/robot_link.h: the RAPID
// module's SocketSend expressions are evaluated here (string literals, the routine's `index`
// and `id`, NumToStr of the CRobT pose's fields, '+' concatenation, "\0A" escapes) for planned
// poses and compared byte for byte with FormatRobotLinkPose, which the simulated controller of
// capture/live_cell_test.cc sends to the server.
#include "tcpcal/controller/robot_link.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tcpcal/controller/robot_program.h"
#include "tcpcal/sim/cell.h"
#include "tcpcal/sim/trajectory.h"

namespace tcpcal {
namespace {

using ::testing::HasSubstr;

// RAPID's string limit.
constexpr size_t kRapidMaxString = 80;

// Evaluates a RAPID string expression of literals, variables and NumToStr(var, decimals).
std::string EvalRapid(const std::string& expr, const std::map<std::string, std::string>& strings,
                      const std::map<std::string, double>& numbers) {
  std::string out;
  size_t i = 0;
  auto skip = [&] {
    while (i < expr.size() && (expr[i] == ' ' || expr[i] == '+')) ++i;
  };
  skip();
  while (i < expr.size()) {
    if (expr[i] == '"') {
      size_t j = i + 1;
      while (j < expr.size() && expr[j] != '"') {
        if (expr[j] == '\\') {
          out += static_cast<char>(std::stoi(expr.substr(j + 1, 2), nullptr, 16));
          j += 3;
        } else {
          out += expr[j++];
        }
      }
      i = j + 1;
    } else if (expr.compare(i, 9, "NumToStr(") == 0) {
      const size_t comma = expr.find(',', i);
      const size_t close = expr.find(')', comma);
      const std::string var = expr.substr(i + 9, comma - i - 9);
      const int decimals = std::stoi(expr.substr(comma + 1, close - comma - 1));
      EXPECT_TRUE(numbers.count(var)) << var;
      char buffer[64];
      std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, numbers.at(var));
      out += buffer;
      i = close + 1;
    } else {
      size_t j = i;
      while (j < expr.size() && expr[j] != ' ' && expr[j] != '+') ++j;
      const std::string var = expr.substr(i, j - i);
      EXPECT_TRUE(strings.count(var)) << "unknown RAPID variable " << var;
      out += strings.count(var) ? strings.at(var) : "";
      i = j;
    }
    skip();
  }
  return out;
}

// The expressions of every `SocketSend tcpcal_socket \Str:=EXPR;` inside PROC `proc`.
std::vector<std::string> SocketSends(const std::string& module, const std::string& proc) {
  const size_t begin = module.find("PROC " + proc + "(");
  const size_t end = module.find("ENDPROC", begin);
  EXPECT_NE(begin, std::string::npos) << proc;
  std::vector<std::string> out;
  std::istringstream in(module.substr(begin, end - begin));
  std::string line;
  const std::regex send(R"(^\s*SocketSend tcpcal_socket \\Str:=(.*);$)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_match(line, m, send)) out.push_back(m[1]);
  }
  return out;
}

std::vector<ProgramPose> PaperPoses(Rigid3* start) {
  StatusOr<Cell> cell = MakeCell(CellOptions{});
  EXPECT_TRUE(cell.ok());
  *start = cell->start_base_from_flange;
  StatusOr<std::vector<TrajectoryPose>> planned = PlanTrajectory(*cell, TrajectoryOptions{});
  EXPECT_TRUE(planned.ok()) << planned.status().ToString();
  std::vector<ProgramPose> poses;
  for (const TrajectoryPose& p : *planned) poses.push_back({p.id, p.base_from_flange, {}});
  return poses;
}

TEST(RobotLink, TheRapidProgramSendsExactlyTheProtocolLines) {
  Rigid3 start;
  std::vector<ProgramPose> poses = PaperPoses(&start);
  // A pose far out with negative numbers: the longest strings RAPID has to build.
  poses.push_back({"far-out.1",
                   Rigid3(Eigen::Quaterniond(-0.1, -0.7, -0.1, -0.7).normalized(),
                          Eigen::Vector3d(-2999.9999, -2999.9999, -2999.9999)),
                   {}});
  RobotProgramOptions options;
  options.capture = CaptureSignal::kSocket;
  const std::string module = FormatRapidModule(start, poses, options);

  const std::vector<std::string> hello = SocketSends(module, "tcpcal_connect");
  ASSERT_EQ(hello.size(), 1u);
  EXPECT_EQ(EvalRapid(hello[0], {}, {}),
            FormatRobotLinkHello(static_cast<int>(poses.size()), PoseConvention::kAbb));
  const std::vector<std::string> pose_parts = SocketSends(module, "tcpcal_capture");
  ASSERT_EQ(pose_parts.size(), 3u);
  for (size_t k = 0; k < poses.size(); ++k) {
    // What CRobT(\Tool:=tool0 \WObj:=wobj0) returns at the stop: the planned pose.
    const std::vector<double> n =
        ToVendorPoseNumbers(poses[k].base_from_flange, PoseConvention::kAbb);
    const std::map<std::string, double> numbers = {{"index", static_cast<double>(k + 1)},
                                                   {"p.trans.x", n[0]},
                                                   {"p.trans.y", n[1]},
                                                   {"p.trans.z", n[2]},
                                                   {"p.rot.q1", n[3]},
                                                   {"p.rot.q2", n[4]},
                                                   {"p.rot.q3", n[5]},
                                                   {"p.rot.q4", n[6]}};
    std::string sent;
    for (const std::string& part : pose_parts) {
      const std::string s = EvalRapid(part, {{"id", poses[k].id}}, numbers);
      EXPECT_LE(s.size(), kRapidMaxString) << s;
      sent += s;
    }
    EXPECT_EQ(sent, FormatRobotLinkPose(static_cast<int>(k) + 1, poses[k].id,
                                        poses[k].base_from_flange, PoseConvention::kAbb));
  }
  const std::vector<std::string> done = SocketSends(module, "tcpcal_finish");
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(EvalRapid(done[0], {}, {}), "DONE\n");
  // The reply's TCP is parsed into the pos and stored in the tool.
  EXPECT_THAT(module, HasSubstr("SocketConnect tcpcal_socket, \"192.168.125.100\", 50710;"));
  EXPECT_THAT(module, HasSubstr("StrToVal(StrPart(tcpcal_reply, 5, close - 4), tcpcal_tcp)"));
  EXPECT_THAT(module, HasSubstr("tcpcal_tool.tframe.trans := tcpcal_tcp;"));
  EXPECT_THAT(module, HasSubstr("    tcpcal_connect;\n    MoveJ tcpcal_start"));
}

TEST(RobotLink, UrScriptAndKrl) {
  Rigid3 start;
  std::vector<ProgramPose> poses = PaperPoses(&start);
  RobotProgramOptions options;
  options.capture = CaptureSignal::kSocket;
  options.server_host = "10.0.0.7";
  options.server_port = 6000;
  const std::string ur = FormatUrScript(start, poses, options);
  EXPECT_THAT(ur, HasSubstr("  if not socket_open(\"10.0.0.7\", 6000, \"tcpcal\"):\n"));
  EXPECT_THAT(ur, HasSubstr("  socket_send_line(\"HELLO 12 ur\", \"tcpcal\")\n"));
  EXPECT_EQ(FormatRobotLinkHello(12, PoseConvention::kUr), "HELLO 12 ur\n");
  EXPECT_THAT(ur, HasSubstr("str_cat(\" \", get_actual_tcp_pose())"));
  EXPECT_THAT(ur, HasSubstr("  socket_send_line(\"DONE\", \"tcpcal\")\n"));
  // KRL has no socket client: the operator confirms.
  const std::string krl = FormatKrlProgram(start, poses, options);
  EXPECT_THAT(krl, HasSubstr("; Capture signal: operator."));
  EXPECT_THAT(krl, HasSubstr("  HALT\n"));
}

TEST(RobotLink, PoseLines) {
  const Rigid3 pose(Eigen::Quaterniond(0.382683432365, 0.0, 0.923879532511, 0.0),
                    Eigen::Vector3d(1052.526041656042, -0.00001, 1384.18538947275));
  EXPECT_EQ(FormatRobotLinkPose(3, "t03", pose, PoseConvention::kAbb),
            "POSE 3 t03 1052.5260 -0.0000 1384.1854 0.382683 0.000000 0.923880 0.000000\n");
  EXPECT_EQ(FormatRobotLinkPose(3, "t03", pose, PoseConvention::kUr),
            "POSE 3 t03 p[1.052526, -0.000000, 1.384185, 0.000000, 2.356194, 0.000000]\n");
}

}  // namespace
}  // namespace tcpcal

namespace tcpcal {
namespace {

std::string RequestError(const std::string& line, PoseConvention convention) {
  const StatusOr<RobotLinkRequest> r = ParseRobotLinkRequest(line, convention);
  return r.ok() ? "" : std::string(r.status().message());
}

// A socket line is input like any file: absurd numbers are refused with the field, never
// passed on to the session.
TEST(RobotLinkRequestTest, AbsurdNumbersAreRefusedNamingTheField) {
  EXPECT_EQ(RequestError("POSE 1 p1 1 2 3 1 0 0 0", PoseConvention::kAbb), "");
  EXPECT_EQ(RequestError("POSE 1 p1 1e308 2 3 1 0 0 0", PoseConvention::kAbb),
            "POSE: ABB pose: field x: 1e+308 mm is beyond +-100000 mm: no robot cell is larger "
            "than 100 m (a unit slip or a corrupt number?)");
  EXPECT_NE(RequestError("POSE 1 p1 1 -1e308 3 1 0 0 0", PoseConvention::kAbb).find("field y"),
            std::string::npos);
  EXPECT_NE(RequestError("POSE 1 p1 1 2 nan 1 0 0 0", PoseConvention::kAbb)
                .find("field z: 'nan' is not a number"),
            std::string::npos);
  EXPECT_NE(RequestError("POSE 1 p1 1 2 3 inf 0 0 0", PoseConvention::kAbb).find("field q1"),
            std::string::npos);
  EXPECT_NE(RequestError("POSE 1 p1 p[1e308, 0, 0, 0, 0, 0]", PoseConvention::kUr).find("field x"),
            std::string::npos);
  EXPECT_NE(RequestError("POSE 99999999999 p1 1 2 3 1 0 0 0", PoseConvention::kAbb).find("index"),
            std::string::npos);
  EXPECT_NE(RequestError("HELLO 99999999999 abb", PoseConvention::kAbb).find("pose count"),
            std::string::npos);
}

}  // namespace
}  // namespace tcpcal
