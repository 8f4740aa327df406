// A field of a user's settings in a message, named as the caller calls it: the library checks a
// setting once and words the message with the caller's name for the field, the CLI's flag
// ("--tilt-deg") or Python's argument ("tilt_deg"). The library itself never names a flag.
#pragma once

#include <functional>
#include <string>

namespace tcpcal {

// Given a field's name ("tilt_deg"; two fields as "translations/orientations"), the caller's word
// for it.
using FieldName = std::function<std::string(const std::string& field)>;

// The field's own name (Python's keyword arguments are named so).
std::string FieldAsNamed(const std::string& field);

// Throws InputError "NAME: WHAT" unless `ok`, NAME = name(field).
void RequireField(bool ok, const FieldName& name, const std::string& field,
                  const std::string& what);
// Throws InputError "NAME: WHAT, got VALUE" (VALUE as std::to_string prints it) unless `ok`.
void RequireField(bool ok, const FieldName& name, const std::string& field, const std::string& what,
                  double value);

}  // namespace tcpcal
