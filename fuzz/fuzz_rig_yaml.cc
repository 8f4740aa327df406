// rig.yaml in both forms (OpenCV FileStorage YAML/XML/JSON): the first byte picks the one-file
// form or the two-file form, whose two files are the input split at its first "\n---8<---\n".
// LoadStereoRig reads files, so the input is written to files in the temp folder first.
#include "fuzz_input.h"
#include "tcpcal/camera/stereo_rig.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const std::filesystem::path first = tcpcal::fuzz::TempFile("rig_intrinsics", ".yml"),
                                     second = tcpcal::fuzz::TempFile("rig_extrinsics", ".yml");
  const std::string_view text = tcpcal::fuzz::Text(data + 1, size - 1);
  if (data[0] % 2 == 0) {
    tcpcal::fuzz::WriteFile(first, text);
    tcpcal::fuzz::ExpectOnlyInputErrors([&] { tcpcal::LoadStereoRig(first); });
  } else {
    constexpr std::string_view kSplit = "\n---8<---\n";
    const size_t at = text.find(kSplit);
    tcpcal::fuzz::WriteFile(first, text.substr(0, at));
    tcpcal::fuzz::WriteFile(second, at == std::string_view::npos ? std::string_view()
                                                                 : text.substr(at + kSplit.size()));
    tcpcal::fuzz::ExpectOnlyInputErrors([&] { tcpcal::LoadStereoRig(first, second); });
  }
  return 0;
}
