// A small CSV reader for tcpcal's data files (observations.csv, points.csv, ...): a header row
// of column names, then one row per record, every cell remembered with its line so that errors
// name file, line and field ("points.csv:7: field x_mm: not a number 'abc'"). Comma-separated,
// no quoting (no tcpcal file needs it); cells are trimmed; blank lines and lines starting with
// '#' are skipped. Column names match case-insensitively.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace tcpcal {

struct CsvRow {
  int line = 0;  // 1-based line in the file
  std::vector<std::string> cells;
};

class CsvTable {
 public:
  // Throws InputError naming `file` for an empty file (no header), an empty or duplicate
  // column name, or a row whose cell count differs from the header's.
  static CsvTable Parse(std::string_view contents, const std::string& file);
  static CsvTable Read(const std::filesystem::path& path);

  const std::string& file() const { return file_; }
  const std::vector<std::string>& header() const { return header_; }
  const std::vector<CsvRow>& rows() const { return rows_; }

  // Index of a column, or -1.
  int FindColumn(std::string_view name) const;
  // Index of a required column; InputError "FILE:1: missing column 'x_mm' (columns: ...)".
  int RequireColumn(std::string_view name) const;
  // InputError for a column not in `allowed`: a misspelt name must not be silently ignored.
  void RejectUnknownColumns(const std::vector<std::string>& allowed) const;

  const std::string& Cell(const CsvRow& row, int column) const;
  // A finite number; InputError "FILE:LINE: field NAME: not a number 'abc'" otherwise.
  double Number(const CsvRow& row, int column) const;
  // Number, also refused (util/input_limits.h's message) when its magnitude exceeds `limit`.
  double BoundedNumber(const CsvRow& row, int column, double limit, const std::string& unit,
                       const std::string& why) const;
  // A non-empty identifier; InputError otherwise.
  const std::string& Id(const CsvRow& row, int column) const;

 private:
  std::string file_;
  std::vector<std::string> header_;
  std::vector<CsvRow> rows_;
};

}  // namespace tcpcal
