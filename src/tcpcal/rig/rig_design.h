// A stereo rig designed for a working distance and a field of view, before any part is bought
// (`tcpcal rig design`, docs/first-calibration.md section 1): the lens, the target's size in the
// images, the depth of field over the tilts, the baseline and the triangulation sigma it gives.
//
// The model: two identical cameras converging symmetrically on the target, each at distance
// L = sqrt(D^2 + (B/2)^2) from it (D the working distance, B the baseline), its optical axis
// at the half-angle a = atan(B / 2D) from the rig's depth axis.
// - Focal length in px: f_px = N_x * D / W (pinhole; N_x pixels across, W the field of view's
//   width at D). In mm it is the image distance v = f_px * p (p the pixel pitch); the thin lens
//   focused at D has the focal length f = D v / (D + v).
// - Target image diameter: f_px * M / D px (M its diameter). Useful in [kMinUsefulTargetDiameterPx,
//   kMaxUsefulTargetImageFraction * min(N_x, N_y)] (the range `tcpcal plan` holds a design to).
// - Depth of field for a blur circle of c (one or two pixels) at f-number N: with the
//   hyperfocal distance H = f^2 / (N c) + f, sharp from D H / (H + (D - f)) to
//   D H / (H - (D - f)) (infinite when D - f >= H). The tilts need the target's rim, r sin(tilt)
//   either side, plus the travel of the translations along a line of sight; the f-number that
//   holds that at a blur of two pixels is found by bisection (the range grows with N).
// - Diffraction: the Airy disk's diameter 2.44 lambda N, in px.
// - Triangulation: each camera's ray through the centre is uncertain by s_ray = L sigma_px / f_px
//   (mm, perpendicular to the ray). Two rays at +-a to the depth axis give, to first order,
//   across the depth in the plane of the cameras sigma_x = s_ray / (sqrt(2) cos a), along the
//   depth sigma_z = s_ray / (sqrt(2) sin a), and perpendicular to that plane sigma_y =
//   s_ray / sqrt(2) (e.g. Hartley & Zisserman, Multiple View Geometry, 2nd ed., section 12.6).
// Units: mm, px, degrees at the interface.
#pragma once

#include <array>

namespace tcpcal {

// The range of the target's image diameter in which a calibration is worth running. The
// detector refuses a blob smaller than kMinUsefulTargetDiameterPx (min_diameter_px in
// docs/vision.md; 8 px is also the photogrammetric rule for a sub-pixel centre); above
// kMaxUsefulTargetImageFraction of the image's shorter side a tilt pushes its outline out.
inline constexpr double kMinUsefulTargetDiameterPx = 8.0;
inline constexpr double kMaxUsefulTargetImageFraction = 0.5;

// The baseline suggested when none is given, as a fraction of the working distance: the
// paper's rig has 105 mm at 165 mm (0.64); 0.6 converges the axes at 33.4 degrees.
inline constexpr double kSuggestedBaselinePerDistance = 0.6;

struct RigDesignOptions {
  double distance_mm = 0.0;         // working distance D, target to the cameras, > 0
  double fov_mm = 0.0;              // field of view's width at D (along width_px), > 0
  double pixel_um = 5.3;            // pixel pitch, um (the paper's BFLY-PGE-13E4M: 5.3)
  int width_px = 1280;              // pixels across (along the field of view's width)
  int height_px = 1024;             // pixels down
  double target_diameter_mm = 6.0;  // the disk on the tool (the paper's 6 mm)
  double sigma_px = 0.1;            // the centre's sigma per image coordinate, px (plan's)
  double baseline_mm = 0.0;         // 0: kSuggestedBaselinePerDistance * distance_mm
  double f_number = 8.0;            // the aperture the depth of field is computed for, > 0
  double tilt_deg = 25.0;           // the tilts of the calibration (plan's default), [0, 90)
  double travel_mm = 15.0;          // translations' travel along a line of sight, mm (plan's step)
  double wavelength_nm = 550.0;     // for the diffraction blur
  // CHECKs every number finite and in range: sizes, counts, sigma, f-number and wavelength
  // positive, the baseline and the travel non-negative, the tilt in [0, 90).
  void Check() const;
};

struct DepthOfField {
  double blur_px = 0.0;  // the circle of confusion it allows, px
  double near_mm = 0.0;  // sharp from this distance
  double far_mm = 0.0;   // to this one (infinity when beyond the hyperfocal distance)
};

struct RigDesign {
  double focal_px = 0.0;           // f_px
  double image_distance_mm = 0.0;  // v = f_px * pitch: the calibration's focal length in mm
  double lens_focal_mm = 0.0;      // the thin lens focused at D
  double fov_height_mm = 0.0;      // the field of view's height at D
  double target_diameter_px = 0.0;
  double min_target_px = 0.0;  // the useful range of the image diameter
  double max_target_px = 0.0;
  double min_target_mm = 0.0;  // the smallest target in that range at D
  double max_target_mm = 0.0;  // and the largest
  bool target_useful = false;  // target_diameter_px within [min_target_px, max_target_px]
  double baseline_mm = 0.0;
  double convergence_deg = 0.0;                // angle between the optical axes, 2a
  double ray_length_mm = 0.0;                  // L
  std::array<DepthOfField, 2> depth_of_field;  // blur circles of one and of two pixels
  double needed_half_depth_mm = 0.0;           // what the tilts and translations need, +-
  // The smallest f-number whose two-pixel depth of field holds D +- needed_half_depth_mm
  // (bisection in [0.5, 64]; infinity when even f/64 does not).
  double f_number_needed = 0.0;
  double diffraction_px = 0.0;  // Airy disk diameter at f_number
  // Triangulation sigma of the target centre, mm: across the depth in the cameras' plane (x),
  // perpendicular to that plane (y), along the depth (z).
  double sigma_across_mm = 0.0;
  double sigma_vertical_mm = 0.0;
  double sigma_along_mm = 0.0;
};

RigDesign DesignRig(const RigDesignOptions& options);

}  // namespace tcpcal
