#include "tcpcal/util/status.h"

#include <gtest/gtest.h>

#include "tcpcal/util/input_error.h"

namespace tcpcal {
namespace {

StatusOr<int> Half(int x) {
  if (x % 2 != 0) return InvalidArgument("odd: " + std::to_string(x));
  return x / 2;
}

TEST(StatusTest, OkAndError) {
  EXPECT_TRUE(Status::Ok().ok());
  const Status s = Degenerate("translations are collinear");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kDegenerate);
  EXPECT_EQ(s.ToString(), "degenerate: translations are collinear");
}

TEST(StatusTest, StatusOrCarriesValueOrStatus) {
  auto good = Half(4);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 2);
  auto bad = Half(3);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.status().message(), "odd: 3");
}

TEST(StatusDeathTest, ValueOfFailedStatusOrAborts) {
  auto bad = Half(3);
  EXPECT_DEATH((void)bad.value(), "value\\(\\) of a failed StatusOr");
}

TEST(InputErrorTest, NamesFileLineAndField) {
  EXPECT_EQ(InputLocation("poses.csv", 7, "q1"), "poses.csv:7: field q1");
  EXPECT_EQ(InputLocation("rig.yaml", 0, "M1"), "rig.yaml: field M1");
  try {
    ThrowInputError("poses.csv", 3, "x_mm", "not a number 'abc'");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "poses.csv:3: field x_mm: not a number 'abc'");
  }
}

}  // namespace
}  // namespace tcpcal
