#include "tcpcal/sim/marker.h"

#include <cmath>

namespace tcpcal {

std::vector<Marker> ThreeDiskToolMarkers() {
  Marker tip;
  tip.id = "tip";
  tip.diameter_mm = 6.0;
  // An equilateral triangle of side 20 mm on the tool's +y side: the image's long (u) direction
  // at the default cell, where the paper's +-15 mm translations leave room (the tool x axis is
  // image-vertical there, docs/formats.md).
  const double h = 10.0 * std::sqrt(3.0);
  Marker a = tip;
  a.id = "a";
  a.diameter_mm = 10.0;
  a.center_in_tool = Eigen::Vector3d(10.0, h, 0.0);
  Marker b = tip;
  b.id = "b";
  b.diameter_mm = 8.0;
  b.center_in_tool = Eigen::Vector3d(-10.0, h, 0.0);
  return {tip, a, b};
}

std::vector<Marker> ToolPresetMarkers(const std::string& name) {
  if (name == "disk") return {Marker{}};
  if (name == "sphere") {
    Marker sphere;
    sphere.type = MarkerType::kSphere;
    sphere.diameter_mm = 10.0;
    return {sphere};
  }
  if (name == "three-disks") return ThreeDiskToolMarkers();
  return {};
}

std::string ToolPresetNames() { return "disk, sphere, three-disks"; }

}  // namespace tcpcal
