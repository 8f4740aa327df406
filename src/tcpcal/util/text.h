// Small text operations every reader of tcpcal's text formats shares (CSV tables, pose files,
// controller literals). ASCII only: the formats are ASCII, and a byte >= 0x80 is never a space
// or a letter here, whatever the locale.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace tcpcal {

// `text` with ASCII letters lower-cased.
std::string ToLower(std::string_view text);

// `text` without leading and trailing white space (space, \t, \n, \v, \f, \r).
std::string_view Trim(std::string_view text);

// The cells of one line split at every `separator`, each trimmed: "a, b,,c" gives
// {"a", "b", "", "c"}; an empty line gives one empty cell. Views into `line`.
std::vector<std::string_view> SplitCells(std::string_view line, char separator = ',');

// The lines of `text` without their terminators ("\n" or "\r\n"); a text ending in a newline
// ends with an empty line. Views into `text`.
std::vector<std::string_view> SplitLines(std::string_view text);

}  // namespace tcpcal
