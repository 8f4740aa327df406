// Test support: the robot controller's side of the robot link (docs/robot-link.md), a TCP
// client on 127.0.0.1 that sends lines and reads the server's one-line replies.
#pragma once

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>

namespace tcpcal::testing {

class RobotLinkClient {
 public:
  explicit RobotLinkClient(int port) {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<uint16_t>(port));
    inet_pton(AF_INET, "127.0.0.1", &address.sin_addr);
    connected_ = connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0;
  }
  ~RobotLinkClient() { Close(); }
  RobotLinkClient(const RobotLinkClient&) = delete;
  RobotLinkClient& operator=(const RobotLinkClient&) = delete;

  bool connected() const { return connected_; }
  void SendRaw(const std::string& bytes) {
    ASSERT_EQ(send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL),
              static_cast<ssize_t>(bytes.size()));
  }
  // Sends `line` (which ends in "\n") and returns the reply without its "\n" ("" when the
  // server closed the connection).
  std::string Request(const std::string& line) {
    SendRaw(line);
    std::string reply;
    char c = 0;
    while (recv(fd_, &c, 1, 0) == 1 && c != '\n') reply += c;
    return reply;
  }
  void Close() {
    if (fd_ >= 0) close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
};

}  // namespace tcpcal::testing
