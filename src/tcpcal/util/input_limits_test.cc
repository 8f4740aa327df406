#include "tcpcal/util/input_limits.h"

#include <gtest/gtest.h>

#include <limits>

#include "tcpcal/util/input_error.h"

namespace tcpcal {
namespace {

std::string MessageOf(double value) {
  try {
    RequirePosition_mm(value, "poses.csv:7", "x_mm");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(InputLimitsTest, PositionWithinTheLimitPasses) {
  EXPECT_EQ(MessageOf(0.0), "");
  EXPECT_EQ(MessageOf(1e-320), "");  // a denormal is a tiny number, not an error
  EXPECT_EQ(MessageOf(-kMaxInputPosition_mm), "");
  EXPECT_EQ(MessageOf(kMaxInputPosition_mm), "");
}

TEST(InputLimitsTest, HugeOrNanPositionNamesFileLineFieldAndLimit) {
  EXPECT_EQ(MessageOf(1e308),
            "poses.csv:7: field x_mm: 1e+308 mm is beyond +-100000 mm: no robot cell is larger "
            "than 100 m (a unit slip or a corrupt number?)");
  EXPECT_NE(MessageOf(-1e308).find("-1e+308 mm is beyond"), std::string::npos);
  EXPECT_NE(MessageOf(std::numeric_limits<double>::quiet_NaN()).find("nan mm"), std::string::npos);
  EXPECT_NE(MessageOf(std::numeric_limits<double>::infinity()).find("inf mm"), std::string::npos);
}

TEST(InputLimitsTest, AngleBeyondTenTurnsIsRefused) {
  EXPECT_NO_THROW(RequireAngle_deg(-180.0, "f", "a_deg"));
  EXPECT_THROW(RequireAngle_deg(1e6, "f", "a_deg"), InputError);
}

}  // namespace
}  // namespace tcpcal
