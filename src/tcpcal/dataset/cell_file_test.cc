#include "tcpcal/dataset/cell_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/calib/synthetic_scene.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal {
namespace {

using ::testing::HasSubstr;

CellFile SampleCell() {
  const StereoRig rig = StereoRigPreset("paper-2015").value();
  SyntheticSceneOptions o;
  o.noise.sigma_px = 0.05;
  const SyntheticScene scene = SimulateTcpScene(PaperDesign(), o, &rig);
  NoiseModel noise;
  noise.sigma_px = 0.05;
  const StatusOr<TcpEstimate> e = EstimateTcpMaximumLikelihood(rig, scene.pixels, noise);
  TCPCAL_CHECK(e.ok());
  return MakeCellFile(*e, rig, "torch-1", "/data/run1", "2026-12-14T06:00:00Z");
}

void ExpectSame(const Rigid3& a, const Rigid3& b) {
  EXPECT_EQ(a.translation, b.translation);
  EXPECT_TRUE(CanonicalQuaternion(a.rotation).coeffs() == CanonicalQuaternion(b.rotation).coeffs());
}

TEST(CellFile, RoundTripIsExact) {
  const CellFile cell = SampleCell();
  const std::filesystem::path path =
      std::filesystem::path(testing::TempDir()) / "cell_file_test_cell.json";
  WriteCellFile(cell, path);
  const CellFile back = ReadCellFile(path);
  ASSERT_TRUE(back.rig.has_value());
  EXPECT_EQ(back.rig->name, "paper-2015");
  EXPECT_EQ(back.rig->left.GetParams(), cell.rig->left.GetParams());
  EXPECT_EQ(back.rig->right.GetParams(), cell.rig->right.GetParams());
  EXPECT_EQ(back.rig->left.width, cell.rig->left.width);
  ExpectSame(back.rig->right_from_left, cell.rig->right_from_left);
  ExpectSame(back.sensor_from_base, cell.sensor_from_base);
  EXPECT_EQ(back.sensor_from_base_covariance, cell.sensor_from_base_covariance);
  ExpectSame(back.tool.flange_from_tool, cell.tool.flange_from_tool);
  EXPECT_EQ(back.tool.tcp_covariance_mm2, cell.tool.tcp_covariance_mm2);
  EXPECT_EQ(back.tool.cell_tcp_covariance, cell.tool.cell_tcp_covariance);
  EXPECT_EQ(back.tool.name, "torch-1");
  EXPECT_EQ(back.tool.method, "ml");
  EXPECT_EQ(back.tool.input, "/data/run1");
  EXPECT_EQ(back.created_utc, "2026-12-14T06:00:00Z");
  EXPECT_EQ(FormatCellJson(back), FormatCellJson(cell));
  std::filesystem::remove(path);
}

// The stored estimate is the calibration's, so CheckTcp sees the full 9x9 covariance.
TEST(CellFile, EstimateKeepsTheCovarianceWithItsCrossTerms) {
  const CellFile cell = SampleCell();
  const TcpEstimate e = cell.Estimate();
  EXPECT_EQ(e.tcp_in_flange, cell.tool.flange_from_tool.translation);
  EXPECT_EQ(Matrix6d(e.covariance.topLeftCorner<6, 6>()), cell.sensor_from_base_covariance);
  const double largest_cross = e.covariance.block<6, 3>(0, kTcpIndex).cwiseAbs().maxCoeff();
  EXPECT_GT(largest_cross, 0.0);
  EXPECT_TRUE(cell.Known().covariance.has_value());
}

TEST(CellFile, PointCalibrationHasNoRig) {
  CellFile cell = SampleCell();
  cell.rig.reset();
  EXPECT_FALSE(ParseCellJson(FormatCellJson(cell), "cell.json").rig.has_value());
}

// Each malformed file names the file and the key.
TEST(CellFile, MalformedFilesNameTheKey) {
  const nlohmann::json good = nlohmann::json::parse(FormatCellJson(SampleCell()));
  struct Case {
    std::string pointer;  // JSON pointer to change
    nlohmann::json value;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"/format", "tcpcal-truth", "cell.json: key format: expected \"tcpcal-cell\""},
      {"/version", 2, "key version: this tcpcal reads version 1"},
      {"/tool/flange_from_tool/translation_mm", {1, 2}, "key tool.flange_from_tool.translation_mm"},
      {"/tool/flange_from_tool/rotation_wxyz", {1, 1, 0, 0}, "not a unit quaternion"},
      {"/tool/tcp_covariance_mm2/0/1", 5.0, "key tool.tcp_covariance_mm2: not symmetric"},
      {"/sensor_from_base_covariance/0/0", -1.0, "not positive semi-definite"},
      {"/rig/left/fx", "800", "key rig.left.fx: expected a number"},
      {"/tool/name", 3, "key tool.name: expected a string"},
  };
  for (const Case& c : cases) {
    nlohmann::json bad = good;
    bad[nlohmann::json::json_pointer(c.pointer)] = c.value;
    try {
      ParseCellJson(bad.dump(), "cell.json");
      ADD_FAILURE() << c.pointer << " accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(c.message)) << c.pointer;
    }
  }
  nlohmann::json missing = good;
  missing["tool"].erase("tcp_covariance_mm2");
  EXPECT_THROW(
      {
        try {
          ParseCellJson(missing.dump(), "cell.json");
        } catch (const InputError& e) {
          EXPECT_THAT(e.what(), HasSubstr("cell.json: key tool.tcp_covariance_mm2: missing"));
          throw;
        }
      },
      InputError);
  EXPECT_THROW(ParseCellJson("{not json", "cell.json"), InputError);
  EXPECT_THROW(ReadCellFile("/nonexistent/cell.json"), InputError);
}

}  // namespace
}  // namespace tcpcal
