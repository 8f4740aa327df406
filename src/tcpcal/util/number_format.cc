#include "tcpcal/util/number_format.h"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include "tcpcal/util/check.h"

namespace tcpcal {

std::string FormatFixedAsPrintf(double value, int decimals) {
  TCPCAL_CHECK_MSG(decimals >= 0 && decimals <= 17, "decimals=" << decimals);
  // 1e308 with 17 decimals needs 309 + 1 + 17 characters and the sign.
  char buffer[400];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

std::string FormatFixed(double value, int decimals) {
  if (!std::isfinite(value)) return "n/a";
  std::string text = FormatFixedAsPrintf(value, decimals);
  if (text[0] == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

std::string FormatSignificant(double value, int significant) {
  TCPCAL_CHECK_MSG(significant >= 1 && significant <= 17, "significant=" << significant);
  std::ostringstream os;
  os << std::setprecision(significant) << value;
  return os.str();
}

}  // namespace tcpcal
