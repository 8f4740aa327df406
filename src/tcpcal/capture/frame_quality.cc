#include "tcpcal/capture/frame_quality.h"

#include <cstdio>
#include <opencv2/core.hpp>

#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

ImageQuality Assess(const cv::Mat& image, const Camera& camera,
                    const FrameQualityOptions& options) {
  TCPCAL_CHECK_MSG(image.type() == CV_8UC1 && !image.empty(), "an 8-bit grey image is needed");
  ImageQuality q;
  q.saturated_fraction =
      static_cast<double>(cv::countNonZero(image == 255)) / static_cast<double>(image.total());
  const StatusOr<CircularTarget> target = DetectCircularTarget(image, &camera, options.detector);
  if (!target.ok()) {
    q.target_message = target.status().message();
    return q;
  }
  q.target_found = true;
  q.center_px = target.value().center_px;
  q.diameter_px = 2.0 * target.value().ellipse.semi_major;
  const Eigen::Vector2d image_center(0.5 * (image.cols - 1), 0.5 * (image.rows - 1));
  q.offset_from_center_px = (q.center_px - image_center).norm();
  return q;
}

std::string Describe(const char* side, const ImageQuality& q) {
  char buffer[160];
  if (q.target_found) {
    std::snprintf(buffer, sizeof(buffer),
                  "%s: target (%.1f, %.1f) px, %.0f px across, %.0f px off centre, %.1f %% "
                  "saturated",
                  side, q.center_px.x(), q.center_px.y(), q.diameter_px, q.offset_from_center_px,
                  100.0 * q.saturated_fraction);
    return buffer;
  }
  std::snprintf(buffer, sizeof(buffer), "%s: NO TARGET, %.1f %% saturated (", side,
                100.0 * q.saturated_fraction);
  return buffer + q.target_message + ")";
}

}  // namespace

std::string StereoQuality::Line() const {
  return Describe("left", left) + " | " + Describe("right", right);
}

StereoQuality AssessStereoFrame(const StereoFrame& frame, const StereoRig& rig,
                                const FrameQualityOptions& options) {
  options.Check();
  StereoQuality q;
  q.left = Assess(frame.left, rig.left, options);
  q.right = Assess(frame.right, rig.right, options);
  return q;
}

}  // namespace tcpcal
