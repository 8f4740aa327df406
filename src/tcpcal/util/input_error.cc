#include "tcpcal/util/input_error.h"

namespace tcpcal {

std::string InputLocation(const std::string& file, int line, const std::string& field) {
  std::string out = file;
  if (line > 0) out += ":" + std::to_string(line);
  if (!field.empty()) out += (out.empty() ? "" : ": ") + std::string("field ") + field;
  return out;
}

void ThrowInputError(const std::string& file, int line, const std::string& field,
                     const std::string& what) {
  const std::string where = InputLocation(file, line, field);
  throw InputError(where.empty() ? what : where + ": " + what);
}

}  // namespace tcpcal
