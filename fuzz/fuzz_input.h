// Shared by the fuzz targets: the contract every parser of outside input keeps is that it
// returns, or throws InputError; anything else (another exception, a CHECK, a sanitizer report,
// a hang) is a bug the fuzzer reports. docs/fuzzing.md.
#pragma once

#include <cstddef>
#include <cstdint>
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

}  // namespace tcpcal::fuzz
