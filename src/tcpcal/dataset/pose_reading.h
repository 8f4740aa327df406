// Other plausible readings of a pose file's numbers than its declared format's: the slips a
// vendor export or a hand-made file commonly makes (a quaternion written x, y, z, w, Euler angles
// in radians or in another order, positions in metres). A calibration whose residuals are far
// beyond its noise model tries each on the same measurements and names the one that fits
// (pipeline/misfit_verdict.h; docs/formats.md, "When the poses do not fit").
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/geometry/rigid3.h"

namespace tcpcal {

struct PoseReading {
  // What the reading assumes the file holds, in the vendor's words: "the quaternion read as x,
  // y, z, w", "A and C exchanged".
  std::string description;
  // The pose file format that reads the file this way, when there is one (then the fix is to
  // declare it); nullopt when the file must be corrected instead (`fix`).
  std::optional<PoseFileFormat> format;
  // How to correct the file when no format reads it this way; empty when `format` is set.
  std::string fix;
  // The pose the declared format read -> the pose this reading gives for the same numbers.
  std::function<Rigid3(const Rigid3&)> reread;
};

// The readings worth trying for a file of `declared`'s format (none for `joints`):
//   abb (CSV, text)    the quaternion as x, y, z, w (abb-xyzw reads it so); positions in metres
//   abb-xyzw           the quaternion as w, x, y, z (abb); positions in metres
//   kuka/fanuc/yaskawa the angles in radians; the first and last angle exchanged; the same
//                      angles composed in the opposite order (R = Rx Ry Rz); positions in metres
//   ur                 the rotation vector in degrees
std::vector<PoseReading> PlausiblePoseReadings(const PoseFileFormat& declared);

// The abb-xyzw reading of a pose whose quaternion was read as w, x, y, z: the same four numbers
// (q1..q4) taken as x, y, z, w. Its own inverse is not: use QuaternionReadAsWxyz for that.
Rigid3 QuaternionReadAsXyzw(const Rigid3& read_as_wxyz);
// The inverse: a pose whose quaternion was read as x, y, z, w, with its numbers taken as w, x,
// y, z.
Rigid3 QuaternionReadAsWxyz(const Rigid3& read_as_xyzw);

}  // namespace tcpcal
