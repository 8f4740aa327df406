// Never lose or half-write a user's file: output goes to a temporary file in the same
// directory, which is flushed and renamed over the destination only when complete. A crash or
// an exception before Commit() leaves the old file (if any) untouched.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace tcpcal {

// Writes `contents` to `path` atomically. Throws InputError naming the path on failure.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view contents);

// Reads a whole file. Throws InputError naming the path when it cannot be read.
std::string ReadFileToString(const std::filesystem::path& path);

}  // namespace tcpcal
