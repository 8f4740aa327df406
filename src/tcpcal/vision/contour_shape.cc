#include "tcpcal/vision/contour_shape.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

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

}  // namespace tcpcal
