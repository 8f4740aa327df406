// A target carried by the tool and seen by the cameras: a flat circular retro-reflective disk (the
// paper's "reflective marker" stuck on the tip, Liu et al. 2015, section 3.1) or a sphere (its
// 10 mm round tip), with its name and where it sits in the tool frame. The one noun for a target
// everywhere: the simulator renders it (sim/renderer.h), dataset.json declares it (`targets`),
// the tool-frame calibration solves for the frame that carries it (calib/tool_frame.h).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "tcpcal/geometry/rigid3.h"

namespace tcpcal {

enum class TargetType {
  kDisk,    // a flat disk, bright on its front side (the side its normal points to) only
  kSphere,  // a uniformly bright sphere: its image is its silhouette
};

// "disk" or "sphere", as dataset.json's `type` names them.
const char* TargetTypeName(TargetType type);

struct ToolTarget {
  // The target's name on the tool (dataset.json `targets[].id`); unique among a tool's targets.
  std::string id = "tip";
  TargetType type = TargetType::kDisk;
  double diameter_mm = 6.0;                                   // disk or sphere diameter
  Eigen::Vector3d p_in_tool = Eigen::Vector3d::Zero();        // mm; the TCP for the default
  Eigen::Vector3d normal_in_tool = Eigen::Vector3d::UnitZ();  // disk normal; unused for spheres
  // CHECKs a non-empty id, diameter > 0 and finite, finite centre, non-zero normal.
  void Check() const;
};

// The three-disk tool: three coplanar disks facing along the tool z axis at the corners
// of an equilateral triangle of side 20 mm, told apart by size: "tip" 6 mm at the TCP (0, 0, 0),
// "a" 10 mm at (10, 10 sqrt 3, 0) mm and "b" 8 mm at (-10, 10 sqrt 3, 0) mm. Diameters differ by
// >= 20 %, above the 15 % the dataset loader needs to name them (docs/vision.md, "Several
// targets"). The triangle lies on the tool's +y side, which the default cell images along u (the
// long side): with the paper's trajectory all three stay in both images for a true tool turned
// about its z axis by -10 to +30 deg (measured; beyond, PlanTrajectory names the pose). The tip
// is first, so a solver that uses only the first target sees the usual TCP disk.
std::vector<ToolTarget> ThreeDiskToolTargets();

// The markers of a named tool: "disk" (one 6 mm disk at the TCP, the default), "sphere" (one
// 10 mm sphere at the TCP) or "three-disks" (ThreeDiskToolTargets). Empty for another name.
std::vector<ToolTarget> ToolPresetTargets(const std::string& name);

// The preset names ToolPresetTargets knows, in order ("disk, sphere, three-disks").
std::string ToolPresetNames();

}  // namespace tcpcal
