#include "tcpcal/pipeline/check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tcpcal/pipeline/history_record.h"
#include "tcpcal/pipeline/pipeline_test_scenes.h"

namespace tcpcal {
namespace {

using testing::CalibratedCell;
using testing::PixelNoise;
using testing::Scene;

ToolCheckOptions Options() {
  ToolCheckOptions o;
  o.noise = PixelNoise();
  return o;
}

TEST(CheckTool, PassesTheUnchangedToolAndFailsTheBumpedOne) {
  const CellFile cell = CalibratedCell();
  CheckMeasurements same;
  same.pixels = Scene(0, 3, 31).pixels;
  const StatusOr<ToolCheck> pass = CheckTool(same, cell, Options());
  ASSERT_TRUE(pass.ok()) << pass.status().ToString();
  EXPECT_TRUE(pass->passed) << pass->verdict;
  EXPECT_EQ(pass->poses.size(), 3u);
  EXPECT_FALSE(pass->axis.has_value());  // the cell stores the TCP only
  EXPECT_TRUE(pass->notes.empty());
  CellFile with_axis = cell;  // a cell with an orientation, checked with one target: a note
  with_axis.tool.frame = "full";
  const StatusOr<ToolCheck> one_target = CheckTool(same, with_axis, Options());
  ASSERT_TRUE(one_target.ok());
  EXPECT_FALSE(one_target->axis.has_value());
  EXPECT_THAT(one_target->notes, ::testing::Contains(::testing::HasSubstr("have one target")));
  // One test only: the whole significance.
  EXPECT_EQ(pass->significance_per_test, Options().significance);

  const Eigen::Vector3d bumped =
      SyntheticSceneOptions{}.gt_tcp_in_flange + Eigen::Vector3d(0.5, 0, 0);
  CheckMeasurements knocked;
  knocked.pixels = Scene(0, 3, 32, bumped).pixels;
  knocked.unmeasured_poses = {"o04"};
  const StatusOr<ToolCheck> fail = CheckTool(knocked, cell, Options());
  ASSERT_TRUE(fail.ok()) << fail.status().ToString();
  EXPECT_FALSE(fail->passed);
  EXPECT_NEAR(fail->tcp.deviation_mm.x(), 0.5, 0.1);
  EXPECT_LT((fail->corrected_flange_from_tool.translation - bumped).norm(), 0.1);
  EXPECT_EQ(fail->notes.back(), "pose o04 has no measurement");
  EXPECT_EQ(CheckHistoryRecord(*fail, cell, {"dir", "", {}}, "T").status, "fail");
}

TEST(CheckTool, AGrossErrorInOneOfThreePosesIsNamedAndLeftOutOfTheVerdict) {
  const CellFile cell = CalibratedCell();
  CheckMeasurements typo;
  typo.pixels = Scene(0, 3, 31).pixels;
  typo.pixels[1].base_from_flange.translation.x() += 200.0;  // 1252.5 for 1052.5
  const StatusOr<ToolCheck> c = CheckTool(typo, cell, Options());
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_TRUE(c->passed) << c->verdict;
  EXPECT_THAT(c->excluded_poses, ::testing::ElementsAre(typo.pixels[1].id));
  EXPECT_EQ(c->poses.size(), 2u);
  EXPECT_THAT(c->notes, ::testing::Contains(::testing::HasSubstr("as a gross outlier")));

  // A bumped tool moves every pose alike: nothing is excluded and the check fails.
  CheckMeasurements knocked;
  knocked.pixels =
      Scene(0, 3, 32, SyntheticSceneOptions{}.gt_tcp_in_flange + Eigen::Vector3d(0, 0, 5.0)).pixels;
  const StatusOr<ToolCheck> fail = CheckTool(knocked, cell, Options());
  ASSERT_TRUE(fail.ok()) << fail.status().ToString();
  EXPECT_FALSE(fail->passed);
  EXPECT_TRUE(fail->excluded_poses.empty());
}

TEST(CheckTool, NoUsablePoseIsNotFoundWithTheNotes) {
  CheckMeasurements none;
  none.notes = {"skipped o01: no target"};
  const StatusOr<ToolCheck> c = CheckTool(none, CalibratedCell(), Options());
  EXPECT_EQ(c.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(c.status().message(), "no pose gives a check; skipped o01: no target");
}

TEST(CheckTool, TheAxisTestHalvesTheSignificance) {
  EXPECT_EQ(SignificancePerTest(0.01, false), 0.01);
  EXPECT_EQ(SignificancePerTest(0.01, true), 0.005);
}

}  // namespace
}  // namespace tcpcal
