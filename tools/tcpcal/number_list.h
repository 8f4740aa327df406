// A flag's comma-separated list of numbers ("640,512" for --expected-px).
#pragma once

#include <string>
#include <vector>

namespace tcpcal::cli {

// Exactly `count` finite numbers separated by commas; throws InputError naming the flag and
// the expected form (`example`, e.g. "U,V") otherwise.
std::vector<double> ParseNumbers(const std::string& flag, const std::string& text, int count,
                                 const std::string& example);

}  // namespace tcpcal::cli
