// Targets carried by the tool and seen by the cameras: a flat circular retro-reflective disk (the
// paper's "reflective marker" stuck on the tip, Liu et al. 2015, section 3.1) or a sphere (its
// 10 mm round tip). Geometry only; renderer.h turns them into images.
#pragma once

#include <Eigen/Core>

#include "tcpcal/geometry/rigid3.h"

namespace tcpcal {

enum class MarkerType {
  kDisk,    // a flat disk, bright on its front side (the side its normal points to) only
  kSphere,  // a uniformly bright sphere: its image is its silhouette
};

struct Marker {
  MarkerType type = MarkerType::kDisk;
  double diameter_mm = 6.0;                                   // disk or sphere diameter
  Eigen::Vector3d center_in_tool = Eigen::Vector3d::Zero();   // mm; the TCP for the default
  Eigen::Vector3d normal_in_tool = Eigen::Vector3d::UnitZ();  // disk normal; unused for spheres
  // CHECKs diameter > 0 and finite, finite centre, non-zero normal.
  void Check() const;
};

// A marker and where its tool is in a camera: p_in_camera = camera_from_tool * p_in_tool.
struct MarkerView {
  Marker marker;
  Rigid3 camera_from_tool;
};

}  // namespace tcpcal
