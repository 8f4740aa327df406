#include "tcpcal/controller/robot_program.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tcpcal/controller/testing/printed_pose_tolerance.h"
#include "tcpcal/controller/vendor_pose.h"
#include "tcpcal/robot/irb2400.h"
#include "tcpcal/sim/cell.h"
#include "tcpcal/sim/trajectory.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using ::testing::HasSubstr;
using testing::PrintedPoseTolerance;
using testing::PrintedPoseToleranceFor;

// What a program does, as read back from its text: the poses it stops at and captures, in
// order, with the id each capture call passes.
struct Visit {
  std::string id;
  Rigid3 base_from_flange;
};
struct ReadBack {
  int moves = 0;                   // moves read so far
  Rigid3 first_move;               // the first move (to the start)
  Rigid3 last_move;                // the move after the last capture (back to the start)
  std::vector<Visit> captures;     // the pose moved to before each capture call
  std::vector<int> capture_index;  // the index argument of each capture call
};

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// A RAPID module: CONST robtarget declarations by name, then the MoveJ/MoveL targets and the
// tcpcal_capture calls of PROC main, in order.
ReadBack ReadRapid(const std::string& module) {
  const std::regex decl(R"re(^\s*CONST robtarget (\w+) := (.*);$)re");
  const std::regex move(R"re(^\s*Move[JL] (\w+), tcpcal_speed, fine, tool0 \\WObj:=wobj0;$)re");
  const std::regex capture(R"re(^\s*tcpcal_capture (\d+), "([^"]+)";$)re");
  std::map<std::string, Rigid3> targets;
  ReadBack out;
  std::optional<Rigid3> current;
  bool in_main = false;
  for (const std::string& line : Lines(module)) {
    std::smatch m;
    if (std::regex_match(line, m, decl)) {
      EXPECT_EQ(targets.count(m[1]), 0u) << m[1];
      targets[m[1]] = ParseVendorPose(PoseConvention::kAbb, line);
    } else if (line == "  PROC main()") {
      in_main = true;
    } else if (line == "  ENDPROC") {
      in_main = false;
    } else if (in_main && std::regex_match(line, m, move)) {
      EXPECT_EQ(targets.count(m[1]), 1u) << "undeclared robtarget " << m[1];
      current = targets[m[1]];
      if (++out.moves == 1) out.first_move = *current;
      out.last_move = *current;
    } else if (in_main && std::regex_match(line, m, capture)) {
      EXPECT_TRUE(current.has_value());
      out.captures.push_back({m[2], *current});
      out.capture_index.push_back(std::stoi(m[1]));
    }
  }
  return out;
}

// A KRL .src: PTP/LIN with a FRAME aggregate, then TCPCAL_CAPTURE(k); the id is the comment.
ReadBack ReadKrl(const std::string& src) {
  const std::regex move(R"re(^\s*(PTP|LIN) (\{[^}]*\})  ; (\S+)$)re");
  const std::regex capture(R"re(^\s*TCPCAL_CAPTURE\((\d+)\)$)re");
  ReadBack out;
  std::optional<Visit> current;
  bool in_main = false;
  for (const std::string& line : Lines(src)) {
    std::smatch m;
    if (line.rfind("DEF tcpcal_calib", 0) == 0) in_main = true;
    if (line == "END") in_main = false;
    if (!in_main) continue;
    if (std::regex_match(line, m, move)) {
      current = Visit{m[3], ParseVendorPose(PoseConvention::kKuka, m[2].str())};
      if (++out.moves == 1) out.first_move = current->base_from_flange;
      out.last_move = current->base_from_flange;
    } else if (std::regex_match(line, m, capture)) {
      EXPECT_TRUE(current.has_value());
      out.captures.push_back(*current);
      out.capture_index.push_back(std::stoi(m[1]));
    }
  }
  return out;
}

// A URScript: movej/movel(p[...], ...) then tcpcal_capture(k, "id").
ReadBack ReadUrScript(const std::string& script) {
  const std::regex move(R"re(^\s*move[jl]\((p\[[^\]]*\]), .*\)  # \S+$)re");
  const std::regex capture(R"re(^\s*tcpcal_capture\((\d+), "([^"]+)"\)$)re");
  ReadBack out;
  std::optional<Rigid3> current;
  for (const std::string& line : Lines(script)) {
    std::smatch m;
    if (std::regex_match(line, m, move)) {
      current = ParseVendorPose(PoseConvention::kUr, m[1].str());
      if (++out.moves == 1) out.first_move = *current;
      out.last_move = *current;
    } else if (std::regex_match(line, m, capture)) {
      EXPECT_TRUE(current.has_value());
      out.captures.push_back({m[2], *current});
      out.capture_index.push_back(std::stoi(m[1]));
    }
  }
  return out;
}

void ExpectVisitsExactly(const ReadBack& back, const Rigid3& start,
                         const std::vector<ProgramPose>& planned, PoseConvention c) {
  const PrintedPoseTolerance tol = PrintedPoseToleranceFor(c);
  ASSERT_EQ(back.captures.size(), planned.size());
  EXPECT_LE(TranslationDistance(back.first_move, start), tol.translation_mm);
  EXPECT_LE(TranslationDistance(back.last_move, start), tol.translation_mm);
  for (size_t k = 0; k < planned.size(); ++k) {
    EXPECT_EQ(back.capture_index[k], static_cast<int>(k) + 1);
    EXPECT_EQ(back.captures[k].id, planned[k].id);
    EXPECT_LE(TranslationDistance(back.captures[k].base_from_flange, planned[k].base_from_flange),
              tol.translation_mm)
        << planned[k].id;
    EXPECT_LE(RotationDistance(back.captures[k].base_from_flange, planned[k].base_from_flange),
              tol.rotation_rad)
        << planned[k].id;
  }
}

// The paper's trajectory about the simulator's start pose, with IK joints for robconf.
std::vector<ProgramPose> DenseTrajectoryPoses(Rigid3* start) {
  StatusOr<Cell> cell = MakeCell(CellOptions{});
  EXPECT_TRUE(cell.ok());
  *start = cell->start_base_from_flange;
  TrajectoryOptions trajectory;
  trajectory.num_translations = 9;
  trajectory.num_orientations = 7;
  StatusOr<std::vector<TrajectoryPose>> planned = PlanTrajectory(*cell, trajectory);
  EXPECT_TRUE(planned.ok()) << planned.status().ToString();
  std::vector<ProgramPose> poses;
  for (const TrajectoryPose& p : *planned) {
    poses.push_back(
        {p.id, p.base_from_flange, cell->nominal_robot.ControllerFromSerialJoints(p.q_serial)});
  }
  return poses;
}

TEST(RobotProgram, EveryLanguageVisitsExactlyThePlannedPosesInOrder) {
  Rigid3 start;
  const std::vector<ProgramPose> poses = DenseTrajectoryPoses(&start);
  for (CaptureSignal signal :
       {CaptureSignal::kOperator, CaptureSignal::kHandshake, CaptureSignal::kSocket}) {
    SCOPED_TRACE(CaptureSignalName(signal));
    RobotProgramOptions options;
    options.capture = signal;
    ExpectVisitsExactly(ReadRapid(FormatRapidModule(start, poses, options)), start, poses,
                        PoseConvention::kAbb);
    ExpectVisitsExactly(ReadKrl(FormatKrlProgram(start, poses, options)), start, poses,
                        PoseConvention::kKuka);
    ExpectVisitsExactly(ReadUrScript(FormatUrScript(start, poses, options)), start, poses,
                        PoseConvention::kUr);
  }
}

// Random poses anywhere (any rotation, half turns included): the printed numbers still give
// back the poses to the printed precision.
TEST(RobotProgram, RandomPosesRoundTrip) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> position(-1800.0, 1800.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<ProgramPose> poses;
  for (int i = 0; i < 200; ++i) {
    Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
    if (i == 0) q = Eigen::Quaterniond(0, 1, 0, 0);  // a half turn
    poses.push_back(
        {"r" + std::to_string(i),
         Rigid3(q.normalized(), Eigen::Vector3d(position(rng), position(rng), position(rng))),
         std::nullopt});
  }
  const Rigid3 start = poses.front().base_from_flange;
  const RobotProgramOptions options;
  ExpectVisitsExactly(ReadRapid(FormatRapidModule(start, poses, options)), start, poses,
                      PoseConvention::kAbb);
  ExpectVisitsExactly(ReadKrl(FormatKrlProgram(start, poses, options)), start, poses,
                      PoseConvention::kKuka);
  ExpectVisitsExactly(ReadUrScript(FormatUrScript(start, poses, options)), start, poses,
                      PoseConvention::kUr);
}

TEST(RobotProgram, StructureAndCaptureSignals) {
  Rigid3 start;
  std::vector<ProgramPose> poses = DenseTrajectoryPoses(&start);
  poses.resize(2);
  RobotProgramOptions options;
  options.header_comments = {"rig paper-2015"};
  const std::string rapid = FormatRapidModule(start, poses, options);
  EXPECT_EQ(rapid.rfind("MODULE tcpcal_calib\n", 0), 0u);
  EXPECT_THAT(rapid, HasSubstr("  ! rig paper-2015\n"));
  EXPECT_THAT(rapid, HasSubstr("ENDPROC\nENDMODULE\n"));
  EXPECT_THAT(rapid, HasSubstr("TPReadFK answer, \"tcpcal: pose \" + id"));
  EXPECT_THAT(rapid, HasSubstr("WaitTime 0.5;"));
  // robconf from the IK joints: the start joints [0, 10, 0, 0, 45, 0] deg are quadrant 0
  // for axes 1, 4, 6; small moves about it may cross to -1 on the axes at 0 deg.
  EXPECT_TRUE(std::regex_search(rapid, std::regex(R"(\],\[-?[01],-?[01],-?[01],0\],\[9E9)")));

  options.capture = CaptureSignal::kHandshake;
  options.abb_capture_do = "doCam";
  options.abb_captured_di = "diCam";
  options.kuka_capture_out = 17;
  options.kuka_captured_in = 18;
  options.ur_capture_out = 2;
  options.ur_captured_in = 3;
  options.settle_s = 1.25;
  EXPECT_THAT(FormatRapidModule(start, poses, options),
              HasSubstr("    SetDO doCam, 1;\n    WaitDI diCam, 1;\n    SetDO doCam, 0;\n"
                        "    WaitDI diCam, 0;\n"));
  const std::string krl = FormatKrlProgram(start, poses, options);
  EXPECT_EQ(krl.rfind("DEF tcpcal_calib( )\n", 0), 0u);
  EXPECT_THAT(krl, HasSubstr("  $OUT[17] = TRUE\n  WAIT FOR $IN[18]\n  $OUT[17] = FALSE\n"));
  EXPECT_THAT(krl, HasSubstr("WAIT SEC 1.25\n"));
  EXPECT_THAT(krl, HasSubstr("$VEL.CP = 0.1  ; m/s"));
  const std::string ur = FormatUrScript(start, poses, options);
  EXPECT_EQ(ur.rfind("def tcpcal_calib():\n", 0), 0u);
  EXPECT_THAT(ur, HasSubstr("set_standard_digital_out(2, True)"));
  EXPECT_THAT(ur, HasSubstr("while not get_standard_digital_in(3):"));
  EXPECT_THAT(ur, HasSubstr(", a=0.5, v=0.1, r=0)  # t01\n"));
}

}  // namespace
}  // namespace tcpcal
