// Synthetic multi-target scenes for the tool-frame solver's tests and benchmarks: a
// pose design (synthetic_scene.h), a true sensor_from_base and flange_from_tool, targets on the
// tool, and every target's pixels with seeded noise, the robot's reported poses perturbed as
// NoiseModel says. No images: the simulator (sim/) renders those.
#pragma once

#include <cstdint>
#include <vector>

#include "tcpcal/calib/tool_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/sim/synthetic_scene.h"

namespace tcpcal {

struct ToolScene {
  Rigid3 gt_sensor_from_base;
  Rigid3 gt_flange_from_tool;
  std::vector<ToolPixelSample> samples;  // reported poses, noisy pixels of every target
};

// The default tool for the benchmarks: its rotation is generic (no axis of the flange), its
// TCP the synthetic scene's.
Rigid3 SyntheticFlangeFromTool();

// Pixels: exact projections + N(0, noise.sigma_px^2) per coordinate (CHECKs every target is in
// front of both cameras). Reported poses: R_true = Exp(d_rot) R_reported, T_true = T_reported +
// d_t with NoiseModel's robot sigmas. Sample ids "p0", "p1", ...; kinds from the design.
ToolScene SimulateToolScene(const StereoRig& rig, const TcpDesign& design,
                            const std::vector<ToolTarget>& targets,
                            const Rigid3& gt_sensor_from_base, const Rigid3& gt_flange_from_tool,
                            const NoiseModel& noise, std::uint64_t seed);

}  // namespace tcpcal
