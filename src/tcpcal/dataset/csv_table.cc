#include "tcpcal/dataset/csv_table.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>

#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/input_limits.h"
#include "tcpcal/util/text.h"

namespace tcpcal {
namespace {

std::string Join(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : ",") + s;
  return out;
}

}  // namespace

CsvTable CsvTable::Parse(std::string_view contents, const std::string& file) {
  CsvTable table;
  table.file_ = file;
  int line_number = 0;
  bool have_header = false;
  size_t pos = 0;
  while (pos <= contents.size()) {
    const size_t nl = contents.find('\n', pos);
    std::string_view line =
        contents.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? contents.size() + 1 : nl + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::string_view trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    std::vector<std::string> cells;
    for (std::string_view cell : SplitCells(line)) cells.emplace_back(cell);
    if (!have_header) {
      for (size_t c = 0; c < cells.size(); ++c) {
        if (cells[c].empty())
          ThrowInputError(file, line_number, "", "empty column name in the header");
        for (size_t d = 0; d < c; ++d)
          if (ToLower(cells[d]) == ToLower(cells[c]))
            ThrowInputError(file, line_number, cells[c], "duplicate column");
      }
      table.header_ = std::move(cells);
      have_header = true;
      continue;
    }
    if (cells.size() != table.header_.size())
      ThrowInputError(file, line_number, "",
                      "has " + std::to_string(cells.size()) + " cells, the header has " +
                          std::to_string(table.header_.size()) + " (" + Join(table.header_) + ")");
    table.rows_.push_back({line_number, std::move(cells)});
  }
  if (!have_header) ThrowInputError(file, 0, "", "empty file: expected a header row");
  return table;
}

CsvTable CsvTable::Read(const std::filesystem::path& path) {
  return Parse(ReadFileToString(path), path.string());
}

int CsvTable::FindColumn(std::string_view name) const {
  const std::string lower = ToLower(name);
  for (size_t c = 0; c < header_.size(); ++c)
    if (ToLower(header_[c]) == lower) return static_cast<int>(c);
  return -1;
}

int CsvTable::RequireColumn(std::string_view name) const {
  const int c = FindColumn(name);
  if (c < 0)
    ThrowInputError(file_, 1, "",
                    "missing column '" + std::string(name) + "' (columns: " + Join(header_) + ")");
  return c;
}

void CsvTable::RejectUnknownColumns(const std::vector<std::string>& allowed) const {
  for (const std::string& h : header_) {
    bool ok = false;
    for (const std::string& a : allowed) ok = ok || ToLower(a) == ToLower(h);
    if (!ok) ThrowInputError(file_, 1, h, "unknown column (expected " + Join(allowed) + ")");
  }
}

const std::string& CsvTable::Cell(const CsvRow& row, int column) const {
  TCPCAL_CHECK(column >= 0 && column < static_cast<int>(row.cells.size()));
  return row.cells[column];
}

double CsvTable::Number(const CsvRow& row, int column) const {
  const std::string& cell = Cell(row, column);
  double value = 0.0;
  const char* begin = cell.data();
  const char* end = cell.data() + cell.size();
  if (!cell.empty() && *begin == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (cell.empty() || ec != std::errc() || ptr != end)
    ThrowInputError(file_, row.line, header_[column], "not a number '" + cell + "'");
  if (!std::isfinite(value))
    ThrowInputError(file_, row.line, header_[column], "not finite '" + cell + "'");
  return value;
}

double CsvTable::BoundedNumber(const CsvRow& row, int column, double limit, const std::string& unit,
                               const std::string& why) const {
  const double value = Number(row, column);
  RequireMagnitudeAtMost(value, limit, unit, InputLocation(file_, row.line, ""), header_[column],
                         why);
  return value;
}

const std::string& CsvTable::Id(const CsvRow& row, int column) const {
  const std::string& cell = Cell(row, column);
  if (cell.empty()) ThrowInputError(file_, row.line, header_[column], "empty id");
  return cell;
}

}  // namespace tcpcal
