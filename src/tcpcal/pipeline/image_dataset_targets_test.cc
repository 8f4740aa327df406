// Several targets on one tool: dataset.json `targets`, detection and naming by size,
// the across-camera identity check, and the single disk's normal.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "tcpcal/dataset/dataset_writer.h"
#include "tcpcal/pipeline/image_dataset.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/sim/testing/simulate_or_die.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/testing/fresh_dir.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using testing::FreshTestDir;
using testing::SimulateOrDie;

namespace fs = std::filesystem;
using json = nlohmann::json;

SimulationOptions ThreeDiskOptions(std::uint64_t seed) {
  SimulationOptions options;
  options.seed = seed;
  options.cell.markers = ThreeDiskToolTargets();
  return options;
}

json ReadJson(const fs::path& path) { return json::parse(ReadFileToString(path)); }
void WriteJson(const fs::path& path, const json& j) { WriteFileAtomically(path, j.dump(2)); }

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Renders, writes, loads; every target named at every pose, its corrected centre on the true
// projection. Returns the RMS centre error (px, per image point) over all targets and poses.
double ExpectEveryTargetNamed(const SimulationOptions& options, const std::string& name) {
  const SimulatedDataset sim = SimulateOrDie(options);
  const fs::path dir = FreshTestDir("targets_" + name);
  WriteDataset(sim, dir);
  const ImageDataset ds = LoadImageDataset(dir);
  fs::remove_all(dir);
  EXPECT_EQ(ds.targets.size(), 3u);
  EXPECT_TRUE(ds.notes.empty());
  double sum_sq = 0.0;
  int n = 0;
  double worst_diameter_error = 0.0;
  EXPECT_EQ(ds.poses.size(), sim.poses.size());
  for (size_t i = 0; i < ds.poses.size() && i < sim.poses.size(); ++i) {
    const DatasetPose& p = ds.poses[i];
    SCOPED_TRACE(p.pose.id);
    EXPECT_TRUE(p.used()) << p.skip_reason;
    EXPECT_EQ(p.targets.size(), 3u);
    for (size_t k = 0; k < p.targets.size(); ++k) {
      const TargetDetection& t = p.targets[k];
      const SimulatedTargetProjection& gt = sim.poses[i].gt_targets[k];
      EXPECT_EQ(t.target_id, gt.id);
      EXPECT_TRUE(t.used()) << t.target_id << ": " << t.skip_reason;
      if (!t.used()) continue;
      const double el = (t.left.center_px - gt.gt_uv_left).norm();
      const double er = (t.right.center_px - gt.gt_uv_right).norm();
      // A wrong name puts the centre 20 mm (~290 px) away; noise is hundredths of a pixel.
      EXPECT_LT(el, 0.1) << t.target_id;
      EXPECT_LT(er, 0.1) << t.target_id;
      sum_sq += el * el + er * er;
      n += 2;
      worst_diameter_error = std::max(
          worst_diameter_error, std::abs(t.measured_diameter_mm / ds.targets[k].diameter_mm - 1.0));
    }
    // The TCP target is what Samples() gives, as for a one-target dataset.
    EXPECT_EQ(p.left.center_px, p.targets[0].left.center_px);
  }
  // The identity check's own error, far inside its 7 % tolerance.
  EXPECT_LT(worst_diameter_error, 0.02);
  const std::vector<ToolPixelSample> samples = ds.ToolSamples();
  EXPECT_EQ(samples.size(), sim.poses.size());
  for (const ToolPixelSample& s : samples) {
    EXPECT_EQ(s.targets.size(), 3u);
    if (s.targets.size() != 3u) continue;
    EXPECT_EQ(s.targets[1].target_id, "a");
    EXPECT_TRUE(s.targets[1].covariance_px2.has_value());
  }
  EXPECT_EQ(ds.Samples().size(), sim.poses.size());
  const std::vector<ToolTarget> targets = ds.targets;
  EXPECT_EQ(targets.size(), 3u);
  if (targets.size() == 3) {
    EXPECT_EQ(targets[2].id, "b");
    EXPECT_EQ(targets[2].p_in_tool, ThreeDiskToolTargets()[2].p_in_tool);
  }
  const double rms = n > 0 ? std::sqrt(sum_sq / n) : 0.0;
  std::printf(
      "[ measured ] %s: RMS centre error %.4f px over %d image points, worst diameter "
      "error %.3f %%\n",
      name.c_str(), rms, n, 100.0 * worst_diameter_error);
  return rms;
}

TEST(ImageDatasetTargets, ThreeDisksAreNamedAtEveryPose) {
  const double rms = ExpectEveryTargetNamed(ThreeDiskOptions(11), "three");
  // Single-disk figure of docs/vision.md: ~0.004 px per corrected centre at 2 DN noise; the
  // 8 and 10 mm disks have more edge, so they are no worse. Generous against a wrong model.
  EXPECT_LT(rms, 0.03);
}

TEST(ImageDatasetTargets, ThreeDisksOnARotatedToolAreNamedAtEveryPose) {
  SimulationOptions options = ThreeDiskOptions(12);
  const Eigen::Quaterniond rotation =
      Eigen::AngleAxisd(20.0 / kRadToDeg, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(-4.0 / kRadToDeg, Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(3.0 / kRadToDeg, Eigen::Vector3d::UnitX());
  options.cell.gt_flange_from_tool = Rigid3(rotation, kPaperTcpInFlangeMm);
  EXPECT_LT(ExpectEveryTargetNamed(options, "rotated"), 0.03);
}

// A small three-disk dataset on disk (two poses), for the declaration tests.
fs::path WriteSmallThreeDiskDataset(const std::string& name) {
  SimulationOptions options = ThreeDiskOptions(13);
  options.trajectory.num_translations = 1;
  options.trajectory.num_orientations = 1;
  const fs::path dir = FreshTestDir("targets_" + name);
  WriteDataset(SimulateOrDie(options), dir);
  return dir;
}

TEST(ImageDatasetTargets, TooSimilarDiametersSkipEveryPoseNamingThePair) {
  const fs::path dir = WriteSmallThreeDiskDataset("similar");
  json meta = ReadJson(dir / "dataset.json");
  meta["targets"][2]["diameter_mm"] = 9.0;  // b: 10 % from a's 10 mm
  WriteJson(dir / "dataset.json", meta);
  const ImageDataset ds = LoadImageDataset(dir);
  ASSERT_EQ(ds.poses.size(), 2u);
  for (const DatasetPose& p : ds.poses) {
    EXPECT_FALSE(p.used());
    EXPECT_TRUE(Contains(p.skip_reason, "targets a (10 mm) and b (9 mm)")) << p.skip_reason;
    EXPECT_TRUE(Contains(p.skip_reason, "cannot be told apart")) << p.skip_reason;
  }
  EXPECT_TRUE(ds.ToolSamples().empty());
  EXPECT_TRUE(ds.Samples().empty());
  fs::remove_all(dir);
}

TEST(ImageDatasetTargets, MislabelledDiametersFailTheStereoSizeCheck) {
  const fs::path dir = WriteSmallThreeDiskDataset("mislabelled");
  json meta = ReadJson(dir / "dataset.json");
  // b declared 12 mm instead of 8: by size it now takes a's image and a takes b's.
  meta["targets"][2]["diameter_mm"] = 12.0;
  WriteJson(dir / "dataset.json", meta);
  const ImageDataset ds = LoadImageDataset(dir);
  ASSERT_EQ(ds.poses.size(), 2u);
  for (const DatasetPose& p : ds.poses) {
    SCOPED_TRACE(p.pose.id);
    EXPECT_TRUE(p.used()) << p.skip_reason;  // the tip still is
    ASSERT_EQ(p.targets.size(), 3u);
    EXPECT_TRUE(p.targets[0].used()) << p.targets[0].skip_reason;
    for (int k : {1, 2}) {
      EXPECT_TRUE(Contains(p.targets[k].skip_reason, "left and right disagree"))
          << p.targets[k].skip_reason;
      EXPECT_TRUE(Contains(p.targets[k].skip_reason, p.targets[k].target_id))
          << p.targets[k].skip_reason;
    }
  }
  const std::vector<ToolPixelSample> samples = ds.ToolSamples();
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_EQ(samples[0].targets.size(), 1u);
  EXPECT_EQ(ds.Samples().size(), 2u);
  fs::remove_all(dir);
}

// Another count in an image than declared: the targets are named by their stereo size instead
// of their order. An undeclared disk in the images is ignored...
TEST(ImageDatasetTargets, AnUndeclaredTargetInTheImagesIsIgnored) {
  const fs::path dir = WriteSmallThreeDiskDataset("extra");
  json meta = ReadJson(dir / "dataset.json");
  meta["targets"].erase(2);  // b is in the images but not declared
  WriteJson(dir / "dataset.json", meta);
  const ImageDataset ds = LoadImageDataset(dir);
  ASSERT_EQ(ds.poses.size(), 2u);
  for (const DatasetPose& p : ds.poses) {
    SCOPED_TRACE(p.pose.id);
    EXPECT_TRUE(p.used()) << p.skip_reason;
    ASSERT_EQ(p.targets.size(), 2u);
    for (const TargetDetection& t : p.targets) EXPECT_TRUE(t.used()) << t.skip_reason;
  }
  EXPECT_EQ(ds.ToolSamples().size(), 2u);
  fs::remove_all(dir);
}

// ... and a declared one missing from the images is left out of that pose only.
TEST(ImageDatasetTargets, AMissingTargetIsLeftOutOfThePoseOnly) {
  SimulationOptions options = ThreeDiskOptions(16);
  options.trajectory.num_translations = 2;
  options.trajectory.num_orientations = 2;
  options.cell.markers.pop_back();  // b is not on the simulated tool
  const SimulatedDataset sim = SimulateOrDie(options);
  const fs::path dir = FreshTestDir("targets_missing");
  WriteDataset(sim, dir);
  json meta = ReadJson(dir / "dataset.json");
  const ToolTarget b = ThreeDiskToolTargets()[2];
  meta["targets"].push_back({{"id", b.id},
                             {"type", "disk"},
                             {"diameter_mm", b.diameter_mm},
                             {"position_in_tool_mm", {b.p_in_tool.x(), b.p_in_tool.y(), 0.0}}});
  WriteJson(dir / "dataset.json", meta);
  const ImageDataset ds = LoadImageDataset(dir);
  fs::remove_all(dir);
  ASSERT_EQ(ds.poses.size(), 4u);
  for (size_t i = 0; i < ds.poses.size(); ++i) {
    const DatasetPose& p = ds.poses[i];
    SCOPED_TRACE(p.pose.id);
    EXPECT_TRUE(p.used()) << p.skip_reason;
    ASSERT_EQ(p.targets.size(), 3u);
    for (int k : {0, 1}) {
      ASSERT_TRUE(p.targets[k].used()) << p.targets[k].skip_reason;
      EXPECT_LT((p.targets[k].left.center_px - sim.poses[i].gt_targets[k].gt_uv_left).norm(), 0.1);
      EXPECT_LT((p.targets[k].right.center_px - sim.poses[i].gt_targets[k].gt_uv_right).norm(),
                0.1);
    }
    EXPECT_TRUE(Contains(p.targets[2].skip_reason, "target b: not found in both images"))
        << p.targets[2].skip_reason;
  }
  const auto samples = ds.ToolSamples();
  ASSERT_EQ(samples.size(), 4u);
  EXPECT_EQ(samples[0].targets.size(), 2u);
  EXPECT_EQ(ds.Samples().size(), 4u);
}

TEST(ImageDatasetTargets, TargetsRoundTripThroughDatasetJson) {
  const fs::path dir = WriteSmallThreeDiskDataset("roundtrip");
  const std::vector<ToolTarget> expected = ThreeDiskToolTargets();
  const ImageDataset ds = LoadImageDataset(dir);
  ASSERT_EQ(ds.targets.size(), expected.size());
  for (size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(ds.targets[k].id, expected[k].id);
    EXPECT_EQ(ds.targets[k].type, expected[k].type);
    EXPECT_EQ(ds.targets[k].diameter_mm, expected[k].diameter_mm);
    EXPECT_EQ(ds.targets[k].p_in_tool, expected[k].p_in_tool);
    EXPECT_EQ(ds.targets[k].normal_in_tool, expected[k].normal_in_tool);
  }
  EXPECT_EQ(ds.marker.id, "tip");
  const json truth = ReadJson(dir / "truth.json");
  EXPECT_EQ(truth.at("targets"), ReadJson(dir / "dataset.json").at("targets"));
  EXPECT_EQ(truth.at("poses")[0].at("gt_targets").size(), 3u);
  fs::remove_all(dir);
}

// The legacy key `markers` (before targets had names): its first entry is the TCP target and the
// dataset loads exactly as with `targets`.
TEST(ImageDatasetTargets, LegacyMarkersKeyStillLoads) {
  SimulationOptions options;
  options.seed = 14;
  options.trajectory.num_translations = 2;
  options.trajectory.num_orientations = 2;
  const fs::path dir = FreshTestDir("targets_legacy");
  WriteDataset(SimulateOrDie(options), dir);
  const ImageDataset with_targets = LoadImageDataset(dir);
  json meta = ReadJson(dir / "dataset.json");
  meta.erase("targets");
  meta["markers"] = json::array({{{"type", "disk"},
                                  {"diameter_mm", 6.0},
                                  {"center_in_tool_mm", {0.0, 0.0, 0.0}},
                                  {"normal_in_tool", {0.0, 0.0, 1.0}}},
                                 {{"type", "sphere"}, {"diameter_mm", 10.0}}});
  WriteJson(dir / "dataset.json", meta);
  const ImageDataset legacy = LoadImageDataset(dir);
  ASSERT_EQ(legacy.targets.size(), 1u);
  EXPECT_EQ(legacy.marker.id, "tip");
  EXPECT_EQ(legacy.marker.diameter_mm, 6.0);
  bool noted = false;
  for (const std::string& n : legacy.notes) noted |= Contains(n, "only the first of 2 markers");
  EXPECT_TRUE(noted);
  const auto a = with_targets.Samples();
  const auto b = legacy.Samples();
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(b.size(), a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].uv_left, b[i].uv_left);
    EXPECT_EQ(a[i].uv_right, b[i].uv_right);
  }
  fs::remove_all(dir);
}

// dataset.json declarations that are wrong: InputError naming the file and the key.
TEST(ImageDatasetTargets, BadTargetDeclarationsAreNamedInputErrors) {
  const fs::path dir = FreshTestDir("targets_bad_targets");
  fs::create_directories(dir);
  const json good = {
      {"format", "tcpcal-dataset"},
      {"targets",
       {{{"id", "tip"}, {"type", "disk"}, {"diameter_mm", 6.0}, {"position_in_tool_mm", {0, 0, 0}}},
        {{"id", "x"},
         {"type", "disk"},
         {"diameter_mm", 8.0},
         {"position_in_tool_mm", {20, 0, 0}}}}}};
  struct Case {
    std::string what;
    std::function<void(json&)> edit;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"duplicate id", [](json& j) { j["targets"][1]["id"] = "tip"; },
       "key targets[1].id: duplicate id 'tip'"},
      {"zero diameter", [](json& j) { j["targets"][0]["diameter_mm"] = 0.0; },
       "key targets[0].diameter_mm: must be positive"},
      {"negative diameter", [](json& j) { j["targets"][1]["diameter_mm"] = -8.0; },
       "key targets[1].diameter_mm: must be positive"},
      {"no id", [](json& j) { j["targets"][1].erase("id"); }, "key targets[1]: missing key id"},
      {"no position", [](json& j) { j["targets"][0].erase("position_in_tool_mm"); },
       "key targets[0]: missing key position_in_tool_mm"},
      {"no diameter", [](json& j) { j["targets"][0].erase("diameter_mm"); },
       "key targets[0]: missing key diameter_mm"},
      {"bad type", [](json& j) { j["targets"][0]["type"] = "cube"; },
       "key targets[0].type: unknown marker type 'cube'"},
      {"two numbers",
       [](json& j) {
         j["targets"][1]["position_in_tool_mm"] = {1, 2};
       },
       "key targets[1].position_in_tool_mm: expected 3 numbers"},
      {"empty", [](json& j) { j["targets"] = json::array(); },
       "key targets: expected a non-empty array"},
      {"both keys", [](json& j) { j["markers"] = j["targets"]; }, "keys targets and markers"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    json j = good;
    c.edit(j);
    WriteJson(dir / "dataset.json", j);
    try {
      LoadImageDataset(dir);
      ADD_FAILURE() << "no throw";
    } catch (const InputError& e) {
      EXPECT_TRUE(Contains(e.what(), (dir / "dataset.json").string())) << e.what();
      EXPECT_TRUE(Contains(e.what(), c.expected)) << e.what();
    }
  }
  // The good declaration passes dataset.json and stops at the missing rig.
  WriteJson(dir / "dataset.json", good);
  try {
    LoadImageDataset(dir);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_TRUE(Contains(e.what(), "rig.yaml")) << e.what();
  }
  fs::remove_all(dir);
}

// The single disk's normal, resolved by stereo: the input of the one-disk tool-axis estimate.
TEST(ImageDatasetTargets, SingleDiskNormalInSensorIsTheTrueNormal) {
  SimulationOptions options;
  options.seed = 15;
  const SimulatedDataset sim = SimulateOrDie(options);
  const fs::path dir = FreshTestDir("targets_normal");
  WriteDataset(sim, dir);
  const ImageDataset ds = LoadImageDataset(dir);
  fs::remove_all(dir);
  ASSERT_EQ(ds.poses.size(), sim.poses.size());
  double sum_sq = 0.0;
  double worst = 0.0;
  for (size_t i = 0; i < ds.poses.size(); ++i) {
    const DatasetPose& p = ds.poses[i];
    SCOPED_TRACE(p.pose.id);
    ASSERT_TRUE(p.used()) << p.skip_reason;
    ASSERT_TRUE(p.normal_in_sensor.has_value());
    EXPECT_NEAR(p.normal_in_sensor->norm(), 1.0, 1e-12);
    // Towards the cameras: against the ray to the disk.
    EXPECT_LT(p.normal_in_sensor->dot(sim.poses[i].gt_tcp_in_sensor), 0.0);
    const Eigen::Vector3d& gt = sim.poses[i].gt_targets[0].gt_normal_in_sensor;
    const double angle_deg =
        std::atan2(p.normal_in_sensor->cross(gt).norm(), p.normal_in_sensor->dot(gt)) * kRadToDeg;
    sum_sq += angle_deg * angle_deg;
    worst = std::max(worst, angle_deg);
    ASSERT_EQ(p.targets.size(), 1u);
    EXPECT_EQ(p.targets[0].normal_in_sensor, p.normal_in_sensor);
  }
  const double rms = std::sqrt(sum_sq / ds.poses.size());
  std::printf(
      "[ measured ] single 6 mm disk normal_in_sensor: RMS %.4f deg, worst %.4f deg over "
      "%zu poses\n",
      rms, worst, ds.poses.size());
  // The wrong candidate of the two-fold ambiguity is ~2 x 18 deg away; a right one is within
  // a fraction of a degree (measured: docs/vision.md).
  EXPECT_LT(worst, 2.0);
  // The one-target tool sample is the TCP sample.
  const auto tool = ds.ToolSamples();
  const auto tcp = ds.Samples();
  ASSERT_EQ(tool.size(), tcp.size());
  EXPECT_EQ(tool[0].targets.size(), 1u);
  EXPECT_EQ(tool[0].targets[0].target_id, "tip");
  EXPECT_EQ(tool[0].targets[0].uv_left, tcp[0].uv_left);
}

}  // namespace
}  // namespace tcpcal
