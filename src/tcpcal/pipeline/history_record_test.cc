#include "tcpcal/pipeline/history_record.h"

#include <gtest/gtest.h>

#include "tcpcal/pipeline/pipeline_test_scenes.h"
#include "tcpcal/pipeline/recalibration.h"

namespace tcpcal {
namespace {

using testing::CalibratedCell;
using testing::PaperRig;
using testing::PixelNoise;
using testing::Scene;

TEST(HistoryRecord, FullCalibrationReRecalibrationAndRefusal) {
  const CellFile cell = CalibratedCell();
  HistoryInput input;
  input.source = "measurements.csv";
  input.files = {"no-such-file.csv"};
  const StatusOr<TcpEstimate> full = cell.Estimate();
  const std::optional<HistoryRecord> a = CalibrationHistoryRecord(
      full, nullptr, nullptr, "gripper", CalibrationOutcome::kGateFailed, input, "T");
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->command, "calibrate");
  EXPECT_EQ(a->method, "ml");
  EXPECT_EQ(a->status, "failed");
  EXPECT_FALSE(a->deviation_mm.has_value());
  EXPECT_TRUE(std::filesystem::path(a->input).is_absolute());
  EXPECT_EQ(a->input_digest, InputDigest({}));  // missing files are skipped
  EXPECT_EQ(a->time_utc, "T");

  const Eigen::Vector3d bumped(0.8, -0.25, 164.9);
  const SyntheticScene scene = Scene(0, 4, 12, bumped);
  const Recalibration r = RecalibrateSamples(PaperRig(), scene.pixels, cell, PixelNoise());
  const std::optional<HistoryRecord> b = CalibrationHistoryRecord(
      r.estimate, &r.fit_without_rejection, &cell, "gripper", CalibrationOutcome::kOk, input, "T");
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->command, "recalibrate");
  EXPECT_EQ(b->method, "recalibration");
  EXPECT_EQ(b->status, "ok");
  ASSERT_TRUE(b->deviation_mm.has_value());
  EXPECT_LT(
      (*b->deviation_mm - (r.estimate->tcp_in_flange - cell.tool.flange_from_tool.translation))
          .norm(),
      1e-12);

  // A refused re-calibration records the fit without rejection that showed the moved cell.
  const StatusOr<TcpEstimate> rejected_all = Status(StatusCode::kDegenerate, "no poses left");
  const std::optional<HistoryRecord> c =
      CalibrationHistoryRecord(rejected_all, &r.fit_without_rejection, &cell, "gripper",
                               CalibrationOutcome::kRefused, input, "T");
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->status, "refused");
  EXPECT_EQ(c->tcp_mm, r.fit_without_rejection->tcp_in_flange);
  // Nothing to record without an estimate.
  EXPECT_FALSE(CalibrationHistoryRecord(rejected_all, nullptr, nullptr, "gripper",
                                        CalibrationOutcome::kOk, input, "T")
                   .has_value());
}

}  // namespace
}  // namespace tcpcal
