// observations.csv (pixel coordinates) and points.csv (3-D points); the first byte picks which.
#include "fuzz_input.h"
#include "tcpcal/dataset/measurement_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string_view text = tcpcal::fuzz::Text(data + 1, size - 1);
  tcpcal::fuzz::ExpectOnlyInputErrors([&] {
    if (data[0] % 2 == 0) {
      tcpcal::ParseObservationsCsv(text, "observations.csv");
    } else {
      tcpcal::ParsePointsCsv(text, "points.csv");
    }
  });
  return 0;
}
