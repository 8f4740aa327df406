// Tier-1 errors: a violated precondition is a bug in the caller, so it aborts with the
// expression, file and line. Active in every build type (never compiled out), so that a
// release build cannot silently compute with a broken invariant.
#pragma once

#include <sstream>
#include <string>

namespace tcpcal::internal {

[[noreturn]] void CheckFailed(const char* expr, const char* file, int line, const std::string& msg);

}  // namespace tcpcal::internal

#define TCPCAL_CHECK(cond)                                                       \
  do {                                                                           \
    if (!(cond)) ::tcpcal::internal::CheckFailed(#cond, __FILE__, __LINE__, ""); \
  } while (false)

// TCPCAL_CHECK_MSG(x > 0, "x=" << x): the message is streamed only on failure.
#define TCPCAL_CHECK_MSG(cond, stream_expr)                                               \
  do {                                                                                    \
    if (!(cond)) {                                                                        \
      std::ostringstream tcpcal_check_os_;                                                \
      tcpcal_check_os_ << stream_expr;                                                    \
      ::tcpcal::internal::CheckFailed(#cond, __FILE__, __LINE__, tcpcal_check_os_.str()); \
    }                                                                                     \
  } while (false)
