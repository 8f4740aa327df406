#include "tcpcal/camera/stereo_geometry.h"

#include <algorithm>
#include <cmath>

#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

// Below this angle the axes are parallel for practical purposes: the closest point would be
// farther away than anything a camera can focus on.
constexpr double kParallelAxesAngleRad = 1e-9;

}  // namespace

std::optional<FieldOfView> FieldOfViewAtDepth(const Camera& camera, double depth_mm) {
  TCPCAL_CHECK_MSG(depth_mm > 0.0, "depth_mm=" << depth_mm);
  if (!camera.HasImageSize()) return std::nullopt;
  // Edge midpoints through the principal point: pixel centres at -0.5 and size - 0.5 are the
  // outer edges of the outermost pixels (OpenCV convention, docs/conventions.md).
  const StatusOr<Eigen::Vector2d> left = camera.Undistort({-0.5, camera.cy});
  const StatusOr<Eigen::Vector2d> right = camera.Undistort({camera.width - 0.5, camera.cy});
  const StatusOr<Eigen::Vector2d> top = camera.Undistort({camera.cx, -0.5});
  const StatusOr<Eigen::Vector2d> bottom = camera.Undistort({camera.cx, camera.height - 0.5});
  if (!left.ok() || !right.ok() || !top.ok() || !bottom.ok()) return std::nullopt;
  FieldOfView fov;
  fov.depth_mm = depth_mm;
  fov.width_mm = (right->x() - left->x()) * depth_mm;
  fov.height_mm = (bottom->y() - top->y()) * depth_mm;
  return fov;
}

StereoGeometry DescribeStereoRig(const StereoRig& rig) {
  StereoGeometry g;
  const Rigid3 left_from_right = rig.right_from_left.Inverse();
  g.right_centre_in_sensor = left_from_right.translation;
  g.baseline_mm = g.right_centre_in_sensor.norm();

  const Eigen::Vector3d left_axis = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d right_axis = left_from_right.rotation * Eigen::Vector3d::UnitZ();
  // atan2 of |cross| and dot is accurate at every angle, acos is not near 0.
  g.optical_axes_angle_rad =
      std::atan2(left_axis.cross(right_axis).norm(), left_axis.dot(right_axis));

  if (g.optical_axes_angle_rad > kParallelAxesAngleRad &&
      g.optical_axes_angle_rad < M_PI - kParallelAxesAngleRad) {
    // Closest points of s * d1 and c + t * d2 (unit d1, d2): the common perpendicular is
    // orthogonal to both, which gives two linear equations in s and t.
    const Eigen::Vector3d w0 = -g.right_centre_in_sensor;
    const double b = left_axis.dot(right_axis);
    const double d = left_axis.dot(w0);
    const double e = right_axis.dot(w0);
    const double denom = 1.0 - b * b;
    const double s = (b * e - d) / denom;
    const double t = (e - b * d) / denom;
    if (s > 0.0 && t > 0.0) {
      OpticalAxesClosestApproach approach;
      approach.distance_along_left_mm = s;
      approach.distance_along_right_mm = t;
      const Eigen::Vector3d on_left = s * left_axis;
      const Eigen::Vector3d on_right = g.right_centre_in_sensor + t * right_axis;
      approach.gap_mm = (on_left - on_right).norm();
      approach.midpoint_in_sensor = 0.5 * (on_left + on_right);
      g.closest_approach = approach;
      g.left_field_of_view = FieldOfViewAtDepth(rig.left, s);
      g.right_field_of_view = FieldOfViewAtDepth(rig.right, t);
    }
  }
  return g;
}

}  // namespace tcpcal
