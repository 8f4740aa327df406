// Tier-3 errors: bad input files and arguments. Thrown by readers and parsers with a message
// that names the file, the line and the field ("poses.csv:7: field q1: not a number 'abc'");
// the CLI catches it and exits with status 2. Library code below the CLI never prints.
#pragma once

#include <stdexcept>
#include <string>

namespace tcpcal {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// "FILE:LINE: field FIELD: WHAT" (LINE omitted when 0, FIELD when empty).
std::string InputLocation(const std::string& file, int line, const std::string& field);

[[noreturn]] void ThrowInputError(const std::string& file, int line, const std::string& field,
                                  const std::string& what);

}  // namespace tcpcal
