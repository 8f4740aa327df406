// The measures of a blob's boundary contour that the detector screens its candidates with, in
// one pass over the points: area, perimeter, bounding box and the moments up to second order.
// Each equals its OpenCV function's value bit for bit (cv::contourArea, cv::arcLength closed,
// cv::boundingRect, cv::moments of the polygon): the polygon's sums over integer points are
// integers, exact in 64 bits, and the rest follows OpenCV's formulas in its order of operations.
// Four passes over a cluttered frame's contours cost four times the one.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace tcpcal {

struct ContourShape {
  double area_px2 = 0.0;      // |polygon area| (cv::contourArea)
  double perimeter_px = 0.0;  // closed polygon length (cv::arcLength(contour, true))
  cv::Rect box;               // cv::boundingRect
  // cv::moments' m00, m10, m01 and central mu20, mu11, mu02 (all 0 for a polygon of no area).
  double m00 = 0.0, m10 = 0.0, m01 = 0.0;
  double mu20 = 0.0, mu11 = 0.0, mu02 = 0.0;
};

// The shape of a closed contour of integer points (cv::findContours' output), not empty.
ContourShape ShapeOfContour(const std::vector<cv::Point>& contour);

// The area of the convex hull of integer points inside `box` (their cv::boundingRect), equal
// to cv::contourArea(cv::convexHull(points)) bit for bit: the hull of the points is the hull of
// each row's leftmost and rightmost point, already in order of rows, so Andrew's monotone chain
// needs no sort (linear in the points and the rows, where cv::convexHull sorts them all); the
// area of a polygon of integer vertices is a sum of integers, the same for any exact hull.
double ConvexHullArea(const std::vector<cv::Point>& points, const cv::Rect& box);

}  // namespace tcpcal
