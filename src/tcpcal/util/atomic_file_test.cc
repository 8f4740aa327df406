#include "tcpcal/util/atomic_file.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include "tcpcal/util/input_error.h"

namespace tcpcal {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / ("tcpcal_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(AtomicFileTest, WritesAndReplacesWithoutLeavingTemporaries) {
  const fs::path dir = TempDir("atomic");
  const fs::path file = dir / "tool.json";
  WriteFileAtomically(file, "first");
  EXPECT_EQ(ReadFileToString(file), "first");
  WriteFileAtomically(file, "second, longer");
  EXPECT_EQ(ReadFileToString(file), "second, longer");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);
  fs::remove_all(dir);
}

TEST(AtomicFileTest, UnwritableDirectoryThrowsNamingThePath) {
  const fs::path file = "/nonexistent_dir_for_tcpcal/x.json";
  try {
    WriteFileAtomically(file, "x");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos);
  }
}

TEST(AtomicFileTest, MissingFileThrows) {
  EXPECT_THROW(ReadFileToString("/nonexistent_dir_for_tcpcal/x.json"), InputError);
}

}  // namespace
}  // namespace tcpcal
