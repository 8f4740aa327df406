#include "tcpcal/controller/robot_link.h"

#include <cstdio>
#include <vector>

#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

}  // namespace

std::string FormatRobotLinkHello(int num_poses, PoseConvention convention) {
  TCPCAL_CHECK_MSG(num_poses > 0, "num_poses=" << num_poses);
  return "HELLO " + std::to_string(num_poses) + " " + PoseConventionName(convention) + "\n";
}

std::string FormatRobotLinkPose(int index, const std::string& id, const Rigid3& base_from_flange,
                                PoseConvention convention) {
  TCPCAL_CHECK_MSG(convention == PoseConvention::kAbb || convention == PoseConvention::kUr,
                   "the robot link speaks abb and ur, not " << PoseConventionName(convention));
  const std::vector<double> n = ToVendorPoseNumbers(base_from_flange, convention);
  std::string line = "POSE " + std::to_string(index) + " " + id + " ";
  if (convention == PoseConvention::kAbb) {
    for (int i = 0; i < 3; ++i) line += Fixed(n[i], kRobotLinkPositionDecimals) + " ";
    for (int i = 3; i < 7; ++i) {
      line += Fixed(n[i], kRobotLinkQuaternionDecimals) + (i < 6 ? " " : "");
    }
  } else {
    line += "p[";
    for (int i = 0; i < 6; ++i) line += Fixed(n[i], 6) + (i < 5 ? ", " : "]");
  }
  return line + "\n";
}

}  // namespace tcpcal
