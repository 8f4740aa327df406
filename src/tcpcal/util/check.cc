#include "tcpcal/util/check.h"

#include <cstdio>
#include <cstdlib>

namespace tcpcal::internal {

void CheckFailed(const char* expr, const char* file, int line, const std::string& msg) {
  std::fprintf(stderr, "tcpcal: internal check failed: %s at %s:%d%s%s\n", expr, file, line,
               msg.empty() ? "" : ": ", msg.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace tcpcal::internal
