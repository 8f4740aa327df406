// Small helpers every subcommand's printing and flag checks share: fixed-decimal numbers and
// vectors as the CLI prints them, and the "must be a positive number" check of a flag.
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

}  // namespace tcpcal::cli
