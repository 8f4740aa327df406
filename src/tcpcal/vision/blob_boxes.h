// Boxes for tracing a binary level of an image piecewise: where its blobs are sparse, tracing
// each box around them alone gives the contours that tracing the whole region gives, for a
// fraction of the pixels (target_detector.h's second threshold level in clutter;
// docs/vision.md).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace tcpcal {

// `boxes` with every two that overlap replaced by their union, until none overlap: the union is
// traced once where a box inside another, or two boxes sharing most of their pixels, would be
// traced twice.
std::vector<cv::Rect> MergedBoxes(const std::vector<cv::Rect>& boxes);

// Boxes that hold every blob of `opened` above `level` whole, each with `margin_px` of
// background around it: the boxes of the connected groups of cells that hold a pixel above
// `level` (8 px cells), grown by the margin and merged where they overlap. A blob is
// 8-connected, so its cells are: it lies in one group's box, at least `margin_px` inside it (or
// at the region's side). A pixel above `level` inside a grown box belongs to a blob whose own
// grown box overlaps it, so the merged boxes hold no piece of a blob cut off: each traced alone
// gives the contours that tracing the region gives.
// `opened` is CV_8UC1.
std::vector<cv::Rect> BlobBoxesAbove(const cv::Mat& opened, int level, int margin_px);

}  // namespace tcpcal
