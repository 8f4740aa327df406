// cell.json.
#include "fuzz_input.h"
#include "tcpcal/dataset/cell_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  tcpcal::fuzz::ExpectOnlyInputErrors(
      [&] { tcpcal::ParseCellJson(std::string(tcpcal::fuzz::Text(data, size)), "cell.json"); });
  return 0;
}
