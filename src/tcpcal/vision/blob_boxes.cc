#include "tcpcal/vision/blob_boxes.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <opencv2/imgproc.hpp>

namespace tcpcal {
namespace {

// Side of the cells (px) in which the blobs are found before their boxes are made.
constexpr int kUpperCellPx = 8;

// The map of kUpperCellPx-square cells of `opened` that hold a pixel above `level` (255) or
// not (0): each band of rows' maximum, thresholded, then each cell's bytes tested at once. The
// loops read and write through plain pointers, which lets the compiler vectorise them (a store
// through a vector's operator[] may, for all it knows, change the vector).
cv::Mat CellsAbove(const cv::Mat& opened, int level) {
  static_assert(kUpperCellPx == sizeof(uint64_t));
  const int width = opened.cols;
  const int rows = (opened.rows + kUpperCellPx - 1) / kUpperCellPx;
  const int cols = (width + kUpperCellPx - 1) / kUpperCellPx;
  cv::Mat cells(rows, cols, CV_8UC1);
  std::vector<uint8_t> band_storage(static_cast<size_t>(cols) * kUpperCellPx, 0);
  uint8_t* band = band_storage.data();
  const uint8_t threshold = static_cast<uint8_t>(std::clamp(level, 0, 255));
  for (int cy = 0; cy < rows; ++cy) {
    const int y0 = cy * kUpperCellPx, y1 = std::min(y0 + kUpperCellPx, opened.rows);
    std::copy(opened.ptr<uint8_t>(y0), opened.ptr<uint8_t>(y0) + width, band);
    for (int y = y0 + 1; y < y1; ++y) {
      const uint8_t* row = opened.ptr<uint8_t>(y);
      for (int x = 0; x < width; ++x) band[x] = std::max(band[x], row[x]);
    }
    for (int x = 0; x < width; ++x) band[x] = band[x] > threshold ? 0xff : 0;
    uint8_t* out = cells.ptr<uint8_t>(cy);
    for (int cx = 0; cx < cols; ++cx) {
      uint64_t word;
      std::memcpy(&word, band + cx * kUpperCellPx, sizeof(word));
      out[cx] = word != 0 ? 255 : 0;
    }
  }
  return cells;
}

}  // namespace

std::vector<cv::Rect> MergedBoxes(const std::vector<cv::Rect>& boxes) {
  std::vector<cv::Rect> kept;
  for (cv::Rect box : boxes) {
    for (bool merged = true; merged;) {
      merged = false;
      for (size_t j = 0; j < kept.size(); ++j) {
        if ((box & kept[j]).empty()) continue;
        box |= kept[j];
        kept.erase(kept.begin() + static_cast<std::ptrdiff_t>(j));
        merged = true;
        break;
      }
    }
    kept.push_back(box);
  }
  return kept;
}

std::vector<cv::Rect> BlobBoxesAbove(const cv::Mat& opened, int level, int margin_px) {
  const cv::Rect whole(0, 0, opened.cols, opened.rows);
  std::vector<std::vector<cv::Point>> groups;
  cv::findContours(CellsAbove(opened, level), groups, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  std::vector<cv::Rect> boxes;
  for (const std::vector<cv::Point>& group : groups) {
    const cv::Rect cells = cv::boundingRect(group);
    boxes.push_back(cv::Rect(cells.x * kUpperCellPx - margin_px, cells.y * kUpperCellPx - margin_px,
                             cells.width * kUpperCellPx + 2 * margin_px,
                             cells.height * kUpperCellPx + 2 * margin_px) &
                    whole);
  }
  return MergedBoxes(boxes);
}

}  // namespace tcpcal
