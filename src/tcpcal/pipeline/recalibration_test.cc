#include "tcpcal/pipeline/recalibration.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tcpcal/pipeline/pipeline_test_scenes.h"

namespace tcpcal {
namespace {

using testing::CalibratedCell;
using testing::PaperRig;
using testing::PixelNoise;
using testing::Scene;

TEST(CellMovement, AnUnmovedCellPassesAndAMovedSensorIsRefused) {
  const CellFile cell = CalibratedCell();
  const SyntheticScene scene = Scene(0, 4, 21);
  const Recalibration same = RecalibrateSamples(PaperRig(), scene.pixels, cell, PixelNoise());
  ASSERT_TRUE(same.estimate.ok()) << same.estimate.status().ToString();
  EXPECT_EQ(same.movement.verdict, CellVerdict::kUnchanged);
  EXPECT_FALSE(CellHasMoved(same.movement));
  EXPECT_EQ(same.movement.poses, 4);
  EXPECT_EQ(same.movement.dof, 4 * 4 - 3);
  EXPECT_LT(same.movement.chi2_per_dof, 3.0);
  EXPECT_EQ(same.movement.threshold, kMovedCellChi2PerDof);
  EXPECT_EQ(same.points.size(), scene.pixels.size());
  EXPECT_LT((same.estimate->tcp_in_flange - scene.gt_tcp_in_flange).norm(), 0.1);

  // The sensor moved 1 mm along the tool axis relative to the base since the cell was made.
  CellFile moved = cell;
  moved.sensor_from_base.translation += Eigen::Vector3d(0.0, 0.0, 1.0);
  const Recalibration r = RecalibrateSamples(PaperRig(), scene.pixels, moved, PixelNoise());
  EXPECT_EQ(r.movement.verdict, CellVerdict::kMoved);
  EXPECT_TRUE(CellHasMoved(r.movement));
  EXPECT_GT(r.movement.chi2_per_dof, kMovedCellChi2PerDof);
}

TEST(CellMovement, TheThresholdDecidesAndAFailedFitIsAMovedCell) {
  TcpEstimate e;
  e.residual_unit = "mm";
  e.residuals.resize(3);
  for (PoseResidual& r : e.residuals) r.chi2 = 20.0;  // 60 over 3 x 3 - 3 = 6 dof: 10
  const CellMovement m = AssessCellMovement(e);
  EXPECT_EQ(m.dof, 6);
  EXPECT_DOUBLE_EQ(m.chi2_per_dof, kMovedCellChi2PerDof);
  EXPECT_EQ(m.verdict, CellVerdict::kUnchanged);  // at the limit: accepted
  EXPECT_EQ(AssessCellMovement(e, 9.99).verdict, CellVerdict::kMoved);
  e.residuals.resize(1);  // 3 residuals, 3 unknowns: no test
  EXPECT_EQ(AssessCellMovement(e).verdict, CellVerdict::kUntestable);
  EXPECT_FALSE(CellHasMoved(AssessCellMovement(e)));
  const CellMovement none = AssessCellMovement(Status(StatusCode::kDegenerate, "no TCP"));
  EXPECT_EQ(none.verdict, CellVerdict::kNoFit);
  EXPECT_EQ(none.fit_status.message(), "no TCP");
  EXPECT_TRUE(CellHasMoved(none));
}

TEST(CellMovement, PointsToo) {
  const CellFile cell = CalibratedCell();
  const SyntheticScene scene = Scene(0, 4, 22);
  const Recalibration r = RecalibrateSamples(scene.points, cell, PixelNoise());
  ASSERT_TRUE(r.estimate.ok()) << r.estimate.status().ToString();
  EXPECT_EQ(r.movement.dof, 3 * 4 - 3);
  EXPECT_EQ(r.points.size(), scene.points.size());
}

TEST(RigChangeNote, OnlyForADifferentRig) {
  const CellFile cell = CalibratedCell();
  EXPECT_FALSE(RigChangeNote(PaperRig(), cell).has_value());
  StereoRig other = PaperRig();
  other.right_from_left.translation.x() += 0.5;
  const std::optional<std::string> note = RigChangeNote(other, cell);
  ASSERT_TRUE(note.has_value());
  EXPECT_THAT(*note, ::testing::HasSubstr("differs from the one stored in the cell file"));
  CellFile no_rig = cell;
  no_rig.rig.reset();
  EXPECT_FALSE(RigChangeNote(other, no_rig).has_value());
}

}  // namespace
}  // namespace tcpcal
