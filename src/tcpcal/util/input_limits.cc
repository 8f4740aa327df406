#include "tcpcal/util/input_limits.h"

#include <cmath>
#include <cstdio>

#include "tcpcal/util/input_error.h"

namespace tcpcal {

void RequireMagnitudeAtMost(double value, double limit, const std::string& unit,
                            const std::string& where, const std::string& field,
                            const std::string& why) {
  if (std::abs(value) <= limit) return;
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer), "%g %s is beyond +-%g %s", value, unit.c_str(), limit,
                unit.c_str());
  ThrowInputError(where, 0, field, std::string(buffer) + ": " + why);
}

void RequirePosition_mm(double value_mm, const std::string& where, const std::string& field) {
  RequireMagnitudeAtMost(value_mm, kMaxInputPosition_mm, "mm", where, field,
                         "no robot cell is larger than 100 m (a unit slip or a corrupt number?)");
}

void RequireAngle_deg(double value_deg, const std::string& where, const std::string& field) {
  RequireMagnitudeAtMost(value_deg, kMaxInputAngle_deg, "deg", where, field,
                         "more than ten turns is no controller's angle (radians as degrees, or "
                         "a corrupt number?)");
}

}  // namespace tcpcal
