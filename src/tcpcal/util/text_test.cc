#include "tcpcal/util/text.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace tcpcal {
namespace {

using ::testing::ElementsAre;

TEST(TextTest, ToLowerChangesAsciiLettersOnly) {
  EXPECT_EQ(ToLower("X_mm, Q1 \xC3\x84"), "x_mm, q1 \xC3\x84");
  EXPECT_EQ(ToLower(""), "");
}

TEST(TextTest, TrimRemovesWhiteSpaceAtBothEnds) {
  EXPECT_EQ(Trim("  a b \t\r\n"), "a b");
  EXPECT_EQ(Trim(" \t "), "");
  EXPECT_EQ(Trim("x"), "x");
}

TEST(TextTest, SplitCellsKeepsEmptyCellsAndTrimsEach) {
  EXPECT_THAT(SplitCells("a, b,,c"), ElementsAre("a", "b", "", "c"));
  EXPECT_THAT(SplitCells(""), ElementsAre(""));
  EXPECT_THAT(SplitCells("a,"), ElementsAre("a", ""));
  EXPECT_THAT(SplitCells(" 1 ; 2 ", ';'), ElementsAre("1", "2"));
}

TEST(TextTest, SplitLinesDropsTerminators) {
  EXPECT_THAT(SplitLines("a\r\nb\nc"), ElementsAre("a", "b", "c"));
  EXPECT_THAT(SplitLines("a\n"), ElementsAre("a", ""));
  EXPECT_THAT(SplitLines(""), ElementsAre(""));
}

}  // namespace
}  // namespace tcpcal
