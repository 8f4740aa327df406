// One robot-link request line as `tcpcal serve` reads it from the socket; the first byte picks
// the convention the connection's HELLO named (abb or ur). Bad lines are a Status, never an
// exception.
#include "fuzz_input.h"
#include "tcpcal/controller/robot_link.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const tcpcal::PoseConvention convention =
      data[0] % 2 == 0 ? tcpcal::PoseConvention::kAbb : tcpcal::PoseConvention::kUr;
  (void)tcpcal::ParseRobotLinkRequest(tcpcal::fuzz::Text(data + 1, size - 1), convention);
  return 0;
}
