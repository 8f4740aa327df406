#include "tcpcal/dataset/dataset_manifest.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "tcpcal/util/input_error.h"

namespace tcpcal {
namespace {

using ::testing::HasSubstr;

std::string ErrorOf(const std::string& text) {
  try {
    ParseDatasetManifest(text, "dataset.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string WithTarget(const std::string& diameter, const std::string& x) {
  return R"({"version": 1, "targets": [{"id": "tcp", "type": "sphere", "diameter_mm": )" +
         diameter + R"(, "position_in_tool_mm": [)" + x + ", 0, 100]}]}";
}

TEST(DatasetManifest, VersionsOldAndNew) {
  // A manifest without a version key is version 1, read as ever.
  EXPECT_EQ(ParseDatasetManifest(R"({"pose_format": "kuka"})", "d.json").pose_format, "kuka");
  EXPECT_EQ(ErrorOf(R"({"version": 99})"),
            "dataset.json: format version 99 is newer than this build of tcpcal reads (versions "
            "1 to 1): a newer tcpcal wrote it; use that version");
  EXPECT_THAT(ErrorOf(R"({"version": 0})"), HasSubstr("key version: expected a whole number"));
  EXPECT_THAT(ErrorOf(R"({"version": 99999999999999999999})"), HasSubstr("version"));
  EXPECT_THAT(ErrorOf(R"({"version": "1"})"), HasSubstr("key version: expected a whole number"));
}

TEST(DatasetManifest, TargetNumbersAreBounded) {
  EXPECT_EQ(ErrorOf(WithTarget("6", "0")), "");
  EXPECT_THAT(ErrorOf(WithTarget("-6", "0")),
              HasSubstr("dataset.json: key targets[0].diameter_mm: must be positive, got -6"));
  EXPECT_THAT(ErrorOf(WithTarget("1e308", "0")),
              HasSubstr("key targets[0].diameter_mm: 1e+308 mm is beyond +-1000 mm"));
  EXPECT_THAT(ErrorOf(WithTarget("1e-320", "0")),
              HasSubstr("key targets[0].diameter_mm: 0.000000 mm is below 0.100000 mm"));
  EXPECT_THAT(ErrorOf(WithTarget("6", "1e308")),
              HasSubstr("key targets[0].position_in_tool_mm: 1e+308 mm is beyond +-100000 mm"));
  EXPECT_THAT(ErrorOf(WithTarget("6", "-1e308")), HasSubstr("-1e+308 mm is beyond"));
  EXPECT_THAT(ErrorOf(WithTarget("\"6\"", "0")), HasSubstr("dataset.json: "));
  EXPECT_THAT(ErrorOf("[1, 2]"), HasSubstr("expected a JSON object"));
  EXPECT_THAT(ErrorOf("{"), HasSubstr("not valid JSON"));
}

// nlohmann throws a number beyond a double as out_of_range, not parse_error: it must still be
// an InputError, with the line (found by fuzz_dataset_manifest).
TEST(DatasetManifest, NumberBeyondADoubleIsAnInputErrorWithItsLine) {
  EXPECT_EQ(ErrorOf("{\"version\": 1,\n \"targets\": 1e400}"),
            "dataset.json:2: the number 1e400 is beyond the range of a double");
  EXPECT_EQ(ErrorOf("222222222222222222222e2222pos'f2(,"),
            "dataset.json:1: the number 222222222222222222222e2222 is beyond the range of a "
            "double");
}

}  // namespace
}  // namespace tcpcal
