// Angle units. Inside tcpcal angles are radians (docs/conventions.md); degrees appear only where
// a person or a controller reads or writes them, converted with these two constants.
#pragma once

#include <numbers>

namespace tcpcal {

inline constexpr double kDegToRad = std::numbers::pi / 180.0;
inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;

}  // namespace tcpcal
