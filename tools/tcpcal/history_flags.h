// Shared by calibrate, check and history: where the history database is, and the record time.
#pragma once

#include <chrono>
#include <ctime>
#include <filesystem>
#include <string>

namespace tcpcal::cli {

inline constexpr const char* kHistoryFileName = "tcpcal-history.sqlite";

// --history when given, else the database beside the cell file, else none ("").
inline std::string HistoryPath(const std::string& history_flag, const std::string& cell_path) {
  if (!history_flag.empty()) return history_flag;
  if (cell_path.empty()) return "";
  return (std::filesystem::absolute(cell_path).parent_path() / kHistoryFileName).string();
}

inline std::string UtcTimestamp() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace tcpcal::cli
