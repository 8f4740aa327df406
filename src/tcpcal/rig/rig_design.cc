#include "tcpcal/rig/rig_design.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tcpcal/util/check.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

bool Positive(double x) { return std::isfinite(x) && x > 0.0; }

// Thin-lens depth of field for a blur circle of `blur_mm` on the sensor.
DepthOfField SharpRange(double distance_mm, double focal_mm, double f_number, double blur_mm,
                        double blur_px) {
  const double hyperfocal_mm = focal_mm * focal_mm / (f_number * blur_mm) + focal_mm;
  const double s = distance_mm - focal_mm;
  DepthOfField dof;
  dof.blur_px = blur_px;
  dof.near_mm = distance_mm * hyperfocal_mm / (hyperfocal_mm + s);
  dof.far_mm = s >= hyperfocal_mm ? std::numeric_limits<double>::infinity()
                                  : distance_mm * hyperfocal_mm / (hyperfocal_mm - s);
  return dof;
}

// Whether the depth of field at `f_number` holds the distance +- half_depth_mm.
bool Holds(double distance_mm, double focal_mm, double f_number, double blur_mm,
           double half_depth_mm) {
  const DepthOfField dof = SharpRange(distance_mm, focal_mm, f_number, blur_mm, 0.0);
  return dof.near_mm <= distance_mm - half_depth_mm && dof.far_mm >= distance_mm + half_depth_mm;
}

double FNumberNeeded(double distance_mm, double focal_mm, double blur_mm, double half_depth_mm) {
  double low = 0.5, high = 64.0;
  if (Holds(distance_mm, focal_mm, low, blur_mm, half_depth_mm)) return low;
  if (!Holds(distance_mm, focal_mm, high, blur_mm, half_depth_mm)) {
    return std::numeric_limits<double>::infinity();
  }
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (low + high);
    (Holds(distance_mm, focal_mm, mid, blur_mm, half_depth_mm) ? high : low) = mid;
  }
  return high;
}

}  // namespace

void RigDesignOptions::Check() const {
  TCPCAL_CHECK_MSG(
      Positive(distance_mm) && Positive(fov_mm) && Positive(pixel_um),
      "distance_mm=" << distance_mm << " fov_mm=" << fov_mm << " pixel_um=" << pixel_um);
  TCPCAL_CHECK_MSG(width_px > 0 && height_px > 0, "pixels " << width_px << "x" << height_px);
  TCPCAL_CHECK_MSG(Positive(target_diameter_mm) && Positive(sigma_px) && Positive(f_number) &&
                       Positive(wavelength_nm),
                   "target_diameter_mm=" << target_diameter_mm << " sigma_px=" << sigma_px
                                         << " f_number=" << f_number
                                         << " wavelength_nm=" << wavelength_nm);
  TCPCAL_CHECK_MSG(std::isfinite(baseline_mm) && baseline_mm >= 0.0 && std::isfinite(travel_mm) &&
                       travel_mm >= 0.0,
                   "baseline_mm=" << baseline_mm << " travel_mm=" << travel_mm);
  TCPCAL_CHECK_MSG(tilt_deg >= 0.0 && tilt_deg < 90.0, "tilt_deg=" << tilt_deg);
}

RigDesign DesignRig(const RigDesignOptions& o) {
  o.Check();
  const double pitch_mm = o.pixel_um * 1e-3;
  const double d = o.distance_mm;
  RigDesign r;
  r.focal_px = o.width_px * d / o.fov_mm;
  r.image_distance_mm = r.focal_px * pitch_mm;
  r.lens_focal_mm = d * r.image_distance_mm / (d + r.image_distance_mm);
  r.fov_height_mm = o.height_px * d / r.focal_px;

  r.target_diameter_px = r.focal_px * o.target_diameter_mm / d;
  r.min_target_px = kMinUsefulTargetDiameterPx;
  r.max_target_px = kMaxUsefulTargetImageFraction * std::min(o.width_px, o.height_px);
  r.min_target_mm = r.min_target_px * d / r.focal_px;
  r.max_target_mm = r.max_target_px * d / r.focal_px;
  r.target_useful =
      r.target_diameter_px >= r.min_target_px && r.target_diameter_px <= r.max_target_px;

  r.baseline_mm = o.baseline_mm > 0.0 ? o.baseline_mm : kSuggestedBaselinePerDistance * d;
  const double half_angle_rad = std::atan(0.5 * r.baseline_mm / d);
  r.convergence_deg = 2.0 * half_angle_rad * kRadToDeg;
  r.ray_length_mm = std::hypot(d, 0.5 * r.baseline_mm);

  for (int k = 0; k < 2; ++k) {
    const double blur_px = k + 1.0;
    r.depth_of_field[k] = SharpRange(d, r.lens_focal_mm, o.f_number, blur_px * pitch_mm, blur_px);
  }
  r.needed_half_depth_mm =
      0.5 * o.target_diameter_mm * std::sin(o.tilt_deg * kDegToRad) + o.travel_mm;
  r.f_number_needed = FNumberNeeded(d, r.lens_focal_mm, 2.0 * pitch_mm, r.needed_half_depth_mm);
  r.diffraction_px = 2.44 * o.wavelength_nm * 1e-6 * o.f_number / pitch_mm;

  const double ray_sigma_mm = r.ray_length_mm * o.sigma_px / r.focal_px;
  r.sigma_across_mm = ray_sigma_mm / (std::sqrt(2.0) * std::cos(half_angle_rad));
  r.sigma_vertical_mm = ray_sigma_mm / std::sqrt(2.0);
  r.sigma_along_mm = ray_sigma_mm / (std::sqrt(2.0) * std::sin(half_angle_rad));
  return r;
}

}  // namespace tcpcal
