#include "plan_output.h"

#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_format.h"
#include "tcpcal/controller/vendor_pose.h"

namespace tcpcal::cli {

nlohmann::ordered_json PlanPosesJson(const CalibrationPlan& plan) {
  nlohmann::ordered_json poses = nlohmann::ordered_json::array();
  for (size_t k = 0; k < plan.poses.size(); ++k) {
    const TrajectoryPose& pose = plan.poses[k];
    poses.push_back({{"id", pose.id},
                     {"kind", PoseKindName(pose.kind)},
                     {"abb", FormatVendorPose(pose.base_from_flange, PoseConvention::kAbb)},
                     {"uv_left", {plan.uv_left[k].x(), plan.uv_left[k].y()}},
                     {"uv_right", {plan.uv_right[k].x(), plan.uv_right[k].y()}}});
  }
  return poses;
}

void PrintPlanPoses(const CalibrationPlan& plan) {
  std::cout << "  id   kind         flange pose (ABB [[x,y,z],[q1,q2,q3,q4]])"
            << "                           left px         right px\n";
  for (size_t k = 0; k < plan.poses.size(); ++k) {
    const TrajectoryPose& pose = plan.poses[k];
    std::string kind = PoseKindName(pose.kind);
    kind.resize(12, ' ');
    std::cout << "  " << pose.id << "  " << kind << " "
              << FormatVendorPose(pose.base_from_flange, PoseConvention::kAbb) << "  ("
              << FormatFixed(plan.uv_left[k].x(), 0) << "," << FormatFixed(plan.uv_left[k].y(), 0)
              << ")  (" << FormatFixed(plan.uv_right[k].x(), 0) << ","
              << FormatFixed(plan.uv_right[k].y(), 0) << ")\n";
  }
}

}  // namespace tcpcal::cli
