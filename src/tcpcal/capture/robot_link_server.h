// `tcpcal serve`: the TCP server a robot program connects to (the robot link, protocol in
// controller/robot_link.h and docs/robot-link.md). At each stop the program sends its flange pose;
// the server grabs both cameras through the capture session (capture_session.h), which checks
// the target and stores the pose, and answers OK or an error the program shows on the pendant.
// After the last pose the program sends DONE and the server calibrates the folder it wrote
// (CalibrateDataset, as `tcpcal calibrate DIR`) and answers the TCP and its sigma; or, when the
// poses are a verification run (the ids of `tcpcal plan --verify`, IsVerificationRun), measures
// the tip's wander (VerifyTip, as `tcpcal verify DIR`) and answers PASS or FAIL with it.
//
// Faults, each answered and logged, with the data so far kept and the server still serving:
//   a malformed line (unknown keyword, missing or extra field, a number that does not parse,
//   a quaternion that is not unit, a line longer than max_line_chars) -> ERR, the connection
//   stays open; a pose out of order or with another id than the one accepted at its index ->
//   ERR (session rules); a camera that does not answer or sends no complete frame -> ERR with
//   the camera's name, and the next POSE tries again; a client that disconnects (at any point,
//   even mid-line) -> logged, and the server waits for the next client, which continues the
//   same folder (HELLO answers the next index).
// One client at a time; a second connection waits in the listen backlog until the first ends.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "tcpcal/capture/capture_session.h"
#include "tcpcal/controller/robot_link.h"
#include "tcpcal/controller/vendor_pose.h"

namespace tcpcal {

struct RobotLinkServerOptions {
  // Address to listen on: "0.0.0.0" (every interface), or one interface's address.
  std::string host = "0.0.0.0";
  // TCP port; 0 picks a free one (tests; port() tells which).
  int port = kRobotLinkDefaultPort;
  // A request longer than this without "\n" is answered ERR and skipped up to its "\n".
  int max_line_chars = 512;
  // Return from Serve() after the first successful DONE (the CLI's --once).
  bool stop_after_done = false;
  // Every request, reply and event, one line each, for the operator's console.
  std::function<void(const std::string&)> log;
  void Check() const;
};

class RobotLinkServer {
 public:
  // Binds and listens. Throws InputError naming the address and the system's reason when the
  // port cannot be bound (in use, no permission, bad host). `session` must outlive the server.
  RobotLinkServer(const RobotLinkServerOptions& options, CaptureSession* session);
  ~RobotLinkServer();
  RobotLinkServer(const RobotLinkServer&) = delete;
  RobotLinkServer& operator=(const RobotLinkServer&) = delete;

  int port() const { return port_; }

  // Accepts clients one after the other and answers their requests, until Stop() or, with
  // stop_after_done, a successful DONE.
  void Serve();
  // Makes Serve() return soon (async-signal-safe: it writes one byte to a pipe).
  void Stop();

  // One request line -> one reply line (without "\n", at most kRobotLinkMaxReplyChars).
  // `convention` is the connection's (HELLO sets it). Logs the request's outcome.
  std::string HandleLine(std::string_view line, PoseConvention* convention);

  // The last successful calibration (DONE), if any.
  const std::optional<DatasetCalibration>& calibration() const { return calibration_; }
  // The last successful verification (DONE after a verification run), if any.
  const std::optional<TipVerification>& verification() const { return verification_; }

 private:
  void ServeClient(int fd, const std::string& peer);
  void Log(const std::string& line) const;
  // DONE after the poses of a verification run: the tip's wander (CaptureSession::Verify) and
  // the reply "VERIFY PASS|FAIL RMS r MAX m TOL t" (mm; the largest over the work points).
  std::string Verify();

  RobotLinkServerOptions options_;
  CaptureSession* session_;
  int listen_fd_ = -1;
  int stop_pipe_[2] = {-1, -1};
  int port_ = 0;
  bool done_ = false;
  std::optional<DatasetCalibration> calibration_;
  std::optional<TipVerification> verification_;
};

// A reply line cut to kRobotLinkMaxReplyChars (the end replaced by "...").
std::string FitRobotLinkReply(std::string reply);

}  // namespace tcpcal
