// Robot programs that run a planned calibration: move the flange (tool0) to every planned pose
// in order, stop exactly there, and signal the stop so both cameras capture. One writer per
// language, all from the same poses:
//
//   RAPID (ABB)        MODULE NAME ... CONST robtarget ... PROC main() MoveL ... ENDMODULE
//   KRL (KUKA)         DEF NAME( ) ... LIN {X ..,Y ..,Z ..,A ..,B ..,C ..} ... END  (.src)
//   URScript (UR)      def NAME(): ... movel(p[x,y,z,rx,ry,rz], ...) ... end        (metres)
//
// Poses are base_from_flange: the flange in the robot base, so every program moves tool0 in
// the base frame (RAPID tool0 \WObj:=wobj0; KRL $TOOL = $NULLFRAME, $BASE = $ROBROOT; UR
// set_tcp(p[0,0,0,0,0,0]), base coordinates). The numbers are controller/vendor_pose.h's six
// decimals, so each program visits exactly the planned poses to that precision (tested by
// parsing them back).
//
// Each program first moves to the start pose (joint move, no capture), then for pose k of n:
// a linear move with an exact stop (RAPID `fine`, KRL LIN without approximation, UR movel
// with r = 0), then a call of the capture routine with (k, id). The capture routine waits
// settle_s for vibrations to die out and then signals, per CaptureSignal:
//   kOperator   the operator captures and confirms: RAPID TPReadFK (OK key), KRL HALT
//               (press Start to go on), UR popup(..., blocking=True).
//   kHandshake  a digital output "capture now", then wait for a digital input "captured",
//               then reset both: RAPID SetDO/WaitDI, KRL $OUT/WAIT FOR $IN, UR
//               set_standard_digital_out/get_standard_digital_in.
//   kSocket     the robot link client (controller/robot_link.h, docs/robot-link.md; RAPID and
//               URScript only): connect to `tcpcal serve` at the start (HELLO), send the
//               flange pose the controller measures at each stop (RAPID CRobT(\Tool:=tool0
//               \WObj:=wobj0), UR get_actual_tcp_pose() with the zero TCP) and wait for OK; an
//               ERR is shown (RAPID TPReadFK, UR popup) and the pose sent again when the
//               operator presses Retry (RAPID) or Continue (UR); after the return to the start send
//               DONE and show the TCP, which RAPID also stores: PERS pos tcpcal_tcp and the tframe
//               of PERS tooldata tcpcal_tool (load 1 kg placeholder). KRL has no socket client
//               without KUKA's EthernetKRL option: the KRL program falls back to kOperator.
// The capture routine is one procedure per program, so each signal replaces only its body.
// Finally the robot returns to the start pose.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tcpcal/controller/robot_link.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/robot/serial_chain.h"

namespace tcpcal {

enum class CaptureSignal { kOperator, kHandshake, kSocket };

// "operator", "handshake", "socket".
const char* CaptureSignalName(CaptureSignal signal);
std::optional<CaptureSignal> ParseCaptureSignal(const std::string& name);

struct ProgramPose {
  std::string id;  // shown on the pendant and passed to the capture routine
  Rigid3 base_from_flange;
  // The controller's joints at this pose (rad), when a robot model planned it: RAPID gets its
  // robconf from them (cf1, cf4, cf6 = quadrant of axes 1, 4, 6).
  std::optional<Joints> q_controller;
};

struct RobotProgramOptions {
  // The module (RAPID), program (KRL, file name without .src) and function (URScript) name:
  // a letter, then letters, digits or '_', at most 24 characters (KRL's limit).
  std::string name = "tcpcal_calib";
  // Linear speed of the moves, mm/s (RAPID speeddata, KRL $VEL.CP, UR movel v).
  double speed_mm_s = 100.0;
  // Linear acceleration for UR movel, mm/s^2.
  double ur_acceleration_mm_s2 = 500.0;
  // Wait after each exact stop before signalling the capture, s.
  double settle_s = 0.5;
  CaptureSignal capture = CaptureSignal::kOperator;
  // kHandshake signals. RAPID: digital signal names (configured in the controller's I/O).
  std::string abb_capture_do = "doTcpcalCapture";
  std::string abb_captured_di = "diTcpcalCaptured";
  // KRL: $OUT[n] / $IN[n] numbers, 1..4096.
  int kuka_capture_out = 1;
  int kuka_captured_in = 1;
  // UR: standard digital output / input numbers, 0..7.
  int ur_capture_out = 0;
  int ur_captured_in = 0;
  // kSocket: where `tcpcal serve` listens (the controller must reach it: see
  // docs/robot-link.md): an IPv4 address or host name, and the port.
  std::string server_host = "192.168.125.100";
  int server_port = kRobotLinkDefaultPort;
  // Comment lines put at the top of every program (without comment characters).
  std::vector<std::string> header_comments;

  // CHECKs the name, a speed and acceleration > 0, settle_s >= 0, signal numbers in range,
  // RAPID signal names that are identifiers, a server host of letters, digits, '.', '-' and
  // a port in 1..65535.
  void Check() const;
};

// The programs. `start` is visited first and last without capture. CHECKs options.Check(),
// non-empty poses and ids of letters, digits, '_', '-', '.'.
std::string FormatRapidModule(const Rigid3& start_base_from_flange,
                              const std::vector<ProgramPose>& poses,
                              const RobotProgramOptions& options);
std::string FormatKrlProgram(const Rigid3& start_base_from_flange,
                             const std::vector<ProgramPose>& poses,
                             const RobotProgramOptions& options);
std::string FormatUrScript(const Rigid3& start_base_from_flange,
                           const std::vector<ProgramPose>& poses,
                           const RobotProgramOptions& options);

}  // namespace tcpcal
