// Small helpers every subcommand's printing and flag checks share: fixed-decimal numbers and
// vectors as the CLI prints them, and the checks of a flag's value ("must be a positive number").
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <string>

#include "tcpcal/util/input_error.h"
#include "tcpcal/util/number_format.h"

namespace tcpcal::cli {

// "[x, y, z]" with `decimals` each.
inline std::string Vec(const Eigen::Vector3d& v, int decimals) {
  return "[" + FormatFixed(v.x(), decimals) + ", " + FormatFixed(v.y(), decimals) + ", " +
         FormatFixed(v.z(), decimals) + "]";
}

// Throws InputError "FLAG: must be a positive (non-negative) number, got X".
inline void CheckPositive(const std::string& flag, double value, bool allow_zero) {
  if (!std::isfinite(value) || value < 0.0 || (!allow_zero && value == 0.0))
    throw InputError(flag + ": must be a " + (allow_zero ? "non-negative" : "positive") +
                     " number, got " + std::to_string(value));
}

// Throws InputError "FLAG: WHAT" unless `ok`.
inline void Require(bool ok, const std::string& flag, const std::string& what) {
  if (!ok) throw InputError(flag + ": " + what);
}

// Throws InputError "FLAG: WHAT, got VALUE" unless `ok`.
inline void Require(bool ok, const std::string& flag, const std::string& what, double value) {
  if (!ok) throw InputError(flag + ": " + what + ", got " + std::to_string(value));
}

}  // namespace tcpcal::cli
