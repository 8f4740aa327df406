// SIGINT/SIGTERM for the long-running capture commands (`tcpcal serve`, `tcpcal capture`): the
// first signal asks the command to stop (the `on_stop` given, which must be async-signal-safe,
// such as RobotLinkServer::Stop) and starts a deadline. A command whose cameras answer stops
// in milliseconds; one whose cameras have gone away would wait for Aravis, which retries every
// GVCP command 5 times with a 500 ms timeout (the trigger of a grab in progress, then
// AcquisitionStop and the release of control as each camera is closed): 20 s measured with two
// fake cameras stopped. When the process has not exited by the deadline, a watchdog thread
// ends it with _exit and the exit status set by SetExit. A second signal ends it at once.
//
// Nothing accepted is lost by that: the capture session's commit point is the atomic rename of
// poses.csv (capture_session.h), so at any instant a pose is either accepted and on disk or
// not accepted; images already written for a pose not yet committed are replaced when the pose
// is sent again.
#pragma once

#include <string>

namespace tcpcal {

// The default deadline, s: under the 1 s an operator (or a supervisor such as systemd, whose
// stop is SIGTERM) should wait, with room for the process's own exit after it.
inline constexpr double kPromptStopDeadline_s = 0.8;

class PromptStop {
 public:
  // Installs the SIGINT and SIGTERM handlers and starts the watchdog thread (once per process;
  // a second call only replaces on_stop and the deadline). on_stop may be null.
  static void Install(void (*on_stop)(), double deadline_s = kPromptStopDeadline_s);
  // The exit status, and a line for stdout, of a process the deadline (or a second signal)
  // ends; the defaults are 0 and nothing. Not async-signal-safe: call from the program, not
  // from a handler.
  static void SetExit(int status, const std::string& last_line = "");
  // Whether a stop signal has come.
  static bool Requested();
};

}  // namespace tcpcal
