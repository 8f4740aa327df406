#include "number_list.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "tcpcal/util/input_error.h"

namespace tcpcal::cli {

std::vector<double> ParseNumbers(const std::string& flag, const std::string& text, int count,
                                 const std::string& example) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string part;
  auto fail = [&] { throw InputError(flag + ": expected " + example + ", got '" + text + "'"); };
  while (std::getline(ss, part, ',')) {
    size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(part, &used);
    } catch (const std::exception&) {
      fail();
    }
    if (part.find_first_not_of(" \t", used) != std::string::npos || !std::isfinite(v)) fail();
    values.push_back(v);
  }
  if (static_cast<int>(values.size()) != count) fail();
  return values;
}

}  // namespace tcpcal::cli
