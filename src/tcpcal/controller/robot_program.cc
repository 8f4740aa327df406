#include "tcpcal/controller/robot_program.h"

#include <cctype>
#include <cmath>
#include <cstdio>

#include "tcpcal/controller/vendor_pose.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

// KRL names are at most 24 characters; the other languages allow more.
constexpr size_t kMaxProgramName = 24;

bool IsIdentifier(const std::string& name, size_t max_length) {
  if (name.empty() || name.size() > max_length) return false;
  if (std::isalpha(static_cast<unsigned char>(name.front())) == 0) return false;
  for (char ch : name) {
    if (std::isalnum(static_cast<unsigned char>(ch)) == 0 && ch != '_') return false;
  }
  return true;
}

bool IsPoseId(const std::string& id) {
  if (id.empty()) return false;
  for (char ch : id) {
    if (std::isalnum(static_cast<unsigned char>(ch)) == 0 && ch != '_' && ch != '-' && ch != '.') {
      return false;
    }
  }
  return true;
}

// An IPv4 address or a host name: it is put inside a string literal of every language.
bool IsHostName(const std::string& host) {
  if (host.empty() || host.size() > 63) return false;
  for (char ch : host) {
    if (std::isalnum(static_cast<unsigned char>(ch)) == 0 && ch != '.' && ch != '-') return false;
  }
  return true;
}

std::string Number(double value);

// RAPID's socket client (controller/robot_link.h): connect and HELLO, one pose, DONE. Every string
// RAPID builds stays within its 80-character limit: the POSE line is sent in three parts.
std::string RapidSocketRoutines(const RobotProgramOptions& options, size_t num_poses) {
  const std::string p = std::to_string(kRobotLinkPositionDecimals);
  const std::string q = std::to_string(kRobotLinkQuaternionDecimals);
  std::string out;
  out += "  PROC tcpcal_connect()\n";
  out += "    SocketCreate tcpcal_socket;\n";
  out += "    SocketConnect tcpcal_socket, \"" + options.server_host + "\", " +
         std::to_string(options.server_port) + ";\n";
  out +=
      "    SocketSend tcpcal_socket \\Str:=\"HELLO " + std::to_string(num_poses) + " abb\\0A\";\n";
  out += "    SocketReceive tcpcal_socket \\Str:=tcpcal_reply \\Time:=30;\n";
  out += "    TPWrite \"tcpcal: \" + tcpcal_reply;\n";
  out += "  ENDPROC\n\n";
  out += "  PROC tcpcal_capture(num index, string id)\n";
  out += "    VAR robtarget p;\n";
  out += "    VAR num answer;\n";
  out += "    WaitTime " + Number(options.settle_s) + ";\n";
  out += "    WHILE TRUE DO\n";
  out += "      p := CRobT(\\Tool:=tool0 \\WObj:=wobj0);\n";
  out +=
      "      SocketSend tcpcal_socket \\Str:=\"POSE \" + NumToStr(index, 0) + \" \" + id + \" "
      "\";\n";
  out += "      SocketSend tcpcal_socket \\Str:=NumToStr(p.trans.x, " + p +
         ") + \" \" + NumToStr(p.trans.y, " + p + ") + \" \" + NumToStr(p.trans.z, " + p +
         ") + \" \";\n";
  out += "      SocketSend tcpcal_socket \\Str:=NumToStr(p.rot.q1, " + q +
         ") + \" \" + NumToStr(p.rot.q2, " + q + ") + \" \" + NumToStr(p.rot.q3, " + q +
         ") + \" \" + NumToStr(p.rot.q4, " + q + ") + \"\\0A\";\n";
  out += "      SocketReceive tcpcal_socket \\Str:=tcpcal_reply \\Time:=60;\n";
  out += "      IF StrPart(tcpcal_reply, 1, 3) = \"OK \" RETURN;\n";
  // No "skip": the server takes the poses in order; to give up, stop the program (the poses
  // accepted so far stay on the server, and a restart continues after them).
  out += "      TPReadFK answer, tcpcal_reply, stEmpty, stEmpty, stEmpty, stEmpty, \"Retry\";\n";
  out += "    ENDWHILE\n";
  out += "  ENDPROC\n\n";
  out += "  PROC tcpcal_finish()\n";
  out += "    VAR num close;\n";
  out += "    SocketSend tcpcal_socket \\Str:=\"DONE\\0A\";\n";
  out += "    SocketReceive tcpcal_socket \\Str:=tcpcal_reply \\Time:=300;\n";
  out += "    SocketClose tcpcal_socket;\n";
  out += "    TPWrite tcpcal_reply;\n";
  out += "    IF StrPart(tcpcal_reply, 1, 4) = \"TCP \" THEN\n";
  out += "      close := StrFind(tcpcal_reply, 1, \"]\");\n";
  out += "      IF StrToVal(StrPart(tcpcal_reply, 5, close - 4), tcpcal_tcp) THEN\n";
  out += "        tcpcal_tool.tframe.trans := tcpcal_tcp;\n";
  out += "        TPWrite \"tcpcal: TCP stored in tcpcal_tool\";\n";
  out += "      ENDIF\n";
  out += "    ENDIF\n";
  out += "  ENDPROC\n";
  return out;
}

void CheckPoses(const std::vector<ProgramPose>& poses) {
  TCPCAL_CHECK_MSG(!poses.empty(), "a robot program needs poses");
  for (const ProgramPose& pose : poses) TCPCAL_CHECK_MSG(IsPoseId(pose.id), "id=" << pose.id);
}

// Numbers the controllers read as they are (speeds, times): no trailing zeros beyond need.
std::string Number(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

// A variable name for pose `id` in the languages' identifier rules.
std::string PoseVariable(const std::string& prefix, const std::string& id) {
  std::string name = prefix;
  for (char ch : id) name += std::isalnum(static_cast<unsigned char>(ch)) != 0 ? ch : '_';
  return name;
}

std::string CommentBlock(const std::string& marker, const RobotProgramOptions& options,
                         size_t num_poses, const std::string& indent) {
  std::string out;
  out += indent + marker + " Generated by tcpcal plan: " + std::to_string(num_poses) +
         " calibration poses of the flange (tool0) in the robot base.\n";
  for (const std::string& line : options.header_comments)
    out += indent + marker + " " + line + "\n";
  return out;
}

// RAPID robconf [cf1, cf4, cf6, cfx]: the quadrant of axes 1, 4 and 6 (floor(angle / 90 deg),
// ABB's definition); cfx stays 0 since ConfL \Off / ConfJ \Off let the controller choose.
std::string AbbRobconf(const std::optional<Joints>& q_controller) {
  if (!q_controller) return "[0,0,0,0]";
  auto quadrant = [&](int axis) {
    return std::to_string(static_cast<int>(std::floor((*q_controller)[axis] * kRadToDeg / 90.0)));
  };
  return "[" + quadrant(0) + "," + quadrant(3) + "," + quadrant(5) + ",0]";
}

std::string AbbRobtarget(const std::string& name, const Rigid3& base_from_flange,
                         const std::optional<Joints>& q_controller) {
  // FormatVendorPose gives [[x,y,z],[q1,q2,q3,q4]]; a robtarget appends robconf and extax.
  std::string pose = FormatVendorPose(base_from_flange, PoseConvention::kAbb);
  pose.pop_back();  // the closing ']' of the pose
  return "  CONST robtarget " + name + " := " + pose + "," + AbbRobconf(q_controller) +
         ",[9E9,9E9,9E9,9E9,9E9,9E9]];\n";
}

}  // namespace

const char* CaptureSignalName(CaptureSignal signal) {
  switch (signal) {
    case CaptureSignal::kOperator:
      return "operator";
    case CaptureSignal::kHandshake:
      return "handshake";
    case CaptureSignal::kSocket:
      return "socket";
  }
  return "?";
}

std::optional<CaptureSignal> ParseCaptureSignal(const std::string& name) {
  for (CaptureSignal s :
       {CaptureSignal::kOperator, CaptureSignal::kHandshake, CaptureSignal::kSocket}) {
    if (name == CaptureSignalName(s)) return s;
  }
  return std::nullopt;
}

void RobotProgramOptions::Check() const {
  TCPCAL_CHECK_MSG(IsIdentifier(name, kMaxProgramName), "name=" << name);
  TCPCAL_CHECK_MSG(std::isfinite(speed_mm_s) && speed_mm_s > 0.0, "speed_mm_s=" << speed_mm_s);
  TCPCAL_CHECK_MSG(std::isfinite(ur_acceleration_mm_s2) && ur_acceleration_mm_s2 > 0.0,
                   "ur_acceleration_mm_s2=" << ur_acceleration_mm_s2);
  TCPCAL_CHECK_MSG(std::isfinite(settle_s) && settle_s >= 0.0, "settle_s=" << settle_s);
  TCPCAL_CHECK(IsIdentifier(abb_capture_do, 32) && IsIdentifier(abb_captured_di, 32));
  TCPCAL_CHECK(kuka_capture_out >= 1 && kuka_capture_out <= 4096);
  TCPCAL_CHECK(kuka_captured_in >= 1 && kuka_captured_in <= 4096);
  TCPCAL_CHECK(ur_capture_out >= 0 && ur_capture_out <= 7);
  TCPCAL_CHECK(ur_captured_in >= 0 && ur_captured_in <= 7);
  TCPCAL_CHECK_MSG(IsHostName(server_host), "server_host=" << server_host);
  TCPCAL_CHECK_MSG(server_port >= 1 && server_port <= 65535, "server_port=" << server_port);
}

std::string FormatRapidModule(const Rigid3& start_base_from_flange,
                              const std::vector<ProgramPose>& poses,
                              const RobotProgramOptions& options) {
  options.Check();
  CheckPoses(poses);
  const std::string n = std::to_string(poses.size());
  std::string out = "MODULE " + options.name + "\n";
  out += CommentBlock("!", options, poses.size(), "  ");
  out += "  ! Run with tool0 and wobj0. Capture signal: " +
         std::string(CaptureSignalName(options.capture)) + ".\n";
  // speeddata [v_tcp mm/s, v_ori deg/s, v_leax, v_reax]: the tilts turn about the TCP, so
  // the orientation speed limits them.
  out += "  CONST speeddata tcpcal_speed := [" + Number(options.speed_mm_s) + ",30,5000,1000];\n";
  if (options.capture == CaptureSignal::kSocket) {
    out += "  VAR socketdev tcpcal_socket;\n";
    out += "  VAR string tcpcal_reply;\n";
    out += "  PERS pos tcpcal_tcp := [0,0,0];\n";
    out +=
        "  PERS tooldata tcpcal_tool := "
        "[TRUE,[[0,0,0],[1,0,0,0]],[1,[0,0,0],[1,0,0,0],0,0,0]];\n";
  }
  out += AbbRobtarget("tcpcal_start", start_base_from_flange, std::nullopt);
  for (const ProgramPose& pose : poses) {
    out += AbbRobtarget(PoseVariable("tcpcal_", pose.id), pose.base_from_flange, pose.q_controller);
  }
  out += "\n  PROC main()\n";
  out += "    ConfJ \\Off;\n    ConfL \\Off;\n";
  if (options.capture == CaptureSignal::kSocket) out += "    tcpcal_connect;\n";
  out += "    MoveJ tcpcal_start, tcpcal_speed, fine, tool0 \\WObj:=wobj0;\n";
  for (size_t k = 0; k < poses.size(); ++k) {
    out += "    MoveL " + PoseVariable("tcpcal_", poses[k].id) +
           ", tcpcal_speed, fine, tool0 \\WObj:=wobj0;\n";
    out += "    tcpcal_capture " + std::to_string(k + 1) + ", \"" + poses[k].id + "\";\n";
  }
  out += "    MoveL tcpcal_start, tcpcal_speed, fine, tool0 \\WObj:=wobj0;\n";
  out += "    TPWrite \"tcpcal: all " + n + " poses done\";\n";
  if (options.capture == CaptureSignal::kSocket) out += "    tcpcal_finish;\n";
  out += "  ENDPROC\n\n";
  if (options.capture == CaptureSignal::kSocket) {
    out += RapidSocketRoutines(options, poses.size());
    out += "ENDMODULE\n";
    return out;
  }
  // The one place that knows how a capture is signalled.
  out += "  PROC tcpcal_capture(num index, string id)\n";
  if (options.capture == CaptureSignal::kOperator) out += "    VAR num answer;\n";
  out += "    WaitTime " + Number(options.settle_s) + ";\n";
  switch (options.capture) {
    case CaptureSignal::kOperator:
      out += "    TPReadFK answer, \"tcpcal: pose \" + id + \" (\" + NumToStr(index, 0) + \" of " +
             n +
             "): capture both cameras, then press OK\", stEmpty, stEmpty, stEmpty, stEmpty, "
             "\"OK\";\n";
      break;
    case CaptureSignal::kHandshake:
      out += "    TPWrite \"tcpcal: pose \" + id + \" (\" + NumToStr(index, 0) + \" of " + n +
             ")\";\n";
      out += "    SetDO " + options.abb_capture_do + ", 1;\n";
      out += "    WaitDI " + options.abb_captured_di + ", 1;\n";
      out += "    SetDO " + options.abb_capture_do + ", 0;\n";
      out += "    WaitDI " + options.abb_captured_di + ", 0;\n";
      break;
    case CaptureSignal::kSocket:  // RapidSocketRoutines
      break;
  }
  out += "  ENDPROC\n";
  out += "ENDMODULE\n";
  return out;
}

std::string FormatKrlProgram(const Rigid3& start_base_from_flange,
                             const std::vector<ProgramPose>& poses,
                             const RobotProgramOptions& options) {
  options.Check();
  CheckPoses(poses);
  std::string out = "DEF " + options.name + "( )\n";
  out += CommentBlock(";", options, poses.size(), "  ");
  // KRL has no socket client without KUKA's EthernetKRL option: the operator confirms.
  const CaptureSignal signal =
      options.capture == CaptureSignal::kSocket ? CaptureSignal::kOperator : options.capture;
  out += "  ; Capture signal: " + std::string(CaptureSignalName(signal)) + ".\n";
  out += "  BAS(#INITMOV, 0)\n";
  out += "  $TOOL = $NULLFRAME  ; the flange\n";
  out += "  $BASE = $ROBROOT    ; the robot base\n";
  out += "  $VEL.CP = " + Number(options.speed_mm_s / 1000.0) + "  ; m/s\n";
  out += "  PTP " + FormatVendorPose(start_base_from_flange, PoseConvention::kKuka) + "  ; start\n";
  for (size_t k = 0; k < poses.size(); ++k) {
    // No C_DIS/C_PTP: an exact stop at every pose.
    out += "  LIN " + FormatVendorPose(poses[k].base_from_flange, PoseConvention::kKuka) + "  ; " +
           poses[k].id + "\n";
    out += "  TCPCAL_CAPTURE(" + std::to_string(k + 1) + ")\n";
  }
  out += "  LIN " + FormatVendorPose(start_base_from_flange, PoseConvention::kKuka) + "  ; start\n";
  out += "END\n\n";
  out += "DEF TCPCAL_CAPTURE(INDEX :IN)\n";
  out += "  INT INDEX\n";
  out += "  WAIT SEC " + Number(options.settle_s) + "\n";
  switch (signal) {
    case CaptureSignal::kOperator:
      out += "  ; capture both cameras, then press Start to continue\n";
      out += "  HALT\n";
      break;
    case CaptureSignal::kHandshake: {
      const std::string o = "$OUT[" + std::to_string(options.kuka_capture_out) + "]";
      const std::string i = "$IN[" + std::to_string(options.kuka_captured_in) + "]";
      out += "  " + o + " = TRUE\n";
      out += "  WAIT FOR " + i + "\n";
      out += "  " + o + " = FALSE\n";
      out += "  WAIT FOR NOT " + i + "\n";
      break;
    }
    case CaptureSignal::kSocket:  // replaced by kOperator above
      break;
  }
  out += "END\n";
  return out;
}

std::string FormatUrScript(const Rigid3& start_base_from_flange,
                           const std::vector<ProgramPose>& poses,
                           const RobotProgramOptions& options) {
  options.Check();
  CheckPoses(poses);
  const std::string n = std::to_string(poses.size());
  const std::string a = Number(options.ur_acceleration_mm_s2 / 1000.0);
  const std::string v = Number(options.speed_mm_s / 1000.0);
  std::string out = "def " + options.name + "():\n";
  out += CommentBlock("#", options, poses.size(), "  ");
  out += "  # Poses in metres and rotation vectors. Capture signal: " +
         std::string(CaptureSignalName(options.capture)) + ".\n";
  out += "  set_tcp(p[0,0,0,0,0,0])  # the flange\n";
  out += "  def tcpcal_capture(index, id):\n";
  out += "    sleep(" + Number(options.settle_s) + ")\n";
  switch (options.capture) {
    case CaptureSignal::kOperator:
      out +=
          "    popup(str_cat(str_cat(str_cat(\"tcpcal: pose \", id), str_cat(\" (\", index)), \" "
          "of " +
          n + "): capture both cameras, then press Continue\"), \"tcpcal\", blocking=True)\n";
      break;
    case CaptureSignal::kHandshake: {
      const std::string o = std::to_string(options.ur_capture_out);
      const std::string i = std::to_string(options.ur_captured_in);
      out += "    textmsg(\"tcpcal: pose \", id)\n";
      out += "    set_standard_digital_out(" + o + ", True)\n";
      out += "    while not get_standard_digital_in(" + i + "):\n      sync()\n    end\n";
      out += "    set_standard_digital_out(" + o + ", False)\n";
      out += "    while get_standard_digital_in(" + i + "):\n      sync()\n    end\n";
      break;
    }
    case CaptureSignal::kSocket:
      // get_actual_tcp_pose() with the zero TCP set above is the flange in the base;
      // str_cat prints a pose as p[x, y, z, rx, ry, rz] (controller/robot_link.h).
      out += "    while True:\n";
      out +=
          "      socket_send_line(str_cat(str_cat(str_cat(\"POSE \", index), str_cat(\" \", id)), "
          "str_cat(\" \", get_actual_tcp_pose())), \"tcpcal\")\n";
      out += "      reply = socket_read_line(\"tcpcal\", timeout=60)\n";
      out += "      if str_sub(reply, 0, 3) == \"OK \":\n        break\n      end\n";
      out +=
          "      popup(str_cat(reply, \" (Continue: retry)\"), \"tcpcal\", error=True, "
          "blocking=True)\n";
      out += "    end\n";
      break;
  }
  out += "  end\n";
  if (options.capture == CaptureSignal::kSocket) {
    out += "  if not socket_open(\"" + options.server_host + "\", " +
           std::to_string(options.server_port) + ", \"tcpcal\"):\n";
    out += "    popup(\"tcpcal: cannot connect to tcpcal serve at " + options.server_host + ":" +
           std::to_string(options.server_port) + "\", \"tcpcal\", error=True, blocking=True)\n";
    out += "    halt\n  end\n";
    out += "  socket_send_line(\"HELLO " + n + " ur\", \"tcpcal\")\n";
    out += "  textmsg(\"tcpcal: \", socket_read_line(\"tcpcal\", timeout=30))\n";
  }
  out += "  movej(" + FormatVendorPose(start_base_from_flange, PoseConvention::kUr) +
         ", a=1.0, v=0.5)  # start\n";
  for (size_t k = 0; k < poses.size(); ++k) {
    out += "  movel(" + FormatVendorPose(poses[k].base_from_flange, PoseConvention::kUr) +
           ", a=" + a + ", v=" + v + ", r=0)  # " + poses[k].id + "\n";
    out += "  tcpcal_capture(" + std::to_string(k + 1) + ", \"" + poses[k].id + "\")\n";
  }
  out += "  movel(" + FormatVendorPose(start_base_from_flange, PoseConvention::kUr) + ", a=" + a +
         ", v=" + v + ", r=0)  # start\n";
  if (options.capture == CaptureSignal::kSocket) {
    out += "  socket_send_line(\"DONE\", \"tcpcal\")\n";
    out += "  tcpcal_result = socket_read_line(\"tcpcal\", timeout=300)\n";
    out += "  socket_close(\"tcpcal\")\n";
    out += "  textmsg(\"tcpcal: \", tcpcal_result)\n";
    out += "  popup(tcpcal_result, \"tcpcal\", blocking=True)\n";
  }
  out += "end\n";
  return out;
}

}  // namespace tcpcal
