#include "tcpcal/util/number_format.h"

#include <gtest/gtest.h>

#include <limits>

namespace tcpcal {
namespace {

TEST(FormatFixed, RoundsToTheGivenDecimals) {
  EXPECT_EQ(FormatFixed(1.23456, 3), "1.235");
  EXPECT_EQ(FormatFixed(-1.23456, 2), "-1.23");
  EXPECT_EQ(FormatFixed(2.0, 0), "2");
  EXPECT_EQ(FormatFixed(0.1, 12), "0.100000000000");
}

TEST(FormatFixed, AZeroHasNoSign) {
  EXPECT_EQ(FormatFixed(-0.0, 3), "0.000");
  EXPECT_EQ(FormatFixed(-0.0004, 3), "0.000");
  EXPECT_EQ(FormatFixed(-0.0005001, 3), "-0.001");
  EXPECT_EQ(FormatFixed(-4e-13, 12), "0.000000000000");
}

TEST(FormatFixed, NonFiniteIsNotANumber) {
  EXPECT_EQ(FormatFixed(std::numeric_limits<double>::quiet_NaN(), 3), "n/a");
  EXPECT_EQ(FormatFixed(std::numeric_limits<double>::infinity(), 3), "n/a");
  EXPECT_EQ(FormatFixed(-std::numeric_limits<double>::infinity(), 3), "n/a");
}

TEST(FormatFixed, AsPrintfKeepsTheSignOfZero) {
  EXPECT_EQ(FormatFixedAsPrintf(-0.0, 6), "-0.000000");
  EXPECT_EQ(FormatFixedAsPrintf(-1e-9, 3), "-0.000");
  EXPECT_EQ(FormatFixedAsPrintf(2.5, 1), "2.5");
  EXPECT_EQ(FormatFixedAsPrintf(std::numeric_limits<double>::infinity(), 2), "inf");
}

TEST(FormatFixed, TheLargestDoubleFits) {
  const std::string text = FormatFixed(-std::numeric_limits<double>::max(), 17);
  EXPECT_EQ(text.size(), 1u + 309u + 1u + 17u);
  EXPECT_EQ(text.substr(0, 4), "-179");
}

TEST(FormatSignificantTest, WritesTheShortestOfFixedAndScientific) {
  EXPECT_EQ(FormatSignificant(0.0123456), "0.0123");
  EXPECT_EQ(FormatSignificant(12345.6), "1.23e+04");
  EXPECT_EQ(FormatSignificant(2.5), "2.5");
  EXPECT_EQ(FormatSignificant(-7.0), "-7");
  EXPECT_EQ(FormatSignificant(1.0 / 3.0, 6), "0.333333");
  EXPECT_EQ(FormatSignificant(std::numeric_limits<double>::infinity()), "inf");
}

}  // namespace
}  // namespace tcpcal
