// The robot link: the line protocol between a robot program (the client, which the programs
// of robot_program.h contain when RobotProgramOptions::capture is kSocket) and `tcpcal serve`
// (capture/robot_link_server.h). docs/robot-link.md is the reference; this header holds what
// both sides must agree on, so that the generated programs and the simulated controller of the
// tests send the same bytes.
//
// ASCII lines ending in "\n" (a "\r" before it is ignored); fields separated by spaces. One
// request, one reply line, at most kRobotLinkMaxReplyChars characters (RAPID's string limit:
// SocketReceive \Str reads at most 80).
//
//   client                                   server
//   HELLO <n> <convention>                   OK HELLO <next>      n poses in the program; the
//                                                                 pose numbers' convention (abb,
//                                                                 ur); next = first index the
//                                                                 server has not accepted yet
//   POSE <k> <id> <numbers>                  OK <k> <id>          both cameras grabbed, target
//                                            ERR <k> <why>        seen in both, stored
//   DONE                                     TCP [x,y,z] SIGMA [sx,sy,sz]
//                                            ERR 0 <why>
//
// <numbers> are the flange pose (tool0 in wobj0, base_from_flange) in the controller's own
// convention: abb "x y z q1 q2 q3 q4" (mm, quaternion w first, as CRobT(\Tool:=tool0) gives),
// ur "p[x, y, z, rx, ry, rz]" (m, rotation vector, as get_actual_tcp_pose() with a zero TCP
// prints). Spaces and commas between numbers are interchangeable.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "tcpcal/controller/vendor_pose.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

inline constexpr int kRobotLinkDefaultPort = 50710;
// RAPID's string limit: every reply line fits one SocketReceive \Str.
inline constexpr std::size_t kRobotLinkMaxReplyChars = 80;
// Decimals of the numbers the generated programs send: RAPID NumToStr(value, decimals).
// RAPID's num is a 32-bit float (7 significant digits), so more decimals would be noise.
inline constexpr int kRobotLinkPositionDecimals = 4;
inline constexpr int kRobotLinkQuaternionDecimals = 6;
// Decimals of the TCP and sigma in the DONE reply (mm).
inline constexpr int kRobotLinkToolDecimals = 4;

// "HELLO <n> <convention>\n".
std::string FormatRobotLinkHello(int num_poses, PoseConvention convention);

// The POSE line exactly as the generated RAPID program sends it (abb: positions with
// kRobotLinkPositionDecimals, quaternion with kRobotLinkQuaternionDecimals, "%.*f" as
// NumToStr prints) or as the URScript program sends it (ur: "p[x, y, z, rx, ry, rz]" in m and
// rad with 6 decimals), ending in "\n". CHECKs convention is kAbb or kUr.
std::string FormatRobotLinkPose(int index, const std::string& id, const Rigid3& base_from_flange,
                                PoseConvention convention);

// The server side: one request line parsed (capture/robot_link_server.h answers it).
struct RobotLinkRequest {
  enum class Kind { kHello, kPose, kDone };
  Kind kind = Kind::kDone;
  int num_poses = 0;                                 // HELLO
  PoseConvention convention = PoseConvention::kAbb;  // HELLO
  int index = 0;                                     // POSE, 1-based
  std::string id;                                    // POSE
  Rigid3 base_from_flange;                           // POSE, mm
};

// Parses one line (without its "\n"; a trailing "\r" is ignored). POSE numbers are read in
// `convention` (the one the connection's HELLO named). kInvalidArgument naming what is wrong:
// "unknown request 'FOO' (expected HELLO, POSE or DONE)", "POSE: expected 7 numbers (abb: x y z
// q1 q2 q3 q4), got 6", "POSE: field q3: 'abc' is not a number", the vendor-pose checks
// (FromVendorPoseNumbers: quaternion norm, UR metres).
StatusOr<RobotLinkRequest> ParseRobotLinkRequest(std::string_view line, PoseConvention convention);

}  // namespace tcpcal
