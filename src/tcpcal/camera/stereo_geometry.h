// What a stereo rig sees, derived from its calibration alone: baseline, the angle between the
// optical axes, where those axes pass closest (the natural working distance of a converging
// rig) and each camera's field of view there. For `tcpcal rig show` and for planning.
// Frames: everything is in the sensor (= left camera) frame, lengths in mm, angles in rad.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "tcpcal/camera/stereo_rig.h"

namespace tcpcal {

// The two optical axes (z axes) as lines, left: s * z_left, right: c_right + t * z_right, and
// their common perpendicular (the standard closest-points-of-two-lines solution).
struct OpticalAxesClosestApproach {
  double distance_along_left_mm = 0.0;   // s: depth of the left axis' closest point (z in sensor)
  double distance_along_right_mm = 0.0;  // t: depth of the right axis' closest point
  double gap_mm = 0.0;                   // length of the common perpendicular (0 if they meet)
  Eigen::Vector3d midpoint_in_sensor = Eigen::Vector3d::Zero();  // middle of the perpendicular
};

// The extent of one camera's image on the plane perpendicular to its optical axis at a depth,
// from the undistorted rays of the image's edge midpoints (so distortion is included).
struct FieldOfView {
  double depth_mm = 0.0;   // along the camera's own optical axis
  double width_mm = 0.0;   // between the rays of the left and right edge (u = -0.5, width - 0.5)
  double height_mm = 0.0;  // between the rays of the top and bottom edge
};

struct StereoGeometry {
  double baseline_mm = 0.0;  // distance between the optical centres, |T|
  Eigen::Vector3d right_centre_in_sensor = Eigen::Vector3d::Zero();  // -R^T T
  double optical_axes_angle_rad = 0.0;  // angle between the two optical axes, in [0, pi]
  // nullopt when the axes are parallel to within 1e-9 rad (no finite closest point) or meet
  // behind either camera.
  std::optional<OpticalAxesClosestApproach> closest_approach;
  // Each camera at its own closest-approach depth; nullopt without a closest approach, without
  // an image size, or when an edge pixel cannot be undistorted.
  std::optional<FieldOfView> left_field_of_view;
  std::optional<FieldOfView> right_field_of_view;
};

StereoGeometry DescribeStereoRig(const StereoRig& rig);

// The field of view of `camera` at `depth_mm` (> 0, CHECKed) along its optical axis; nullopt
// when the camera has no image size or an edge midpoint does not undistort.
std::optional<FieldOfView> FieldOfViewAtDepth(const Camera& camera, double depth_mm);

}  // namespace tcpcal
