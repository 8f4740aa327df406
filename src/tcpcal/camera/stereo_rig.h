// A calibrated stereo pair: left camera (= the sensor frame), right camera and
// right_from_left, OpenCV's x_right = R * x_left + T with T in mm.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "tcpcal/camera/camera.h"
#include "tcpcal/geometry/rigid3.h"

namespace tcpcal {

struct StereoRig {
  std::string name;  // preset name or file it was read from
  Camera left;
  Camera right;
  Rigid3 right_from_left;
  // What the loader had to do to the data, for the user to see (e.g. "R was orthonormal only
  // to 2.3e-06; fitted onto SO(3)").
  std::vector<std::string> notes;
};

}  // namespace tcpcal
