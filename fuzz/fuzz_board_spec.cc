// The --board text of `tcpcal calibrate-rig` and `tcpcal detect`.
#include "fuzz_input.h"
#include "tcpcal/rig/board_spec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  tcpcal::fuzz::ExpectOnlyInputErrors([&] {
    const tcpcal::BoardSpec board =
        tcpcal::ParseBoardSpec(tcpcal::fuzz::Text(data, size), "--board");
    board.Check();  // what parsed is a valid board
    (void)board.ObjectPoints();
  });
  return 0;
}
