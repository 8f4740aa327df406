// The live quality of a stereo frame, for `tcpcal capture`'s status line and the robot link's
// accept check: is the target found in each image, where is it relative to the image centre,
// how saturated is the image. The detector is vision/target_detector.h's, on the whole image
// with the camera's lens model.
#pragma once

#include <Eigen/Core>
#include <string>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/capture/stereo_frame_source.h"
#include "tcpcal/vision/target_detector.h"

namespace tcpcal {

struct FrameQualityOptions {
  TargetDetectorOptions detector;
  void Check() const { detector.Check(); }
};

struct ImageQuality {
  bool target_found = false;
  std::string target_message;                           // the detector's reason when not found
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();  // target centre (found)
  double diameter_px = 0.0;                             // major axis (found)
  double offset_from_center_px = 0.0;  // distance of the target from the image centre
  double saturated_fraction = 0.0;     // pixels at 255 over all pixels
};

struct StereoQuality {
  ImageQuality left, right;
  bool both_found() const { return left.target_found && right.target_found; }
  // "left: target (652.1, 530.2) px, 12.3 px off centre, 0.0 % saturated | right: no target
  // (...)" on one line.
  std::string Line() const;
};

// `rig` gives each camera's lens model (nullptr-free: the detector fits undistorted).
// CHECKs CV_8UC1 images and options.Check().
StereoQuality AssessStereoFrame(const StereoFrame& frame, const StereoRig& rig,
                                const FrameQualityOptions& options);

}  // namespace tcpcal
