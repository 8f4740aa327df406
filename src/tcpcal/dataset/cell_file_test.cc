#include "tcpcal/dataset/cell_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/calib/tcp_deviation.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/sim/synthetic_scene.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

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

TEST(CellFile, ToolFrameRoundTripsAndOldCellsReadAsPositionOnly) {
  CellFile cell = SampleCell();
  EXPECT_EQ(cell.tool.frame, "position");
  EXPECT_THAT(FormatCellJson(cell), Not(HasSubstr("flange_from_tool_covariance")));
  ToolFrameEstimate frame;
  frame.observability = ToolFrameObservability::kFull;
  frame.flange_from_tool =
      Rigid3::FromRotationVector(Eigen::Vector3d(0.01, -0.02, 0.6), {0.1, 0.2, 165.5});
  frame.axis_in_tool = Eigen::Vector3d::UnitZ();
  frame.flange_from_tool_covariance = Matrix6d::Identity() * 1e-7;
  frame.flange_from_tool_covariance(0, 1) = frame.flange_from_tool_covariance(1, 0) = 3e-8;
  SetToolFrame(frame, &cell.tool);
  cell.tool.x_toward = "x";
  const CellFile back = ParseCellJson(FormatCellJson(cell), "cell.json");
  EXPECT_EQ(back.tool.frame, "full");
  ExpectSame(back.tool.flange_from_tool, frame.flange_from_tool);
  EXPECT_EQ(back.tool.flange_from_tool_covariance, frame.flange_from_tool_covariance);
  EXPECT_EQ(back.tool.axis_in_tool, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(back.tool.x_toward, "x");
  EXPECT_TRUE(back.tool.z_from.empty());
  EXPECT_EQ(FormatCellJson(back), FormatCellJson(cell));

  nlohmann::json j = nlohmann::json::parse(FormatCellJson(cell));
  j["tool"]["frame"] = "twisted";
  EXPECT_THROW(
      {
        try {
          ParseCellJson(j.dump(), "cell.json");
        } catch (const InputError& e) {
          EXPECT_THAT(e.what(), HasSubstr("cell.json: key tool.frame"));
          throw;
        }
      },
      InputError);
  j["tool"]["frame"] = "full";
  j["tool"]["axis_in_tool"] = {0, 0, 2};
  EXPECT_THROW(ParseCellJson(j.dump(), "cell.json"), InputError);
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
      {"/version", 99,
       "cell.json: format version 99 is newer than this build of tcpcal reads (versions 1 to 1)"},
      {"/version", 0, "key version: expected a whole number >= 1, got 0"},
      {"/version", 1.5, "key version: expected a whole number >= 1, got 1.5"},
      {"/tool/flange_from_tool/translation_mm/2", 1e308,
       "key tool.flange_from_tool.translation_mm: 1e+308 mm is beyond +-100000 mm"},
      {"/sensor_from_base/translation_mm/0", -1e308,
       "key sensor_from_base.translation_mm: -1e+308 mm is beyond"},
      {"/tool/tcp_covariance_mm2/0/0", 1e308, "key tool.tcp_covariance_mm2: an entry's magnitude"},
      {"/rig/left/width", 1e9, "key rig.left.width: 1000000000 px is beyond 16384 px"},
      {"/rig/right/fx", 1e308, "key rig.right.fx: 1e+308 px is beyond"},
      {"/rig/right/cy", -1e308, "key rig.right.cy: -1e+308 px is beyond"},
      {"/rig/left/dist_k1_k2_p1_p2_k3/0", 1e300, "key rig.left.dist_k1_k2_p1_p2_k3: 1e+300"},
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
  // Files without a version key are version 1.
  nlohmann::json unversioned = good;
  unversioned.erase("version");
  EXPECT_EQ(ParseCellJson(unversioned.dump(), "cell.json").tool.name, "torch-1");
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
  // A number beyond a double is nlohmann's out_of_range, not a parse_error (found by
  // fuzz_cell_json): an InputError naming the line.
  std::string overflow = FormatCellJson(SampleCell());
  const size_t version = overflow.find("\"version\": 1,");
  overflow.replace(version, std::string("\"version\": 1,").size(), "\"version\": 1e406,");
  const int line =
      1 + static_cast<int>(std::count(overflow.begin(), overflow.begin() + version, '\n'));
  try {
    ParseCellJson(overflow, "cell.json");
    ADD_FAILURE() << "1e406 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "cell.json:" + std::to_string(line) +
                                         ": the number 1e406 is beyond the range of a double");
  }
  EXPECT_THROW(ReadCellFile("/nonexistent/cell.json"), InputError);
}

// After a re-calibration cell.json stores the cell-TCP cross covariance of the re-calibration
// (RecalibrationCellTcpCovariance), so a later check counts the cell's uncertainty once: over 100
// seeded trials (3-D points: 12-pose full calibration, re-calibration from 3 tilts, check from 3
// other tilts, unchanged tool) the check's chi2 has its nominal mean 3 (3.34; 3.08 over 200) and
// the false alarms stay near 1 %. Without the cross term (zeros) the mean is about 1.3:
// conservative, small shifts found later.
TEST(CellFile, CheckAfterARecalibrationHasItsNominalChiSquare) {
  NoiseModel noise;
  noise.point_sigma_mm = 0.02;
  noise.robot_sigma_mm = 0.02;
  noise.robot_sigma_deg = 0.002;
  const TcpDesign design = PaperDesign();
  const int trials = 100;
  int false_alarms = 0;
  double sum_m2 = 0.0;
  for (int t = 0; t < trials; ++t) {
    SyntheticSceneOptions o;
    o.noise = noise;
    o.seed = 5000 + 3 * t;
    const SyntheticScene full = SimulateTcpScene(design, o, nullptr);
    ++o.seed;
    const SyntheticScene again = SimulateTcpScene(design, o, nullptr);
    ++o.seed;
    const SyntheticScene later = SimulateTcpScene(design, o, nullptr);
    const StatusOr<TcpEstimate> e = EstimateTcpMaximumLikelihood(full.points, noise);
    ASSERT_TRUE(e.ok());
    CellFile cell = MakeCellFile(*e, std::nullopt, "t", "full", "");
    const std::vector<PointSample> recal_points(again.points.begin() + 6, again.points.begin() + 9);
    const StatusOr<TcpEstimate> recal = RecalibrateTcp(recal_points, cell.Known(), noise);
    ASSERT_TRUE(recal.ok());
    // What calibrate --cell writes after a re-calibration.
    cell.tool.flange_from_tool = Rigid3::Translation(recal->tcp_in_flange);
    cell.tool.tcp_covariance_mm2 = recal->tcp_covariance_mm2;
    cell.tool.cell_tcp_covariance =
        RecalibrationCellTcpCovariance(recal_points, cell.sensor_from_base, recal->tcp_in_flange,
                                       cell.sensor_from_base_covariance, noise);
    std::vector<TcpCheck> checks;
    std::vector<Rigid3> poses;
    for (int i = 9; i < 12; ++i) {
      const StatusOr<TcpCheck> c = CheckTcp(later.points[i], cell.Estimate(), noise);
      ASSERT_TRUE(c.ok());
      checks.push_back(*c);
      poses.push_back(later.points[i].base_from_flange);
    }
    const TcpDeviation d = CombineTcpChecks(checks, poses, cell.Estimate(), {});
    false_alarms += !d.passed;
    sum_m2 += d.mahalanobis * d.mahalanobis;
  }
  std::printf("after a re-calibration: false alarms %d/%d, mean chi2 %.2f (3 if exact)\n",
              false_alarms, trials, sum_m2 / trials);
  // At a 1 % rate, P(more than 3 of 100) ~ 1.8 %; this seed gives 1 (and 1 of 200 trials).
  EXPECT_LE(false_alarms, 3);
  // The mean of chi2(3) over 100 trials: 3 +- 0.25 (1 sigma).
  EXPECT_NEAR(sum_m2 / trials, 3.0, 0.75);
}

}  // namespace
}  // namespace tcpcal
