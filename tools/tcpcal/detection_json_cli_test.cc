// The detection accounts of `calibrate DIR --json` (`detection`) and `detect --json`
// (`detector_candidates`) on a cluttered cell, as docs/cli.md spells their keys.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "cli_test_support.h"

namespace tcpcal::cli {
namespace {

using testing::Describe;
using testing::Result;
using testing::ScratchDir;
using testing::Tcpcal;
using json = nlohmann::json;

// A cluttered dataset: screws, a cable, glints on the rim and partial occlusion.
std::filesystem::path ClutteredDataset(const std::string& name, const std::string& poses) {
  const auto out = ScratchDir(name) / "ds";
  const Result r = Tcpcal("simulate --out " + out.string() + " " + poses +
                          " --scene cluttered --rim-glint-fraction 0.5 --seed 11");
  EXPECT_EQ(r.exit_code, 0) << Describe(r);
  return out;
}

TEST(CliDetectionJson, CalibrateAccountsForEveryPoseTargetAndCamera) {
  const auto dataset = ClutteredDataset("detection_calibrate", "--translations 4 --orientations 4");
  const Result r = Tcpcal("calibrate " + dataset.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const json out = json::parse(r.out);
  const json& detection = out.at("detection");
  ASSERT_TRUE(detection.is_array());
  ASSERT_FALSE(detection.empty());
  const std::set<std::string> evidence = {"only_candidate", "image_size", "stereo",
                                          "metric_size",    "normals",    "prediction",
                                          "tool_geometry",  "none"};
  int used = 0;
  std::set<std::string> ids;
  for (const json& pose : detection) {
    ids.insert(pose.at("id").get<std::string>());
    used += pose.at("used").get<bool>();
    ASSERT_EQ(pose.at("targets").size(), 1u) << pose.dump();
    const json& target = pose.at("targets")[0];
    EXPECT_TRUE(evidence.count(target.at("evidence").get<std::string>())) << target.dump();
    EXPECT_TRUE(target.at("evidence_detail").is_string());
    for (const char* camera : {"left", "right"}) {
      const json& c = target.at(camera);
      // Clutter is seen: more blobs than the one target, of which at least it is target-like.
      EXPECT_GE(c.at("candidates").get<int>(), c.at("accepted").get<int>()) << c.dump();
      EXPECT_FALSE(c.at("identification").get<std::string>().empty()) << c.dump();
      if (pose.at("used").get<bool>()) {
        EXPECT_GE(c.at("accepted").get<int>(), 1) << c.dump();
        EXPECT_GT(c.at("contrast_dn").get<double>(), 0.0) << c.dump();
        EXPECT_GT(c.at("edge_width_px").get<double>(), 0.0) << c.dump();
        EXPECT_GE(c.at("saturated_fraction").get<double>(), 0.0) << c.dump();
      }
    }
  }
  EXPECT_EQ(ids.size(), detection.size()) << "one entry per pose";
  EXPECT_EQ(used, out.at("poses_used").get<int>());
  // The summary agrees with the per-pose record.
  const json& summary = out.at("detection_summary");
  EXPECT_EQ(summary.at("pairs").get<size_t>(), detection.size()) << summary.dump();
  EXPECT_GE(summary.at("pairs_used").get<int>(), used) << summary.dump();
  int max_candidates = 0, chosen = 0;
  for (const json& pose : detection) {
    for (const char* camera : {"left", "right"}) {
      max_candidates =
          std::max(max_candidates, pose.at("targets")[0].at(camera).at("candidates").get<int>());
    }
    chosen += pose.at("targets")[0].at("evidence") != "none";
  }
  EXPECT_EQ(summary.at("candidates_per_image").at("max").get<int>(), max_candidates);
  EXPECT_EQ(summary.at("candidates_per_image").at("images").get<size_t>(), 2 * detection.size());
  int counted = 0;
  for (const auto& [name, count] : summary.at("evidence").items()) {
    EXPECT_TRUE(evidence.count(name)) << name;
    counted += count.get<int>();
  }
  EXPECT_EQ(counted, chosen);
  EXPECT_GT(summary.at("contrast_dn").at("min").get<double>(), 0.0) << summary.dump();
  EXPECT_NE(r.out.find("\"edge_width_px\""), std::string::npos);
  const Result text = Tcpcal("calibrate " + dataset.string());
  EXPECT_NE(text.out.find("\ndetection:                  "), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("target: contrast "), std::string::npos) << text.out;
  // The second pass accounts for what it did: a recovered pose is one of the skipped poses it
  // measured again, and is now used; when it could not run it says why.
  const json& prediction = out.at("robot_prediction");
  if (!prediction.at("ran").get<bool>()) {
    EXPECT_TRUE(prediction.contains("why_not")) << prediction.dump();
  }
  EXPECT_GE(prediction.at("first_solve_poses").get<int>(), 0);
  EXPECT_TRUE(prediction.at("contradicted").is_array());
  for (const json& id : prediction.at("recovered")) {
    const json& remeasured = prediction.at("remeasured");
    EXPECT_NE(std::find(remeasured.begin(), remeasured.end(), id), remeasured.end())
        << prediction.dump();
    for (const json& pose : detection) {
      if (pose.at("id") == id) {
        EXPECT_TRUE(pose.at("used").get<bool>()) << pose.dump();
      }
    }
  }
}

TEST(CliDetectionJson, DetectListsEveryCandidateWithItsVerdict) {
  const auto dataset = ClutteredDataset("detection_detect", "--translations 1 --orientations 0");
  const std::string image = (dataset / "left" / "t01.png").string();
  const Result r = Tcpcal("detect " + image + " --preset paper-2015 --json");
  const json out = json::parse(r.out);
  const json& result = out.at("images").at(0);
  const json& candidates = result.at("detector_candidates");
  ASSERT_TRUE(candidates.is_array());
  const std::set<std::string> verdicts = {"accepted",     "touches_border", "too_small",
                                          "too_large",    "not_convex",     "not_elliptical",
                                          "low_contrast", "saturated",      "no_edge"};
  int accepted = 0;
  for (const json& c : candidates) {
    const std::string verdict = c.at("verdict").get<std::string>();
    EXPECT_TRUE(verdicts.count(verdict)) << c.dump();
    EXPECT_EQ(c.at("center_px").size(), 2u);
    EXPECT_EQ(c.at("axes_px").size(), 2u);
    EXPECT_GE(c.at("axes_px")[0].get<double>(), c.at("axes_px")[1].get<double>()) << c.dump();
    EXPECT_EQ(c.at("reason").get<std::string>().empty(), verdict == "accepted") << c.dump();
    accepted += verdict == "accepted";
  }
  // The clutter is in the list, and what detect did with it agrees with the list: one accepted
  // blob is the target; several are refused as ambiguous (exit 2, naming them).
  EXPECT_GT(candidates.size(), 1u) << result.dump();
  if (result.at("ok").get<bool>()) {
    EXPECT_EQ(accepted, 1) << result.dump();
    EXPECT_EQ(r.exit_code, 0) << Describe(r);
  } else {
    EXPECT_NE(accepted, 1) << result.dump();
    EXPECT_EQ(r.exit_code, 2) << Describe(r);
  }
}

}  // namespace
}  // namespace tcpcal::cli
