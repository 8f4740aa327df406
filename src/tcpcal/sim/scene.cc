#include "tcpcal/sim/scene.h"

#include <cmath>

#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

bool IsLevel(double dn) { return std::isfinite(dn) && dn >= 0.0 && dn <= 255.0; }
bool IsPositive(double x) { return std::isfinite(x) && x > 0.0; }
bool IsFraction(double x) { return std::isfinite(x) && x >= 0.0 && x <= 1.0; }

}  // namespace

const char* SceneKindName(SceneKind kind) {
  switch (kind) {
    case SceneKind::kClean:
      return "clean";
    case SceneKind::kCluttered:
      return "cluttered";
  }
  return "?";
}

std::optional<SceneKind> SceneKindFromName(const std::string& name) {
  if (name == "clean") return SceneKind::kClean;
  if (name == "cluttered") return SceneKind::kCluttered;
  return std::nullopt;
}

void SceneOptions::Check() const {
  TCPCAL_CHECK_MSG(background_image.empty() || background_image.type() == CV_8UC1,
                   "background_image must be 8-bit grey");
  TCPCAL_CHECK_MSG(IsPositive(background_distance_mm),
                   "background_distance_mm=" << background_distance_mm);
  TCPCAL_CHECK_MSG(IsLevel(background_mean_dn), "background_mean_dn=" << background_mean_dn);
  TCPCAL_CHECK_MSG(IsLevel(background_contrast_dn),
                   "background_contrast_dn=" << background_contrast_dn);
  TCPCAL_CHECK_MSG(background_features >= 0 && background_features <= 100,
                   "background_features=" << background_features);
  TCPCAL_CHECK_MSG(IsPositive(focal_length_mm), "focal_length_mm=" << focal_length_mm);
  TCPCAL_CHECK_MSG(std::isfinite(f_number) && f_number >= 0.5, "f_number=" << f_number);
  TCPCAL_CHECK_MSG(std::isfinite(plate_side_mm) && plate_side_mm >= 0.0,
                   "plate_side_mm=" << plate_side_mm);
  TCPCAL_CHECK_MSG(IsLevel(plate_dn), "plate_dn=" << plate_dn);
  TCPCAL_CHECK_MSG(IsPositive(screw_diameter_mm), "screw_diameter_mm=" << screw_diameter_mm);
  TCPCAL_CHECK_MSG(std::isfinite(screw_inset_mm) && screw_inset_mm >= 0.5 * screw_diameter_mm &&
                       (plate_side_mm == 0.0 || 2.0 * screw_inset_mm < plate_side_mm),
                   "screw_inset_mm=" << screw_inset_mm << " (screw " << screw_diameter_mm
                                     << " mm, plate " << plate_side_mm << " mm)");
  TCPCAL_CHECK_MSG(IsLevel(screw_dn), "screw_dn=" << screw_dn);
  TCPCAL_CHECK_MSG(tool_features >= 0 && tool_features <= 100, "tool_features=" << tool_features);
  TCPCAL_CHECK_MSG(std::isfinite(tool_body_diameter_mm) && tool_body_diameter_mm >= 0.0,
                   "tool_body_diameter_mm=" << tool_body_diameter_mm);
  TCPCAL_CHECK_MSG(IsLevel(tool_body_dn), "tool_body_dn=" << tool_body_dn);
  TCPCAL_CHECK_MSG(std::isfinite(flange_diameter_mm) && flange_diameter_mm >= 0.0,
                   "flange_diameter_mm=" << flange_diameter_mm);
  TCPCAL_CHECK_MSG(IsLevel(flange_dn), "flange_dn=" << flange_dn);
  TCPCAL_CHECK_MSG(flange_bolts >= 0 && flange_bolts <= 24, "flange_bolts=" << flange_bolts);
  TCPCAL_CHECK_MSG(glints >= 0 && glints <= 100, "glints=" << glints);
  TCPCAL_CHECK_MSG(IsFraction(rim_glint_fraction), "rim_glint_fraction=" << rim_glint_fraction);
  TCPCAL_CHECK_MSG(std::isfinite(illumination_gradient) && illumination_gradient >= 0.0 &&
                       illumination_gradient < 1.0,
                   "illumination_gradient=" << illumination_gradient);
  TCPCAL_CHECK_MSG(std::isfinite(vignetting_exponent) && vignetting_exponent >= 0.0,
                   "vignetting_exponent=" << vignetting_exponent);
  TCPCAL_CHECK_MSG(IsFraction(occlusion_fraction), "occlusion_fraction=" << occlusion_fraction);
  TCPCAL_CHECK_MSG(IsPositive(cable_width_mm), "cable_width_mm=" << cable_width_mm);
  TCPCAL_CHECK_MSG(IsLevel(cable_dn), "cable_dn=" << cable_dn);
}

}  // namespace tcpcal
