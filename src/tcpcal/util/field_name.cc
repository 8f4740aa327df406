#include "tcpcal/util/field_name.h"

#include "tcpcal/util/input_error.h"

namespace tcpcal {

std::string FieldAsNamed(const std::string& field) { return field; }

void RequireField(bool ok, const FieldName& name, const std::string& field,
                  const std::string& what) {
  if (!ok) throw InputError(name(field) + ": " + what);
}

void RequireField(bool ok, const FieldName& name, const std::string& field, const std::string& what,
                  double value) {
  if (!ok) throw InputError(name(field) + ": " + what + ", got " + std::to_string(value));
}

}  // namespace tcpcal
