#include "tcpcal/util/robust_statistics.h"

#include <gtest/gtest.h>

#include <random>

namespace tcpcal {
namespace {

TEST(MedianTest, OddSampleIsTheMiddleValue) {
  EXPECT_EQ(Median({5.0}), 5.0);
  EXPECT_EQ(Median({3.0, -1.0, 7.0}), 3.0);
  EXPECT_EQ(Median({9.0, 1.0, 4.0, 1e9, -2.0}), 4.0);
}

TEST(MedianTest, EvenSampleIsTheMeanOfTheTwoMiddleValues) {
  EXPECT_EQ(Median({1.0, 2.0}), 1.5);
  EXPECT_EQ(Median({10.0, 0.0, 4.0, 2.0}), 3.0);
  EXPECT_EQ(Median({2.0, 2.0, 2.0, 8.0}), 2.0);
}

TEST(MedianTest, AgreesWithAFullSortOnRandomSamples) {
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int n = 1; n <= 40; ++n) {
    std::vector<double> v(n);
    for (double& x : v) x = gauss(rng);
    std::vector<double> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    const double expected = n % 2 == 1 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    EXPECT_EQ(Median(v), expected) << "n=" << n;
  }
}

TEST(MedianTest, IgnoresAMinorityOfGrossErrors) {
  EXPECT_EQ(Median({1.0, 1.1, 0.9, 1e12, -1e12, 1.0, 1.05}), 1.0);
}

}  // namespace
}  // namespace tcpcal
