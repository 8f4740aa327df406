#include "tcpcal/sim/synthetic_tool_scene.h"

#include <random>
#include <string>

#include "tcpcal/calib/tool_frame.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/units.h"

namespace tcpcal {

Rigid3 SyntheticFlangeFromTool() {
  return Rigid3::FromRotationVector(Eigen::Vector3d(0.03, -0.02, 0.6),
                                    SyntheticSceneOptions{}.gt_tcp_in_flange);
}

ToolScene SimulateToolScene(const StereoRig& rig, const TcpDesign& design,
                            const std::vector<ToolTarget>& targets,
                            const Rigid3& gt_sensor_from_base, const Rigid3& gt_flange_from_tool,
                            const NoiseModel& noise, std::uint64_t seed) {
  // Zero noise is allowed here (exact scenes), unlike NoiseModel::Check().
  TCPCAL_CHECK(noise.sigma_px >= 0.0 && noise.robot_sigma_mm >= 0.0 &&
               noise.robot_sigma_deg >= 0.0);
  ToolScene scene{gt_sensor_from_base, gt_flange_from_tool, {}};
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  // Drawn into named components first (in order x, y, z): GCC 12 warns of a temporary
  // Vector3d scaled in place as maybe-uninitialized.
  auto gauss3 = [&](double sigma) {
    const double x = unit(rng), y = unit(rng), z = unit(rng);
    return Eigen::Vector3d(sigma * x, sigma * y, sigma * z);
  };
  const StereoRigParams rig_params(rig);
  for (size_t i = 0; i < design.base_from_flange.size(); ++i) {
    const Rigid3& gt_pose = design.base_from_flange[i];
    ToolPixelSample sample;
    sample.id = "p" + std::to_string(i);
    sample.kind = design.kinds[i];
    const Eigen::Vector3d d_rot = gauss3(noise.robot_sigma_deg * kDegToRad);
    const Eigen::Vector3d d_t = gauss3(noise.robot_sigma_mm);
    sample.base_from_flange = Rigid3(Eigen::Quaterniond(ExpSO3(-d_rot) * gt_pose.RotationMatrix()),
                                     gt_pose.translation - d_t);
    for (const ToolTarget& target : targets) {
      Eigen::Vector4d uv;
      TCPCAL_CHECK(PredictTargetPixels(rig_params, gt_pose, gt_sensor_from_base,
                                       gt_flange_from_tool, target.p_in_tool, &uv));
      for (int c = 0; c < 4; ++c) uv(c) += noise.sigma_px * unit(rng);
      sample.targets.push_back({target.id, uv.head<2>(), uv.tail<2>(), std::nullopt});
    }
    scene.samples.push_back(std::move(sample));
  }
  return scene;
}

}  // namespace tcpcal
