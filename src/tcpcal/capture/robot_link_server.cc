#include "tcpcal/capture/robot_link_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "tcpcal/pipeline/misfit_verdict.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/number_format.h"

namespace tcpcal {
namespace {

std::string Vec(const Eigen::Vector3d& v) {
  return "[" + FormatFixedAsPrintf(v.x(), kRobotLinkToolDecimals) + "," +
         FormatFixedAsPrintf(v.y(), kRobotLinkToolDecimals) + "," +
         FormatFixedAsPrintf(v.z(), kRobotLinkToolDecimals) + "]";
}

bool SendAll(int fd, const std::string& data) {
  size_t sent = 0;
  while (sent < data.size()) {
    const ssize_t n = send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    sent += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

std::string FitRobotLinkReply(std::string reply) {
  for (char& c : reply) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  if (reply.size() > kRobotLinkMaxReplyChars) {
    reply.resize(kRobotLinkMaxReplyChars - 3);
    reply += "...";
  }
  return reply;
}

void RobotLinkServerOptions::Check() const {
  TCPCAL_CHECK_MSG(port >= 0 && port <= 65535, "port=" << port);
  TCPCAL_CHECK_MSG(max_line_chars >= 80, "max_line_chars=" << max_line_chars);
}

RobotLinkServer::RobotLinkServer(const RobotLinkServerOptions& options, CaptureSession* session)
    : options_(options), session_(session) {
  options_.Check();
  TCPCAL_CHECK(session_ != nullptr);
  const std::string where = options_.host + ":" + std::to_string(options_.port);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(options_.port));
  if (inet_pton(AF_INET, options_.host.c_str(), &address.sin_addr) != 1) {
    throw InputError("host '" + options_.host + "' is not an IPv4 address");
  }
  listen_fd_ = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw InputError(where + ": socket: " + std::strerror(errno));
  const int yes = 1;
  setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  if (bind(listen_fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 ||
      listen(listen_fd_, 4) != 0) {
    const std::string reason = std::strerror(errno);
    close(listen_fd_);
    listen_fd_ = -1;
    throw InputError(where + ": cannot listen: " + reason);
  }
  socklen_t length = sizeof(address);
  getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&address), &length);
  port_ = ntohs(address.sin_port);
  TCPCAL_CHECK(pipe2(stop_pipe_, O_CLOEXEC | O_NONBLOCK) == 0);
}

RobotLinkServer::~RobotLinkServer() {
  if (listen_fd_ >= 0) close(listen_fd_);
  for (int fd : stop_pipe_) {
    if (fd >= 0) close(fd);
  }
}

void RobotLinkServer::Stop() {
  const char byte = 1;
  [[maybe_unused]] const ssize_t n = write(stop_pipe_[1], &byte, 1);
}

void RobotLinkServer::Log(const std::string& line) const {
  if (options_.log) options_.log(line);
}

std::string RobotLinkServer::HandleLine(std::string_view line, PoseConvention* convention) {
  const StatusOr<RobotLinkRequest> request = ParseRobotLinkRequest(line, *convention);
  if (!request.ok()) {
    const std::string reply = FitRobotLinkReply("ERR 0 " + request.status().message());
    Log("malformed request '" + std::string(line.substr(0, 120)) +
        "': " + request.status().message());
    return reply;
  }
  const RobotLinkRequest& r = request.value();
  switch (r.kind) {
    case RobotLinkRequest::Kind::kHello: {
      *convention = r.convention;
      const int next = session_->NextIndex();
      Log("HELLO: " + std::to_string(r.num_poses) + " poses, " + PoseConventionName(r.convention) +
          " convention; " + std::to_string(next - 1) + " already accepted, next is " +
          std::to_string(next));
      return "OK HELLO " + std::to_string(next);
    }
    case RobotLinkRequest::Kind::kPose: {
      const PoseOutcome outcome = session_->AddPose(r.index, r.id, r.base_from_flange);
      for (const std::string& note : outcome.notes) Log("  grab: " + note);
      const std::string tag = std::to_string(r.index) + " " + r.id;
      if (!outcome.status.ok()) {
        Log("pose " + tag + ": ERR " + outcome.status.ToString());
        return FitRobotLinkReply("ERR " + std::to_string(r.index) + " " + outcome.status.message());
      }
      if (outcome.repeated) {
        Log("pose " + tag + ": accepted before, kept");
      } else {
        Log("pose " + tag + ": OK, " + outcome.quality.Line());
      }
      return "OK " + tag;
    }
    case RobotLinkRequest::Kind::kDone: {
      if (session_->IsVerification()) return Verify();
      Log("DONE after " + std::to_string(session_->accepted().size()) + " poses: calibrating " +
          session_->options().out_dir.string());
      StatusOr<DatasetCalibration> calibration = session_->Calibrate();
      if (!calibration.ok()) {
        Log("calibration failed: " + calibration.status().ToString());
        return FitRobotLinkReply("ERR 0 calibration failed: " + calibration.status().message());
      }
      calibration_ = std::move(calibration.value());
      done_ = true;
      const TcpEstimate& e = calibration_->Result();
      Log(e.BriefReport());
      // A result `tcpcal calibrate` would mark failed is not sent as a TCP: the program writes
      // the tool data only on a "TCP" reply.
      const MisfitVerdict misfit =
          JudgeMisfit(e, calibration_->dataset, session_->options().calibration.noise);
      if (!misfit.far_off_kinematics.empty()) Log("warning: " + misfit.far_off_kinematics);
      if (misfit.level == MisfitLevel::kGross) {
        Log("calibration failed: " + DescribeGrossMisfit(misfit));
        for (const MisfitCause& c : misfit.causes) Log("  likely cause: " + c.cause + ": " + c.fix);
        return FitRobotLinkReply("ERR 0 calibration failed: residuals " +
                                 FormatSignificant(misfit.factor, 3) +
                                 " x the noise model; see the server's log");
      }
      return FitRobotLinkReply("TCP " + Vec(e.tcp_in_flange) + " SIGMA " + Vec(e.tcp_sigma_mm));
    }
  }
  return "ERR 0 internal error";
}

std::string RobotLinkServer::Verify() {
  Log("DONE after " + std::to_string(session_->accepted().size()) +
      " poses of a verification run: measuring the tip in " + session_->options().out_dir.string());
  StatusOr<TipVerification> verification = session_->Verify();
  if (!verification.ok()) {
    Log("verification failed: " + verification.status().ToString());
    return FitRobotLinkReply("ERR 0 verification failed: " + verification.status().message());
  }
  const TipVerification& v = verification.value();
  for (const std::string& note : v.notes) Log("  " + note);
  Log(std::string(v.passed ? "PASS: " : "FAIL: ") + v.verdict);
  double rms = 0.0, max = 0.0;
  for (const WorkPointWander& w : v.work_points) {
    rms = std::max(rms, w.wander.rms_mm);
    max = std::max(max, w.wander.max_mm);
  }
  verification_ = std::move(verification.value());
  done_ = true;
  return FitRobotLinkReply(std::string("VERIFY ") + (v.passed ? "PASS" : "FAIL") + " RMS " +
                           FormatFixedAsPrintf(rms, 4) + " MAX " + FormatFixedAsPrintf(max, 4) +
                           " TOL " + FormatFixedAsPrintf(v.tolerance_mm, 4));
}

void RobotLinkServer::ServeClient(int fd, const std::string& peer) {
  Log("client " + peer + " connected");
  PoseConvention convention = PoseConvention::kAbb;
  std::string pending;
  bool skipping = false;  // inside an over-long line, up to its "\n"
  char buffer[4096];
  while (true) {
    pollfd fds[2] = {{fd, POLLIN, 0}, {stop_pipe_[0], POLLIN, 0}};
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if ((fds[1].revents & POLLIN) != 0) break;
    const ssize_t n = recv(fd, buffer, sizeof(buffer), 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      Log("client " + peer + " disconnected" +
          (pending.empty() ? std::string() : " in the middle of a line (dropped)") + "; " +
          std::to_string(session_->accepted().size()) + " accepted poses kept in " +
          session_->options().out_dir.string());
      break;
    }
    pending.append(buffer, static_cast<size_t>(n));
    size_t newline;
    while ((newline = pending.find('\n')) != std::string::npos) {
      const std::string line = pending.substr(0, newline);
      pending.erase(0, newline + 1);
      if (skipping) {
        skipping = false;
        continue;
      }
      const std::string reply =
          line.size() > static_cast<size_t>(options_.max_line_chars)
              ? FitRobotLinkReply("ERR 0 line longer than " +
                                  std::to_string(options_.max_line_chars) + " characters")
              : HandleLine(line, &convention);
      if (line.size() > static_cast<size_t>(options_.max_line_chars)) {
        Log("client " + peer + ": line longer than " + std::to_string(options_.max_line_chars) +
            " characters, skipped");
      }
      if (!SendAll(fd, reply + "\n")) {
        Log("client " + peer + ": reply not delivered (" + std::strerror(errno) + ")");
        close(fd);
        return;
      }
      if (done_ && options_.stop_after_done) {
        close(fd);
        return;
      }
    }
    if (!skipping && pending.size() > static_cast<size_t>(options_.max_line_chars)) {
      Log("client " + peer + ": line longer than " + std::to_string(options_.max_line_chars) +
          " characters, skipped");
      pending.clear();
      skipping = true;
      if (!SendAll(fd, FitRobotLinkReply("ERR 0 line longer than " +
                                         std::to_string(options_.max_line_chars) + " characters") +
                           "\n")) {
        break;
      }
    } else if (skipping) {
      pending.clear();
    }
  }
  close(fd);
}

void RobotLinkServer::Serve() {
  Log("listening on " + options_.host + ":" + std::to_string(port_));
  while (!(done_ && options_.stop_after_done)) {
    pollfd fds[2] = {{listen_fd_, POLLIN, 0}, {stop_pipe_[0], POLLIN, 0}};
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if ((fds[1].revents & POLLIN) != 0) break;
    sockaddr_in peer{};
    socklen_t length = sizeof(peer);
    const int fd = accept4(listen_fd_, reinterpret_cast<sockaddr*>(&peer), &length, SOCK_CLOEXEC);
    if (fd < 0) continue;
    char text[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &peer.sin_addr, text, sizeof(text));
    ServeClient(fd, std::string(text) + ":" + std::to_string(ntohs(peer.sin_port)));
  }
  Log("server stopped");
}

}  // namespace tcpcal
