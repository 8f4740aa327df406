#include "tcpcal/vision/contour_shape.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>
#include <random>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/sim/testing/cluttered_view.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

// Every value equals OpenCV's exactly (EXPECT_EQ on doubles): the detector's candidates,
// verdicts and coarse ellipses must not change with the one-pass form.
void ExpectSameAsOpenCv(const std::vector<cv::Point>& contour) {
  const ContourShape shape = ShapeOfContour(contour);
  EXPECT_EQ(shape.area_px2, cv::contourArea(contour));
  EXPECT_EQ(shape.perimeter_px, cv::arcLength(contour, true));
  EXPECT_EQ(shape.box, cv::boundingRect(contour));
  const cv::Moments m = cv::moments(contour);
  EXPECT_EQ(shape.m00, m.m00);
  EXPECT_EQ(shape.m10, m.m10);
  EXPECT_EQ(shape.m01, m.m01);
  EXPECT_EQ(shape.mu20, m.mu20);
  EXPECT_EQ(shape.mu11, m.mu11);
  EXPECT_EQ(shape.mu02, m.mu02);
  std::vector<cv::Point> hull;
  cv::convexHull(contour, hull);
  EXPECT_EQ(ConvexHullArea(contour, shape.box), cv::contourArea(hull));
}

// Every blob boundary and hole of the detector's cluttered test frame at two thresholds:
// thousands of contours of every shape, from single pixels and lines to the 1,100 px
// background, both orientations.
TEST(ContourShapeTest, EqualsOpenCvOnAClutteredFrame) {
  const Camera camera = StereoRigPreset("paper-2015")->left;
  const Eigen::Vector3d p(20.0, -10.0, 165.0);
  const Eigen::Quaterniond q =
      RotationBetween(Eigen::Vector3d::UnitZ(), -p.normalized()) *
      Eigen::Quaterniond(Eigen::AngleAxisd(20.0 * kDegToRad, Eigen::Vector3d::UnitX()));
  const cv::Mat image =
      tcpcal::testing::RenderClutteredView(camera, Rigid3(q, p), {ToolTarget{}}, {}, 1);
  size_t num_contours = 0;
  for (int level : {100, 160}) {
    cv::Mat binary;
    cv::threshold(image, binary, level, 255, cv::THRESH_BINARY);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(binary, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
    for (const auto& contour : contours) ExpectSameAsOpenCv(contour);
    num_contours += contours.size();
  }
  EXPECT_GT(num_contours, 1000u);
}

TEST(ContourShapeTest, DegenerateAndFarContours) {
  ExpectSameAsOpenCv({{5, 7}});
  ExpectSameAsOpenCv({{5, 7}, {6, 8}});
  ExpectSameAsOpenCv({{0, 0}, {1, 0}, {2, 0}, {1, 0}});  // a line: no area
  ExpectSameAsOpenCv({{3, 0}, {3, 1}, {3, 2}, {3, 1}});  // a column: no area
  ExpectSameAsOpenCv({{0, 0}, {1, 1}, {2, 2}, {1, 1}});  // a diagonal: no area
  // A large polygon far from the origin: the integer sums stay exact.
  std::vector<cv::Point> far;
  for (int k = 0; k < 4000; ++k) {
    const double t = 2.0 * M_PI * k / 4000;
    far.emplace_back(static_cast<int>(std::lround(9000 + 700 * std::cos(t))),
                     static_cast<int>(std::lround(7000 + 300 * std::sin(t))));
  }
  ExpectSameAsOpenCv(far);
  std::reverse(far.begin(), far.end());
  ExpectSameAsOpenCv(far);
}

// Point sets that are no contour: scattered points (the hull skips the inner ones and rows with
// no point) and collinear points inside a row.
TEST(ContourShapeTest, ConvexHullAreaOfScatteredPoints) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> coordinate(0, 40);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<cv::Point> points(3 + trial % 30);
    for (cv::Point& p : points) p = cv::Point(coordinate(rng), 2 * coordinate(rng));
    std::vector<cv::Point> hull;
    cv::convexHull(points, hull);
    EXPECT_EQ(ConvexHullArea(points, cv::boundingRect(points)), cv::contourArea(hull));
  }
  const std::vector<cv::Point> row = {{0, 5}, {4, 5}, {9, 5}};
  EXPECT_EQ(ConvexHullArea(row, cv::boundingRect(row)), 0.0);
}

}  // namespace
}  // namespace tcpcal
