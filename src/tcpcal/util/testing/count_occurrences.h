// Counting in a test's text output (HTML, SVG, logs).
#pragma once

#include <string>

namespace tcpcal::testing {

// How often `what` (non-empty) occurs in `text`, overlapping occurrences included.
inline int CountOccurrences(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++n;
  return n;
}

}  // namespace tcpcal::testing
