// How far a pose printed with six decimals may be from the pose it was printed from, for the
// round-trip tests of controller text.
#pragma once

#include <cmath>

#include "tcpcal/controller/vendor_pose.h"
#include "tcpcal/util/units.h"

namespace tcpcal::testing {

// Six printed decimals: each number within h = 5e-7 of its unit (docs/vendor-poses.md), so a
// translation within sqrt(3) h mm (metres for UR) and a rotation within 4 h rad (ABB's
// quaternion), 3 h deg (Euler angles) or sqrt(3) h rad (UR's rotation vector).
constexpr double kPrintedHalfUnit = 5e-7;

struct PrintedPoseTolerance {
  double translation_mm;
  double rotation_rad;
};

inline PrintedPoseTolerance PrintedPoseToleranceFor(PoseConvention c) {
  constexpr double h = kPrintedHalfUnit;
  const double slack = 1.0 + 1e-6;  // the bounds are attained: room for the arithmetic's rounding
  switch (c) {
    case PoseConvention::kAbb:
      return {std::sqrt(3.0) * h * slack, 4.0 * h * slack};
    case PoseConvention::kUr:
      return {1000.0 * std::sqrt(3.0) * h * slack, std::sqrt(3.0) * h * slack + 2e-9};
    default:
      return {std::sqrt(3.0) * h * slack, 3.0 * h * kDegToRad * slack};
  }
}

}  // namespace tcpcal::testing
