// What the simulated cameras see besides the targets: nothing (`clean`, the renderer's uniform
// dark background, bit for bit the images of before scenes existed) or a cell as a real sensor
// sees it (`cluttered`): the disk printed on a dark plate screwed to the tool, bolt heads and
// round parts on the tool and the flange, a textured background out of focus, fixtures between
// them, specular glints, uneven lighting and vignetting, and now and then a cable across the disk.
// cluttered_scene.h renders it; docs/formats.md ("truth.json", `scene`) and docs/cli.md
// (`tcpcal simulate --scene`) describe every parameter.
//
// Geometry, all in mm:
//   - the focus plane of each camera is at the depth (camera z) of the true TCP at the start
//     pose, where the cell puts the closest approach of the optical axes (cell.h);
//   - defocus is a thin lens: a point at depth z images as a disk (circle of confusion) of
//     diameter c = (f / N) * f / (z_f - f) * |z - z_f| / z on the sensor, c_px = c * fx / f,
//     with f the focal length, N the f-number, z_f the focus depth. It is rendered as a Gaussian
//     of the same second moment as that uniform disk, sigma = c_px / 4, combined in quadrature
//     with RenderOptions::blur_sigma_px (the lens's own blur, as in clean images);
//   - the background is a plane facing the rig (normal along the bisector of the two optical
//     axes), background_distance_mm behind the TCP's start position.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace tcpcal {

enum class SceneKind {
  kClean,      // markers over RenderOptions::background_dn only (the renderer as it always was)
  kCluttered,  // everything in SceneOptions below
};

// "clean" or "cluttered".
const char* SceneKindName(SceneKind kind);
// The kind of a name; nullopt for another name.
std::optional<SceneKind> SceneKindFromName(const std::string& name);

struct SceneOptions {
  SceneKind kind = SceneKind::kClean;
  // Every field below is used only by kCluttered.

  // Background. An 8-bit grey picture (CV_8UC1) stretched, aspect kept, to cover both cameras'
  // views of the background plane, or, when empty, a procedural one drawn from the seed: smooth
  // blobs at three scales, fixtures (rectangles), edges and cables (lines), round parts (circles)
  // and a fine grain, around background_mean_dn.
  cv::Mat background_image;
  // How truth.json names the background: "procedural" or the picture's file name.
  std::string background_name = "procedural";
  double background_distance_mm = 500.0;  // background plane behind the TCP's start position
  double background_mean_dn = 110.0;      // procedural background: mean level, DN
  double background_contrast_dn = 45.0;   // procedural background: typical swing, DN
  // Fixtures between the tool and the background (fixed in the cell): flat round parts facing
  // the rig, 10-40 mm across, 60-300 mm behind the TCP's start position.
  int background_features = 4;

  // The thin lens of the defocus model (file comment). The paper's cameras have 12 mm lenses.
  double focal_length_mm = 12.0;
  double f_number = 5.6;

  // The plate the first target (the TCP disk) is printed on: a square in the disk's plane,
  // centred on it, sides along the tool's x and y axes, 0.1 mm behind the disk (the print);
  // plate_side_mm = 0 means no plate (and no screws).
  double plate_side_mm = 18.0;
  double plate_dn = 22.0;
  // Four screw heads on the plate, one per corner, centres screw_inset_mm in from both edges:
  // a bright metallic head with a dark hex socket (drawn as a disk of 0.4 x the head).
  double screw_diameter_mm = 2.5;
  double screw_inset_mm = 2.0;
  double screw_dn = 185.0;

  // Round features on the tool around the plate (bolt heads, round parts): tool_features disks
  // facing along the tool z axis, 2-10 mm across, 14-30 mm from the TCP and 5-25 mm behind the
  // disk's plane, levels 45-245 DN; they move with the tool. Behind the plate, the tool body
  // seen end-on: a disk of tool_body_diameter_mm, 25 mm behind the target's plane.
  int tool_features = 6;
  double tool_body_diameter_mm = 34.0;
  double tool_body_dn = 62.0;
  // The robot flange seen behind the tool: its face (a disk of flange_diameter_mm, on the
  // flange plane) with flange_bolts bolt heads of 8 mm on a 63 mm circle (ISO 9409-1-63).
  double flange_diameter_mm = 80.0;
  double flange_dn = 95.0;
  int flange_bolts = 6;

  // Specular glints: glints small bright spots per image, each on the rim of a shiny feature
  // (screws, bolt heads, tool features) at a point drawn for each camera (view-dependent);
  // Gaussian spots of sigma 0.6-1.5 px and peak 150-700 DN added to the image, the first of
  // every image at >= 400 DN, so that it saturates. In rim_glint_fraction of the poses one
  // camera (drawn) also sees a saturated glint centred on the target disk's rim.
  int glints = 3;
  double rim_glint_fraction = 0.25;

  // Lighting: a gain of 1 + illumination_gradient * (linear ramp from -1 to +1 across the image
  // along a direction drawn per camera), times cos(theta)^vignetting_exponent with theta the
  // ray's angle to the optical axis (4: the natural cos^4 falloff).
  double illumination_gradient = 0.3;
  double vignetting_exponent = 4.0;

  // A dark cable (an arc of 40-120 mm radius, cable_width_mm thick, 2 mm in front of the disk's
  // plane) crossing the target disk, its centre line within the disk's radius of the disk's
  // centre, in occlusion_fraction of the poses.
  double occlusion_fraction = 0.0;
  double cable_width_mm = 3.0;
  double cable_dn = 18.0;

  // CHECKs every value is finite and in range (counts >= 0, fractions in [0, 1], sizes > 0,
  // levels in 0..255, a screw that fits in its plate corner, background_image CV_8UC1 or
  // empty).
  void Check() const;
};

}  // namespace tcpcal
