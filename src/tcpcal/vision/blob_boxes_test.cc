// The boxes the detector's second level is traced in: every blob above the level lies whole in
// one box with the margin around it, the boxes do not overlap, and tracing each box alone gives
// the contours of tracing the whole image.
#include "tcpcal/vision/blob_boxes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>
#include <utility>
#include <vector>

namespace tcpcal {
namespace {

// Grey blobs of several sizes and levels on a dark field, some touching the image's sides and
// some close together, plus single bright pixels.
cv::Mat RandomBlobs(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> x(-10, 330), y(-10, 250), r(1, 18), level(60, 250);
  cv::Mat image(240, 320, CV_8UC1, cv::Scalar(20));
  for (int k = 0; k < 25; ++k)
    cv::circle(image, {x(rng), y(rng)}, r(rng), cv::Scalar(level(rng)), cv::FILLED);
  for (int k = 0; k < 3; ++k)
    cv::rectangle(image, cv::Rect(x(rng), y(rng), r(rng) * 3, r(rng)), cv::Scalar(level(rng)),
                  cv::FILLED);
  std::uniform_int_distribution<int> row(0, image.rows - 1), col(0, image.cols - 1);
  for (int k = 0; k < 10; ++k) image.at<uint8_t>(row(rng), col(rng)) = 255;
  return image;
}

// Every contour's points, in image coordinates, as a set of point lists (tracing order within a
// contour kept, the order of the contours not).
std::set<std::vector<std::pair<int, int>>> Traced(const cv::Mat& binary, cv::Point offset) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(binary.clone(), contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE, offset);
  std::set<std::vector<std::pair<int, int>>> out;
  for (const std::vector<cv::Point>& c : contours) {
    std::vector<std::pair<int, int>> points;
    for (const cv::Point& p : c) points.push_back({p.x, p.y});
    out.insert(points);
  }
  return out;
}

TEST(BlobBoxes, EveryBlobLiesWholeInOneBoxAndTheBoxesTraceAsTheImage) {
  constexpr int kLevel = 100, kMarginPx = 5;
  size_t num_boxes = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    const cv::Mat image = RandomBlobs(seed);
    const std::vector<cv::Rect> boxes = BlobBoxesAbove(image, kLevel, kMarginPx);
    num_boxes += boxes.size();
    const cv::Rect whole(0, 0, image.cols, image.rows);
    for (size_t i = 0; i < boxes.size(); ++i) {
      EXPECT_EQ(boxes[i] & whole, boxes[i]) << "seed " << seed;
      for (size_t j = i + 1; j < boxes.size(); ++j)
        EXPECT_TRUE((boxes[i] & boxes[j]).empty()) << "seed " << seed;
    }
    cv::Mat binary = image > kLevel;
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8);
    for (int label = 1; label < n; ++label) {
      const cv::Rect blob(
          stats.at<int>(label, cv::CC_STAT_LEFT), stats.at<int>(label, cv::CC_STAT_TOP),
          stats.at<int>(label, cv::CC_STAT_WIDTH), stats.at<int>(label, cv::CC_STAT_HEIGHT));
      const cv::Rect grown = cv::Rect(blob.x - kMarginPx, blob.y - kMarginPx,
                                      blob.width + 2 * kMarginPx, blob.height + 2 * kMarginPx) &
                             whole;
      const bool held = std::any_of(boxes.begin(), boxes.end(),
                                    [&](const cv::Rect& b) { return (grown & b) == grown; });
      EXPECT_TRUE(held) << "seed " << seed << ": blob at " << blob.x << ", " << blob.y;
    }
    std::set<std::vector<std::pair<int, int>>> pieces;
    for (const cv::Rect& box : boxes)
      for (const auto& c : Traced(binary(box), box.tl())) pieces.insert(c);
    EXPECT_EQ(pieces, Traced(binary, {0, 0})) << "seed " << seed;
  }
  // The scenes are sparse enough to give several boxes each, not one box around everything.
  EXPECT_GT(num_boxes, 40u * 4u);
}

TEST(BlobBoxes, NothingAboveTheLevelGivesNoBox) {
  const cv::Mat dark(64, 64, CV_8UC1, cv::Scalar(30));
  EXPECT_TRUE(BlobBoxesAbove(dark, 100, 3).empty());
}

TEST(BlobBoxes, OverlappingBoxesMergeIntoTheirUnion) {
  const std::vector<cv::Rect> merged =
      MergedBoxes({cv::Rect(0, 0, 10, 10), cv::Rect(50, 50, 5, 5), cv::Rect(8, 8, 10, 10)});
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_EQ(merged[0], cv::Rect(50, 50, 5, 5));
  EXPECT_EQ(merged[1], cv::Rect(0, 0, 18, 18));
}

}  // namespace
}  // namespace tcpcal
