#include "tcpcal/pipeline/detection_summary.h"

#include <gtest/gtest.h>

namespace tcpcal {
namespace {

CameraDetection Seen(int candidates, int target_like, double contrast, double width,
                     double saturated) {
  CameraDetection d;
  d.num_candidates = candidates;
  d.num_accepted = target_like;
  d.found = contrast > 0.0;
  d.target.quality.contrast_dn = contrast;
  d.target.quality.edge_width_px = width;
  d.target.quality.saturated_fraction = saturated;
  return d;
}

DatasetPose Pose(CameraDetection left, CameraDetection right, IdentificationEvidence evidence,
                 const std::string& skip = "") {
  DatasetPose p;
  p.images_read = true;
  p.left = std::move(left);
  p.right = std::move(right);
  TargetDetection t;
  t.evidence = evidence;
  p.targets = {t};
  p.skip_reason = skip;
  return p;
}

// Ranges over the images, the evidence per pose, the target's quality only where it was found,
// and an edge width that could not be measured (NaN) left out rather than averaged in.
TEST(DetectionSummaryTest, RangesOverTheImagesAndEvidencePerPose) {
  ImageDataset ds;
  ds.poses.push_back(Pose(Seen(40, 9, 210.0, 2.1, 0.0), Seen(70, 11, 220.0, 2.3, 0.002),
                          IdentificationEvidence::kMetricSize));
  ds.poses.push_back(Pose(Seen(90, 8, 230.0, std::nan(""), 0.0), Seen(50, 10, 200.0, 2.4, 0.0),
                          IdentificationEvidence::kMetricSize));
  ds.poses.push_back(Pose(Seen(60, 7, 0.0, 0.0, 0.0), Seen(61, 7, 0.0, 0.0, 0.0),
                          IdentificationEvidence::kNone, "left/o03.png: no target"));
  DatasetPose unread;  // images missing: not counted
  ds.poses.push_back(unread);
  const DetectionSummary s = SummariseDetection(ds);
  EXPECT_EQ(s.pairs, 3);
  EXPECT_EQ(s.pairs_used, 2);
  EXPECT_EQ(s.candidates_per_image.count, 6);
  EXPECT_EQ(s.candidates_per_image.min, 40);
  EXPECT_EQ(s.candidates_per_image.max, 90);
  EXPECT_EQ(s.candidates_per_image.median, 60.5);
  EXPECT_EQ(s.target_like_per_image.min, 7);
  EXPECT_EQ(s.evidence.size(), 1u);
  EXPECT_EQ(s.evidence.at("metric_size"), 2);
  EXPECT_EQ(s.contrast_dn.count, 4);
  EXPECT_EQ(s.contrast_dn.min, 200.0);
  EXPECT_EQ(s.edge_width_px.count, 3);
  EXPECT_EQ(s.edge_width_px.max, 2.4);
  EXPECT_EQ(s.saturated_fraction.max, 0.002);

  const std::vector<std::string> lines = DescribeDetection(s);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0],
            "2 of 3 pairs with the TCP target in both images; 40-90 candidates per image (median "
            "60), 7-11 target-like; the target chosen by metric_size 2");
  EXPECT_EQ(lines[1],
            "target: contrast 200-230 DN, edge width 2.10-2.40 px (focus: ~0.8 px is sharp), "
            "saturated 0.0-0.2 % of its pixels");
}

TEST(DetectionSummaryTest, NoImagesNoLines) {
  EXPECT_TRUE(DescribeDetection(SummariseDetection(ImageDataset{})).empty());
}

}  // namespace
}  // namespace tcpcal
