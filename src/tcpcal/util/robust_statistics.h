// Order statistics of a sample, the robust counterparts of the Gaussian statistics
// (util/gaussian_statistics.h): location and scale estimates that a few gross errors cannot move.
#pragma once

#include <vector>

namespace tcpcal {

// The sample median: the middle value, or the mean of the two middle values of an even-sized
// sample. `values` must not be empty (CHECKed); taken by value because it is partially sorted
// (std::nth_element, linear time).
double Median(std::vector<double> values);

}  // namespace tcpcal
