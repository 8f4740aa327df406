#include "tcpcal/tool/tool_target.h"

#include <cmath>

#include "tcpcal/util/check.h"

namespace tcpcal {

const char* TargetTypeName(TargetType type) {
  switch (type) {
    case TargetType::kDisk:
      return "disk";
    case TargetType::kSphere:
      return "sphere";
  }
  return "unknown";
}

void ToolTarget::Check() const {
  TCPCAL_CHECK_MSG(!id.empty(), "a target needs an id");
  TCPCAL_CHECK_MSG(std::isfinite(diameter_mm) && diameter_mm > 0.0, "diameter_mm=" << diameter_mm);
  TCPCAL_CHECK_MSG(p_in_tool.allFinite(), "p_in_tool=" << p_in_tool.transpose());
  TCPCAL_CHECK_MSG(normal_in_tool.allFinite() && normal_in_tool.norm() > 1e-12,
                   "normal_in_tool=" << normal_in_tool.transpose());
}

std::vector<ToolTarget> ThreeDiskToolTargets() {
  ToolTarget tip;
  tip.id = "tip";
  tip.diameter_mm = 6.0;
  // An equilateral triangle of side 20 mm on the tool's +y side: the image's long (u) direction
  // at the default cell, where the paper's +-15 mm translations leave room (the tool x axis is
  // image-vertical there, docs/formats.md).
  const double h = 10.0 * std::sqrt(3.0);
  ToolTarget a = tip;
  a.id = "a";
  a.diameter_mm = 10.0;
  a.p_in_tool = Eigen::Vector3d(10.0, h, 0.0);
  ToolTarget b = tip;
  b.id = "b";
  b.diameter_mm = 8.0;
  b.p_in_tool = Eigen::Vector3d(-10.0, h, 0.0);
  return {tip, a, b};
}

std::vector<ToolTarget> ToolPresetTargets(const std::string& name) {
  if (name == "disk") return {ToolTarget{}};
  if (name == "sphere") {
    ToolTarget sphere;
    sphere.type = TargetType::kSphere;
    sphere.diameter_mm = 10.0;
    return {sphere};
  }
  if (name == "three-disks") return ThreeDiskToolTargets();
  return {};
}

std::string ToolPresetNames() { return "disk, sphere, three-disks"; }

}  // namespace tcpcal
