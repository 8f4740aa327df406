// A source of simultaneous left/right frames: the two GigE Vision cameras of a real cell
// (gige_camera.h) or anything else that can be triggered (tests). The capture session and the
// robot link server (capture_session.h, robot_link_server.h) grab through this interface.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "tcpcal/util/status.h"

namespace tcpcal {

struct StereoFrame {
  cv::Mat left;   // CV_8UC1
  cv::Mat right;  // CV_8UC1
  // What happened on the way, e.g. "right: frame 17 incomplete (missing packets), dropped;
  // retried": incomplete frames are never returned, only reported here.
  std::vector<std::string> notes;
};

class StereoFrameSource {
 public:
  virtual ~StereoFrameSource() = default;
  // Triggers both cameras together and returns both frames, or why not (kNotFound: a camera
  // is gone; kNotConverged: no complete frame within the timeouts and retries).
  virtual StatusOr<StereoFrame> Grab() = 0;
  // "left 127.0.0.1 (serial GV01), right ..." for logs.
  virtual std::string Describe() const = 0;
};

}  // namespace tcpcal
