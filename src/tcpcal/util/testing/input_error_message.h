// Tests of bad input: the message of the InputError a call throws.
#pragma once

#include <functional>
#include <string>

#include "tcpcal/util/input_error.h"

namespace tcpcal::testing {

// What `f` throws as an InputError, or "" when it throws none.
inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace tcpcal::testing
