#include "tcpcal/util/robust_statistics.h"

#include <algorithm>

#include "tcpcal/util/check.h"

namespace tcpcal {

double Median(std::vector<double> values) {
  TCPCAL_CHECK(!values.empty());
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  // nth_element leaves the lower half in front of `mid`: the lower middle value is its maximum.
  return 0.5 * (upper + *std::max_element(values.begin(), values.begin() + mid));
}

}  // namespace tcpcal
