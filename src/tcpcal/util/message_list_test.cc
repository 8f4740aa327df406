#include "tcpcal/util/message_list.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace tcpcal {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(FormatIdRanges, RunsOfNumberedIdsBecomeRanges) {
  EXPECT_EQ(FormatIdRanges({"o01", "o02", "o03", "o05", "t01", "t02"}, 10),
            "o01-o03, o05, t01-t02");
  EXPECT_EQ(FormatIdRanges({"9", "10", "11", "20"}, 10), "9-11, 20");
  EXPECT_EQ(FormatIdRanges({"o09", "o10"}, 10), "o09-o10");
  EXPECT_EQ(FormatIdRanges({"a", "b", "c"}, 2), "a, b, ... (1 more)");
  EXPECT_EQ(FormatIdRanges({}, 3), "");
}

TEST(CompactPoseMessages, AShortListIsKeptAsItIs) {
  const std::vector<std::string> few = {"skipped o01: no target", "skipped o02: no target",
                                        "skipped o03: no target"};
  EXPECT_EQ(CompactPoseMessages(few, 12), few);
}

TEST(CompactPoseMessages, TwentySkippedPosesAreAFewLines) {
  std::vector<std::string> messages = {"no marker given: assuming a 6 mm disk"};
  for (int i = 1; i <= 14; ++i) {
    messages.push_back("skipped o" + std::string(i < 10 ? "0" : "") + std::to_string(i) +
                       ": left/" + std::to_string(i) + ".png: no target accepted: candidate at (" +
                       std::to_string(100 + i) + ".5, 40.25) touches the image border");
  }
  for (int i = 1; i <= 6; ++i) {
    messages.push_back("rejected pose t0" + std::to_string(i) + " as a gross outlier: its TCP is " +
                       std::to_string(20 * i) + " mm from where the other 9 poses agree it is");
  }
  messages.push_back("skipped t07: right/t07.png: 2 targets where one was expected");
  const std::vector<std::string> out = CompactPoseMessages(messages, 12);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0], messages[0]);
  EXPECT_THAT(out[1],
              HasSubstr("skipped 14 poses (o01-o14), e.g. o01: left/1.png: no target accepted"));
  EXPECT_THAT(
      out[2],
      HasSubstr("rejected 6 poses (t01-t06), e.g. t01 as a gross outlier: its TCP is 20 mm"));
  EXPECT_EQ(out[3], messages.back());
}

TEST(CompactPoseMessages, ReasonsThatAllDifferAreGroupedByKindWhenStillTooMany) {
  std::vector<std::string> messages;
  for (int i = 0; i < 20; ++i)
    messages.push_back("skipped p" + std::to_string(i) + ": reason " + std::string(1, 'a' + i));
  const std::vector<std::string> out = CompactPoseMessages(messages, 12);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_THAT(out[0],
              HasSubstr("skipped 20 poses (p0-p19) for several reasons, e.g. p0: reason a"));
}

TEST(CompactPoseMessages, OtherMessagesAreNeverMerged) {
  std::vector<std::string> messages;
  for (int i = 0; i < 15; ++i) messages.push_back("warning number " + std::to_string(i));
  EXPECT_EQ(CompactPoseMessages(messages, 12), messages);
}

}  // namespace
}  // namespace tcpcal
