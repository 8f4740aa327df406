// Shared by the fuzz targets: the contract every parser of outside input keeps is that it
// returns, or throws InputError; anything else (another exception, a CHECK, a sanitizer report,
// a hang) is a bug the fuzzer reports. docs/fuzzing.md.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "tcpcal/util/input_error.h"

namespace tcpcal::fuzz {

// The fuzzer's bytes as text.
inline std::string_view Text(const uint8_t* data, size_t size) {
  return std::string_view(reinterpret_cast<const char*>(data), size);
}

// Runs `parse`, swallowing only InputError (the parsers' documented outcome for bad input).
template <typename F>
void ExpectOnlyInputErrors(F&& parse) {
  try {
    parse();
  } catch (const InputError&) {
  }
}

// A file of this process in the temp folder, for parsers that read a path ("NAME" is part of
// the file name, `extension` tells OpenCV's FileStorage the format).
inline std::filesystem::path TempFile(const std::string& name, const std::string& extension) {
  return std::filesystem::temp_directory_path() /
         ("tcpcal_fuzz_" + std::to_string(getpid()) + "_" + name + extension);
}

// Replaces the file at `path` with `bytes`.
inline void WriteFile(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace tcpcal::fuzz
