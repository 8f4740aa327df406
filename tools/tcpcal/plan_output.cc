#include "plan_output.h"

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>

#include "cli_format.h"
#include "tcpcal/controller/vendor_pose.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/input_error.h"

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

void WritePlanFiles(const std::string& dir,
                    const std::vector<std::pair<std::string, std::string>>& files) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create the folder: " + ec.message());
  for (const auto& [name, contents] : files)
    WriteFileAtomically(std::filesystem::path(dir) / name, contents);
}

int RunPlanVerification(const StereoRig& rig, const std::vector<Rigid3>& starts,
                        const CalibrationPlanOptions& plan_options,
                        const CalibrationProgramRequest& request, const FieldName& flag_of,
                        const std::string& out_dir, bool json) {
  const StatusOr<VerificationProgram> program = PlanVerificationProgram(rig, starts, plan_options);
  if (!program.ok()) throw InputError("plan: " + program.status().message());
  const RobotProgramOptions program_options = ToRobotProgramOptions(
      request, VerificationProgramHeader(request, static_cast<int>(starts.size()), rig.name),
      flag_of);
  std::vector<std::pair<std::string, std::string>> files;
  if (!out_dir.empty()) {
    files = VerificationProgramFiles(*program, program_options);
    WritePlanFiles(out_dir, files);
  }
  const Eigen::Vector3d tcp_mm(request.tcp_mm[0], request.tcp_mm[1], request.tcp_mm[2]);
  if (json) {
    nlohmann::ordered_json j;
    j["rig"] = rig.name;
    j["verify"] = true;
    j["tcp_mm"] = {tcp_mm.x(), tcp_mm.y(), tcp_mm.z()};
    j["work_points"] = nlohmann::ordered_json::array();
    for (const CalibrationPlan& plan : program->work_points)
      j["work_points"].push_back({{"poses", PlanPosesJson(plan)}});
    j["reachability_checked"] = plan_options.robot != nullptr;
    j["files"] = nlohmann::ordered_json::array();
    for (const auto& f : files)
      j["files"].push_back((std::filesystem::path(out_dir) / f.first).string());
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "plan --verify: " << program->rows.size() << " reorientations within "
            << FormatFixed(request.verify_max_deg, 1) << " deg about the TCP " << Vec(tcp_mm, 3)
            << " mm at " << starts.size() << " work point(s), rig " << rig.name
            << (plan_options.robot ? ", reachable by the " + plan_options.robot->name()
                                   : ", reachability not checked")
            << "\n";
  for (const CalibrationPlan& plan : program->work_points) PrintPlanPoses(plan);
  for (const auto& f : files)
    std::cout << "wrote " << (std::filesystem::path(out_dir) / f.first).string() << "\n";
  return 0;
}

}  // namespace tcpcal::cli
