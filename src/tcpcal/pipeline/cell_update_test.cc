#include "tcpcal/pipeline/cell_update.h"

#include <gtest/gtest.h>

#include "tcpcal/pipeline/pipeline_test_scenes.h"

namespace tcpcal {
namespace {

using testing::CalibratedCell;
using testing::PaperRig;
using testing::PixelNoise;
using testing::Scene;

TEST(CellUpdate, AFullCalibrationWritesANewCell) {
  const SyntheticScene scene = Scene(6, 6, 3);
  TcpCalibrationOptions options;
  options.noise = PixelNoise();
  const StatusOr<TcpEstimate> e = CalibrateTcp(PaperRig(), scene.pixels, options);
  ASSERT_TRUE(e.ok());
  CellUpdateInputs in;
  in.estimate = &e;
  in.rig = PaperRig();
  in.tool_name = "gripper";
  in.input = "dir";
  in.utc = "2026-02-03T04:05:06Z";
  const StatusOr<CellUpdate> u = UpdateCell(std::nullopt, in);
  ASSERT_TRUE(u.ok()) << u.status().ToString();
  EXPECT_TRUE(u->created);
  EXPECT_EQ(u->cell.tool.name, "gripper");
  EXPECT_EQ(u->cell.tool.frame, "position");
  EXPECT_EQ(u->cell.created_utc, "2026-02-03T04:05:06Z");
  EXPECT_TRUE(u->cell.rig.has_value());
  EXPECT_EQ((u->cell.tool.flange_from_tool.translation - e->tcp_in_flange).norm(), 0.0);

  in.gate_passed = false;  // a failed quality gate writes nothing
  EXPECT_EQ(UpdateCell(std::nullopt, in).status().code(), StatusCode::kFailedCheck);
  const StatusOr<TcpEstimate> failed = Status(StatusCode::kDegenerate, "too few poses");
  in.gate_passed = true;
  in.estimate = &failed;
  EXPECT_EQ(UpdateCell(std::nullopt, in).status().code(), StatusCode::kFailedCheck);
}

TEST(CellUpdate, ARecalibrationReplacesTheToolAndDropsAStaleOrientation) {
  CellFile cell = CalibratedCell();
  cell.tool.frame = "full";  // as if a multi-target calibration had stored an orientation
  cell.tool.flange_from_tool.rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  const Eigen::Vector3d bumped(0.8, -0.25, 164.9);
  const SyntheticScene scene = Scene(0, 4, 11, bumped);
  const Recalibration r = RecalibrateSamples(PaperRig(), scene.pixels, cell, PixelNoise());
  ASSERT_TRUE(r.estimate.ok());
  CellUpdateInputs in;
  in.estimate = &r.estimate;
  in.movement = r.movement;
  in.recalibration_points = r.points;
  in.noise = PixelNoise();
  in.tool_name = "gripper";
  in.input = "check-dir";
  in.utc = "2026-03-01T00:00:00Z";
  const StatusOr<CellUpdate> u = UpdateCell(cell, in);
  ASSERT_TRUE(u.ok()) << u.status().ToString();
  EXPECT_FALSE(u->created);
  EXPECT_TRUE(u->orientation_dropped);
  const CellTool& t = u->cell.tool;
  EXPECT_EQ(t.frame, "position");
  EXPECT_TRUE(t.flange_from_tool.rotation.isApprox(Eigen::Quaterniond::Identity()));
  EXPECT_LT((t.flange_from_tool.translation - bumped).norm(), 0.1);
  EXPECT_EQ(t.method, "recalibration");
  EXPECT_EQ(t.calibrated_utc, "2026-03-01T00:00:00Z");
  EXPECT_EQ(t.input, "check-dir");
  EXPECT_GT(t.cell_tcp_covariance.norm(), 0.0);  // the cell's uncertainty, counted once
  // The cell itself is kept.
  EXPECT_EQ(u->cell.created_utc, cell.created_utc);
  EXPECT_EQ((u->cell.sensor_from_base.translation - cell.sensor_from_base.translation).norm(), 0.0);

  in.movement->verdict = CellVerdict::kMoved;  // a moved cell keeps the file as it was
  EXPECT_EQ(UpdateCell(cell, in).status().code(), StatusCode::kFailedCheck);
}

}  // namespace
}  // namespace tcpcal
