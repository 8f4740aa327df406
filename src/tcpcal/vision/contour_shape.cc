#include "tcpcal/vision/contour_shape.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace tcpcal {

ContourShape ShapeOfContour(const std::vector<cv::Point>& contour) {
  ContourShape shape;
  const size_t n = contour.size();
  if (n == 0) return shape;
  // Twice the signed area, and the moment sums of the polygon (Green's theorem, the terms of
  // OpenCV's contourMoments), each term an integer.
  int64_t a00 = 0, a10 = 0, a01 = 0, a20 = 0, a11 = 0, a02 = 0;
  double perimeter = 0.0;
  int min_x = contour[0].x, max_x = min_x, min_y = contour[0].y, max_y = min_y;
  int64_t x0 = contour[n - 1].x, y0 = contour[n - 1].y;
  for (const cv::Point& p : contour) {
    const int64_t x1 = p.x, y1 = p.y;
    const int64_t dxy = x0 * y1 - x1 * y0;
    const int64_t xs = x0 + x1, ys = y0 + y1;
    a00 += dxy;
    a10 += dxy * xs;
    a01 += dxy * ys;
    a20 += dxy * (x0 * xs + x1 * x1);
    a11 += dxy * (x0 * (ys + y0) + x1 * (ys + y1));
    a02 += dxy * (y0 * ys + y1 * y1);
    // cv::arcLength: the step in floats, its length added in doubles.
    const float dx = static_cast<float>(x1 - x0), dy = static_cast<float>(y1 - y0);
    perimeter += std::sqrt(dx * dx + dy * dy);
    min_x = std::min(min_x, p.x);
    max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y);
    max_y = std::max(max_y, p.y);
    x0 = x1;
    y0 = y1;
  }
  shape.area_px2 = std::abs(static_cast<double>(a00) * 0.5);
  shape.perimeter_px = n > 1 ? perimeter : 0.0;
  shape.box = cv::Rect(min_x, min_y, max_x - min_x + 1, max_y - min_y + 1);
  if (a00 == 0) return shape;
  // OpenCV's scaling (its sign makes the area positive) and completeMomentState.
  const double sign = a00 > 0 ? 1.0 : -1.0;
  shape.m00 = static_cast<double>(a00) * (sign * 0.5);
  shape.m10 = static_cast<double>(a10) * (sign * 0.16666666666666666666666666666667);
  shape.m01 = static_cast<double>(a01) * (sign * 0.16666666666666666666666666666667);
  const double m20 = static_cast<double>(a20) * (sign * 0.083333333333333333333333333333333);
  const double m11 = static_cast<double>(a11) * (sign * 0.041666666666666666666666666666667);
  const double m02 = static_cast<double>(a02) * (sign * 0.083333333333333333333333333333333);
  double cx = 0.0, cy = 0.0;
  if (std::abs(shape.m00) > DBL_EPSILON) {
    const double inv_m00 = 1.0 / shape.m00;
    cx = shape.m10 * inv_m00;
    cy = shape.m01 * inv_m00;
  }
  shape.mu20 = m20 - shape.m10 * cx;
  shape.mu11 = m11 - shape.m10 * cy;
  shape.mu02 = m02 - shape.m01 * cy;
  return shape;
}

double ConvexHullArea(const std::vector<cv::Point>& points, const cv::Rect& box) {
  if (points.empty()) return 0.0;
  // Each row's extreme points, in order of (y, x).
  std::vector<int> left(box.height, std::numeric_limits<int>::max());
  std::vector<int> right(box.height, std::numeric_limits<int>::min());
  for (const cv::Point& p : points) {
    const int row = p.y - box.y;
    left[row] = std::min(left[row], p.x);
    right[row] = std::max(right[row], p.x);
  }
  std::vector<cv::Point> sorted;
  sorted.reserve(2 * box.height);
  for (int row = 0; row < box.height; ++row) {
    if (left[row] > right[row]) continue;
    sorted.emplace_back(left[row], box.y + row);
    if (right[row] != left[row]) sorted.emplace_back(right[row], box.y + row);
  }
  // Andrew's monotone chain: one side of the hull forward, the other backward, each dropping
  // the points that do not turn the same way.
  const auto cross = [](const cv::Point& o, const cv::Point& a, const cv::Point& b) {
    return static_cast<int64_t>(a.x - o.x) * (b.y - o.y) -
           static_cast<int64_t>(a.y - o.y) * (b.x - o.x);
  };
  const size_t n = sorted.size();
  if (n < 3) return 0.0;
  std::vector<cv::Point> hull(2 * n);
  size_t k = 0;
  for (size_t i = 0; i < n; ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], sorted[i]) <= 0) --k;
    hull[k++] = sorted[i];
  }
  for (size_t i = n - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], sorted[i]) <= 0) --k;
    hull[k++] = sorted[i];
  }
  // The last point repeats the first. Twice the signed area, exact in 64 bits.
  int64_t twice_area = 0;
  for (size_t i = 0; i + 1 < k; ++i) {
    twice_area += static_cast<int64_t>(hull[i].x) * hull[i + 1].y -
                  static_cast<int64_t>(hull[i + 1].x) * hull[i].y;
  }
  return std::abs(static_cast<double>(twice_area) * 0.5);
}

}  // namespace tcpcal
