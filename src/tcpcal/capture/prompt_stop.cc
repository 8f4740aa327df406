#include "tcpcal/capture/prompt_stop.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <mutex>
#include <thread>

#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

std::atomic<bool> g_requested{false};
std::atomic<void (*)()> g_on_stop{nullptr};
std::atomic<double> g_deadline_s{kPromptStopDeadline_s};
std::atomic<int> g_exit_status{0};
int g_wake[2] = {-1, -1};  // the handler writes a byte, the watchdog reads it

// The last line, kept as a fixed buffer so that the watchdog can write it with write(2) while
// the program may be anywhere (even inside an allocation).
std::mutex g_line_mutex;
char g_last_line[512] = {};

[[noreturn]] void ExitNow() {
  std::fflush(stdout);
  {
    std::lock_guard<std::mutex> lock(g_line_mutex);
    size_t n = 0;
    while (n < sizeof(g_last_line) && g_last_line[n] != '\0') ++n;
    if (n > 0) {
      [[maybe_unused]] ssize_t w = write(STDOUT_FILENO, g_last_line, n);
      w = write(STDOUT_FILENO, "\n", 1);
    }
  }
  _exit(g_exit_status.load());
}

void OnSignal(int) {
  if (g_requested.exchange(true)) {
    // The second signal: the operator does not want to wait. _exit is async-signal-safe; the
    // last line is not written (the watchdog's lock may be held).
    _exit(g_exit_status.load());
  }
  if (void (*stop)() = g_on_stop.load(); stop != nullptr) stop();
  const char byte = 1;
  [[maybe_unused]] const ssize_t n = write(g_wake[1], &byte, 1);
}

void Watchdog() {
  char byte = 0;
  while (read(g_wake[0], &byte, 1) < 0 && errno == EINTR) {
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(g_deadline_s.load()));
  ExitNow();
}

}  // namespace

void PromptStop::Install(void (*on_stop)(), double deadline_s) {
  TCPCAL_CHECK_MSG(deadline_s > 0.0 && deadline_s < 60.0, "deadline_s=" << deadline_s);
  g_on_stop.store(on_stop);
  g_deadline_s.store(deadline_s);
  static std::once_flag once;
  std::call_once(once, [] {
    TCPCAL_CHECK(pipe2(g_wake, O_CLOEXEC) == 0);
    std::thread(Watchdog).detach();
    struct sigaction action = {};
    action.sa_handler = OnSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;
    TCPCAL_CHECK(sigaction(SIGINT, &action, nullptr) == 0);
    TCPCAL_CHECK(sigaction(SIGTERM, &action, nullptr) == 0);
  });
}

void PromptStop::SetExit(int status, const std::string& last_line) {
  g_exit_status.store(status);
  std::lock_guard<std::mutex> lock(g_line_mutex);
  const size_t n = std::min(last_line.size(), sizeof(g_last_line) - 1);
  last_line.copy(g_last_line, n);
  g_last_line[n] = '\0';
}

bool PromptStop::Requested() { return g_requested.load(); }

}  // namespace tcpcal
