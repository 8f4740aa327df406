// The data a full tool-frame calibration consumes: a tool carrying several targets at
// known positions in its own frame, each seen in both images at each robot pose. The model
// (docs/solvers.md, "Tool frame"): for target k at p_k in the tool frame,
//   p_k_in_sensor_i = sensor_from_base * base_from_flange_i * flange_from_tool * p_k,
// so one target gives the TCP position only, two or more on a line also the line's direction
// (the tool axis), three or more not on a line the whole flange_from_tool.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/tool/tool_target.h"

namespace tcpcal {

// One target's centre in both images at one pose (OpenCV pixel convention).
struct TargetPixels {
  std::string target_id;                               // a ToolTarget::id
  Eigen::Vector2d uv_left = Eigen::Vector2d::Zero();   // px
  Eigen::Vector2d uv_right = Eigen::Vector2d::Zero();  // px
  // Covariance of (u_left, v_left, u_right, v_right), px^2; nullopt: NoiseModel::sigma_px.
  std::optional<Eigen::Matrix4d> covariance_px2;
};

// One robot pose and every target seen at it (a target seen in only one image is left out).
struct ToolPixelSample {
  std::string id;
  Rigid3 base_from_flange;  // as reported by the controller (mm)
  std::optional<PoseKind> kind;
  std::vector<TargetPixels> targets;
};

}  // namespace tcpcal
