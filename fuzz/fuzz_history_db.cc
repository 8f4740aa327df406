// The calibration history database (SQLite) as `tcpcal history` reads it: opened, its schema
// version checked, every record listed, and the integrity check `tcpcal history` can run.
// HistoryDb opens a path, so the input is written to a file in the temp folder first.
#include "fuzz_input.h"
#include "tcpcal/dataset/history.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::filesystem::path path = tcpcal::fuzz::TempFile("history", ".sqlite");
  std::filesystem::remove(path.string() + "-journal");  // a journal would be replayed
  tcpcal::fuzz::WriteFile(path, tcpcal::fuzz::Text(data, size));
  tcpcal::fuzz::ExpectOnlyInputErrors([&] {
    const tcpcal::HistoryDb db(path);
    (void)db.List();
    (void)db.List("tool");
    (void)db.IntegrityCheck();
  });
  return 0;
}
