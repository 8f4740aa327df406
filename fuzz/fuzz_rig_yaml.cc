// rig.yaml in both forms (OpenCV FileStorage YAML/XML/JSON): the first byte picks the one-file
// form or the two-file form, whose two files are the input split at its first "\n---8<---\n".
// LoadStereoRig reads files, so the input is written to files in the temp folder first.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_input.h"
#include "tcpcal/camera/stereo_rig.h"

namespace {

std::filesystem::path TempFile(const char* name) {
  return std::filesystem::temp_directory_path() /
         ("tcpcal_fuzz_rig_" + std::to_string(getpid()) + "_" + name + ".yml");
}

void Write(const std::filesystem::path& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const std::filesystem::path first = TempFile("intrinsics"),
                                     second = TempFile("extrinsics");
  const std::string_view text = tcpcal::fuzz::Text(data + 1, size - 1);
  if (data[0] % 2 == 0) {
    Write(first, text);
    tcpcal::fuzz::ExpectOnlyInputErrors([&] { tcpcal::LoadStereoRig(first); });
  } else {
    constexpr std::string_view kSplit = "\n---8<---\n";
    const size_t at = text.find(kSplit);
    Write(first, text.substr(0, at));
    Write(second,
          at == std::string_view::npos ? std::string_view() : text.substr(at + kSplit.size()));
    tcpcal::fuzz::ExpectOnlyInputErrors([&] { tcpcal::LoadStereoRig(first, second); });
  }
  return 0;
}
