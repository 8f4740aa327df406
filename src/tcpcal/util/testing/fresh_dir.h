// A test's own scratch folder under the system's temporary directory.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace tcpcal::testing {

// TMPDIR/tcpcal_NAME_PID, removed if it exists (not created): the process id keeps two test
// runs at once, and ctest's parallel cases, out of each other's files.
inline std::filesystem::path FreshTestDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("tcpcal_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

}  // namespace tcpcal::testing
