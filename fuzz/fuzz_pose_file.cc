// Pose files in every format of --pose-format (the eleven vendor CSV and text forms and joints,
// with the IRB 2400's limits and FK), and the one-pose strings of `tcpcal plan --start`. The
// first byte picks the format and the parser, the rest is the file.
#include "fuzz_input.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/robot/irb2400.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const tcpcal::SerialChain robot = tcpcal::Irb2400();
  static const std::vector<std::string> names = tcpcal::PoseFileFormatNames();
  const tcpcal::PoseFileFormat format = tcpcal::ParsePoseFileFormat(names[data[0] % names.size()]);
  const std::string_view text = tcpcal::fuzz::Text(data + 1, size - 1);
  const tcpcal::PoseFileOptions options{&robot};
  tcpcal::fuzz::ExpectOnlyInputErrors([&] {
    if ((data[0] / names.size()) % 2 == 0) {
      tcpcal::ParsePoseFile(text, format, "poses", options);
    } else {
      tcpcal::ParsePoseString(text, format, "--start", options);
    }
  });
  return 0;
}
