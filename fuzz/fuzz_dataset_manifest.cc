// dataset.json.
#include "fuzz_input.h"
#include "tcpcal/dataset/dataset_manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  tcpcal::fuzz::ExpectOnlyInputErrors(
      [&] { tcpcal::ParseDatasetManifest(tcpcal::fuzz::Text(data, size), "dataset.json"); });
  return 0;
}
