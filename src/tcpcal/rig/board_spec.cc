#include "tcpcal/rig/board_spec.h"

#include <charconv>
#include <cmath>
#include <optional>
#include <sstream>

#include "tcpcal/util/check.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal {
namespace {

// A calibration board's corner grid and pitch: printed boards have at most a few dozen corners
// a side and squares of millimetres to a decimetre. Beyond these the spec is a typo (and a
// 100000x100000 grid would allocate 10^10 object points).
constexpr int kMaxBoardSide = 1000;
constexpr double kMinBoardPitch_mm = 0.1;
constexpr double kMaxBoardPitch_mm = 1000.0;

constexpr const char* kGrammar =
    "expected chessboard:COLSxROWS:SQUARE_MM or circles:COLSxROWS:SPACING_MM[:asym] "
    "(e.g. chessboard:9x6:25)";

std::vector<std::string_view> Split(std::string_view text, char separator) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  while (true) {
    const size_t end = text.find(separator, start);
    parts.push_back(text.substr(start, end == std::string_view::npos ? end : end - start));
    if (end == std::string_view::npos) return parts;
    start = end + 1;
  }
}

// The whole of `text` as a positive int, else nullopt (from_chars: no locale, no sign, no
// leading whitespace).
std::optional<int> ParseCount(std::string_view text) {
  int value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || text.empty()) {
    return std::nullopt;
  }
  return value;
}

std::optional<double> ParseLength(std::string_view text) {
  // std::from_chars for double is in GCC 12's libstdc++; it ignores the locale as we want.
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || text.empty()) {
    return std::nullopt;
  }
  return value;
}

}  // namespace

void BoardSpec::Check() const {
  TCPCAL_CHECK_MSG(cols >= 2 && rows >= 2, "board " << cols << "x" << rows);
  TCPCAL_CHECK_MSG(std::isfinite(pitch_mm) && pitch_mm > 0.0, "pitch_mm=" << pitch_mm);
}

std::vector<Eigen::Vector3d> BoardSpec::ObjectPoints() const {
  Check();
  std::vector<Eigen::Vector3d> points;
  points.reserve(NumPoints());
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const double x =
          type == BoardSpec::Type::kAsymmetricCircles ? (2 * j + i % 2) * pitch_mm : j * pitch_mm;
      points.emplace_back(x, i * pitch_mm, 0.0);
    }
  }
  return points;
}

std::string BoardSpec::ToString() const {
  // std::to_chars gives the shortest text that reads back as the same double.
  char pitch[64];
  const auto [end, error] = std::to_chars(pitch, pitch + sizeof(pitch), pitch_mm);
  TCPCAL_CHECK(error == std::errc());
  std::ostringstream os;
  os << (type == BoardSpec::Type::kChessboard ? "chessboard" : "circles") << ":" << cols << "x"
     << rows << ":" << std::string_view(pitch, end - pitch);
  if (type == BoardSpec::Type::kAsymmetricCircles) os << ":asym";
  return os.str();
}

BoardSpec ParseBoardSpec(std::string_view text, const std::string& field) {
  const std::string quoted = "'" + std::string(text) + "'";
  const std::vector<std::string_view> parts = Split(text, ':');
  BoardSpec board;
  if (parts.size() < 3 || parts.size() > 4) {
    ThrowInputError("", 0, field, quoted + ": " + kGrammar);
  }
  if (parts[0] == "chessboard") {
    board.type = BoardSpec::Type::kChessboard;
  } else if (parts[0] == "circles") {
    board.type = BoardSpec::Type::kSymmetricCircles;
  } else {
    ThrowInputError("", 0, field,
                    quoted + ": unknown board type '" + std::string(parts[0]) + "'; " + kGrammar);
  }
  if (parts.size() == 4) {
    if (board.type != BoardSpec::Type::kSymmetricCircles || parts[3] != "asym") {
      ThrowInputError("", 0, field,
                      quoted + ": unexpected '" + std::string(parts[3]) +
                          "' (only circles boards take the suffix ':asym'); " + kGrammar);
    }
    board.type = BoardSpec::Type::kAsymmetricCircles;
  }
  const std::vector<std::string_view> size = Split(parts[1], 'x');
  const std::optional<int> cols = size.size() == 2 ? ParseCount(size[0]) : std::nullopt;
  const std::optional<int> rows = size.size() == 2 ? ParseCount(size[1]) : std::nullopt;
  if (!cols || !rows || *cols < 2 || *rows < 2) {
    ThrowInputError("", 0, field,
                    quoted + ": size '" + std::string(parts[1]) +
                        "' is not COLSxROWS with both at least 2 (for a chessboard, count inner "
                        "corners)");
  }
  if (*cols > kMaxBoardSide || *rows > kMaxBoardSide) {
    ThrowInputError("", 0, field,
                    quoted + ": size '" + std::string(parts[1]) + "' has a side beyond " +
                        std::to_string(kMaxBoardSide) + ": no printed board has so many corners");
  }
  const std::optional<double> pitch_mm = ParseLength(parts[2]);
  if (!pitch_mm || !std::isfinite(*pitch_mm) || *pitch_mm <= 0.0) {
    ThrowInputError(
        "", 0, field,
        quoted + ": pitch '" + std::string(parts[2]) + "' is not a positive length in mm");
  }
  if (*pitch_mm < kMinBoardPitch_mm || *pitch_mm > kMaxBoardPitch_mm) {
    ThrowInputError("", 0, field,
                    quoted + ": pitch '" + std::string(parts[2]) +
                        "' mm is outside [0.1, 1000] mm: no printed board has such squares "
                        "(metres or micrometres?)");
  }
  board.cols = *cols;
  board.rows = *rows;
  board.pitch_mm = *pitch_mm;
  return board;
}

}  // namespace tcpcal
