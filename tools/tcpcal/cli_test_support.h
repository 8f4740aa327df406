// What the command-line tests (*_test.cc here) share: running build/tcpcal as a process with
// its exit code, stdout and stderr, and a scratch folder per test process.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace tcpcal::cli::testing {

struct Result {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

inline std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

inline void WriteAll(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// An empty folder <build>/cli_test_scratch/<name>_<pid> (ctest runs each test in its own
// process, so the pid keeps parallel tests apart).
inline std::filesystem::path ScratchDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(TCPCAL_BINARY_DIR) / "cli_test_scratch" /
                                    (name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Runs `tcpcal ARGS` (ARGS already shell-quoted where needed).
inline Result Tcpcal(const std::string& args) {
  static int counter = 0;
  const std::filesystem::path dir = ScratchDir("run" + std::to_string(counter++));
  const std::string command = std::string(TCPCAL_CLI) + " " + args + " >" + (dir / "out").string() +
                              " 2>" + (dir / "err").string();
  const int status = std::system(command.c_str());
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadAll(dir / "out");
  r.err = ReadAll(dir / "err");
  std::filesystem::remove_all(dir);
  return r;
}

inline std::string Describe(const Result& r) {
  return "exit " + std::to_string(r.exit_code) + "\n--- stdout\n" + r.out + "\n--- stderr\n" +
         r.err;
}

// A dataset `tcpcal simulate SIMULATE_ARGS` writes, once per build, into
// <build>/cli_test_data/<name>: simulated into a folder of its own and renamed into place, so
// parallel test processes share it safely. Expects the simulation to succeed.
inline std::filesystem::path SimulatedDataset(const std::string& name,
                                              const std::string& simulate_args) {
  namespace fs = std::filesystem;
  static std::map<std::string, fs::path> cache;
  if (auto it = cache.find(name); it != cache.end()) return it->second;
  const fs::path final_dir = fs::path(TCPCAL_BINARY_DIR) / "cli_test_data" / name;
  if (!fs::exists(final_dir / "truth.json")) {
    const fs::path tmp = final_dir.string() + ".tmp" + std::to_string(::getpid());
    fs::remove_all(tmp);
    fs::create_directories(tmp.parent_path());
    const Result r = Tcpcal("simulate --out " + tmp.string() + " " + simulate_args);
    EXPECT_EQ(r.exit_code, 0) << Describe(r);
    std::error_code ec;
    fs::rename(tmp, final_dir, ec);  // fails harmlessly when another process was first
    if (ec) fs::remove_all(tmp);
  }
  return cache[name] = final_dir;
}

}  // namespace tcpcal::cli::testing
