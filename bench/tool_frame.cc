// bench/tool_frame: Monte-Carlo accuracy of the full tool frame (issue G acceptance). A plain
// program printing markdown tables (BENCHMARKS.md holds a full run with its command).
//
// Part A, the estimate: the paper's 6 + 6 design, a tool carrying three targets 20 mm apart
// (tip at the TCP, one 20 mm along tool x, one 20 mm along tool y), a generic true tool
// rotation, pixel noise sigma_px on every centre and the simulator's robot repeatability
// (0.02 mm, 0.002 deg per axis). Per trial EstimateToolFrame (calib/tool_frame.h); against the
// truth: the TCP's 3-D RMS error over the bound sqrt(trace(CRLB_T)), the tool z axis's RMS
// angle error (deg) over its bound, and the mean reported sigmas. Also the collinear sleeve
// (tip and a target 20 mm back along the axis): the axis only.
//
// Part B, the after-collision check: a reference calibration (12 poses) per trial, then a
// check from 3 tilt poses of the same tool (unbumped) and of the tool bumped by 0.8 mm along
// flange x and 0.5 deg about tool x: the position test (CombineTcpChecks on the tip target)
// and the axis test (CompareToolAxis on a tool-frame estimate with the cell fixed), each at
// half the significance so that an unchanged tool fails with probability <= 1 % overall, and
// at the tolerances 0.1 mm / 0.1 deg (and 0 / 0: the statistical test alone).
//
// Usage: tool_frame [--trials N] [--quick] [--sigma-px S] [--seed N]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "tcpcal/calib/recalibration.h"
#include "tcpcal/calib/synthetic_tool_scene.h"
#include "tcpcal/calib/tcp_deviation.h"
#include "tcpcal/calib/tool_axis_deviation.h"
#include "tcpcal/calib/tool_frame.h"
#include "tcpcal/geometry/so3.h"

namespace tcpcal {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

struct Args {
  int trials = 200;
  double sigma_px = 0.03;
  std::uint64_t seed = 1000;
};

Args Parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "tool_frame: %s needs a value\n", k.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (k == "--trials") {
      a.trials = std::atoi(value());
    } else if (k == "--quick") {
      a.trials = 20;
    } else if (k == "--sigma-px") {
      a.sigma_px = std::atof(value());
    } else if (k == "--seed") {
      a.seed = std::strtoull(value(), nullptr, 10);
    } else {
      std::fprintf(stderr, "usage: tool_frame [--trials N] [--quick] [--sigma-px S] [--seed N]\n");
      std::exit(2);
    }
  }
  if (a.trials < 2 || !(a.sigma_px > 0.0)) {
    std::fprintf(stderr, "tool_frame: --trials >= 2 and --sigma-px > 0\n");
    std::exit(2);
  }
  return a;
}

const StereoRig& Rig() {
  static const StereoRig rig = StereoRigPreset("paper-2015").value();
  return rig;
}

NoiseModel Noise(double sigma_px) {
  NoiseModel n;
  n.sigma_px = sigma_px;
  n.robot_sigma_mm = 0.02;
  n.robot_sigma_deg = 0.002;
  return n;
}

void PartA(const Args& args, const char* name, const std::vector<ToolTarget>& targets) {
  const NoiseModel noise = Noise(args.sigma_px);
  const TcpDesign design = PaperDesign();
  const Rigid3 gt_cell = SyntheticSensorFromBase(design, SyntheticSceneOptions{});
  const Rigid3 gt_tool = SyntheticFlangeFromTool();
  const ToolScene exact =
      SimulateToolScene(Rig(), design, targets, gt_cell, gt_tool, NoiseModel{}, 0);
  const StatusOr<Matrix12d> crlb =
      ToolFrameCramerRaoBound(Rig(), targets, exact.samples, gt_cell, gt_tool, noise);
  if (!crlb.ok()) {
    std::printf("| %s | bound failed: %s |\n", name, crlb.status().ToString().c_str());
    return;
  }
  const double bound_tcp =
      std::sqrt(crlb->block<3, 3>(kToolTranslationIndex, kToolTranslationIndex).trace());
  // The bound of the axis the targets determine (tool z here for both tools).
  const Eigen::Matrix3d phi = crlb->block<3, 3>(kToolRotationIndex, kToolRotationIndex);
  const double bound_axis = std::sqrt(phi(0, 0) + phi(1, 1)) * kRadToDeg;
  double sum_tcp = 0, sum_axis = 0, sum_rep_tcp = 0, sum_rep_axis = 0;
  int failed = 0, rejected = 0;
  for (int t = 0; t < args.trials; ++t) {
    const ToolScene scene =
        SimulateToolScene(Rig(), design, targets, gt_cell, gt_tool, noise, args.seed + t);
    const StatusOr<ToolFrameEstimate> e = EstimateToolFrame(Rig(), targets, scene.samples, noise);
    if (!e.ok()) {
      ++failed;
      continue;
    }
    rejected += static_cast<int>(e->rejected_poses.size());
    sum_tcp += (e->flange_from_tool.translation - gt_tool.translation).squaredNorm();
    const double axis = ToolAxisAngleDeg(e->flange_from_tool, gt_tool);
    sum_axis += axis * axis;
    sum_rep_tcp += e->tcp_sigma_mm.squaredNorm();
    sum_rep_axis += e->axis_sigma_deg * e->axis_sigma_deg;
  }
  const double n = args.trials - failed;
  const double rms_tcp = std::sqrt(sum_tcp / n), rms_axis = std::sqrt(sum_axis / n);
  std::printf("| %s | %d | %.5f | %.5f | %.3f | %.5f | %.5f | %.5f | %.3f | %.5f | %d | %d |\n",
              name, args.trials, rms_tcp, bound_tcp, rms_tcp / bound_tcp,
              std::sqrt(sum_rep_tcp / n), rms_axis, bound_axis, rms_axis / bound_axis,
              std::sqrt(sum_rep_axis / n), rejected, failed);
}

struct CheckOutcome {
  bool position_failed = false;
  bool axis_failed = false;
  double deviation_mm = 0.0;
  double angle_deg = 0.0;
};

// The check of bench comment B on the 3 tilt poses of a scene, against a reference.
CheckOutcome Check(const ToolScene& scene, const std::vector<ToolTarget>& targets,
                   const ToolFrameEstimate& reference, const NoiseModel& noise, double tolerance_mm,
                   double tolerance_deg) {
  const TcpEstimate ref = AsTcpEstimate(reference);
  const std::vector<ToolPixelSample> poses(scene.samples.begin() + 6, scene.samples.begin() + 9);
  std::vector<TcpCheck> checks;
  std::vector<Rigid3> flanges;
  for (const ToolPixelSample& s : poses) {
    const TargetPixels& tip = s.targets[0];
    const PixelSample pixels{s.id, s.base_from_flange, s.kind, tip.uv_left, tip.uv_right, {}};
    const StatusOr<TcpCheck> c = CheckTcp(Rig(), pixels, ref, noise);
    if (c.ok()) checks.push_back(*c), flanges.push_back(s.base_from_flange);
  }
  CheckOutcome out;
  TcpDeviationOptions position;
  position.tolerance_mm = tolerance_mm;
  position.significance = 0.005;
  const TcpDeviation d = CombineTcpChecks(checks, flanges, ref, position);
  out.position_failed = !d.passed;
  out.deviation_mm = d.deviation_norm_mm;
  ToolFrameOptions options;
  options.known_sensor_from_base = reference.sensor_from_base;
  options.known_sensor_from_base_covariance = reference.covariance.topLeftCorner<6, 6>();
  const StatusOr<ToolFrameEstimate> now = EstimateToolFrame(Rig(), targets, poses, noise, options);
  if (!now.ok()) {
    out.axis_failed = true;  // counted: a check that cannot run is no pass
    return out;
  }
  ToolAxisDeviationOptions axis;
  axis.tolerance_deg = tolerance_deg;
  axis.significance = 0.005;
  const ToolAxisDeviation a = CompareToolAxis(
      now->flange_from_tool, now->flange_from_tool_covariance, reference.flange_from_tool,
      reference.flange_from_tool_covariance, Eigen::Vector3d::UnitZ(), axis);
  out.axis_failed = !a.passed;
  out.angle_deg = a.angle_deg;
  return out;
}

void PartB(const Args& args, const std::vector<ToolTarget>& targets) {
  const NoiseModel noise = Noise(args.sigma_px);
  const TcpDesign design = PaperDesign();
  const Rigid3 gt_cell = SyntheticSensorFromBase(design, SyntheticSceneOptions{});
  const Rigid3 gt_tool = SyntheticFlangeFromTool();
  const Rigid3 bumped(
      Eigen::Quaterniond(gt_tool.RotationMatrix() * ExpSO3(Eigen::Vector3d(0.5 / kRadToDeg, 0, 0))),
      gt_tool.translation + Eigen::Vector3d(0.8, 0, 0));
  for (const auto& [tol_mm, tol_deg] : {std::pair{0.1, 0.1}, std::pair{0.0, 0.0}}) {
    int false_alarms = 0, detections = 0, pos_alarms = 0, axis_alarms = 0, refs_failed = 0;
    double sum_angle = 0, sum_dev = 0;
    for (int t = 0; t < args.trials; ++t) {
      const ToolScene ref_scene =
          SimulateToolScene(Rig(), design, targets, gt_cell, gt_tool, noise, args.seed + 3 * t);
      const StatusOr<ToolFrameEstimate> reference =
          EstimateToolFrame(Rig(), targets, ref_scene.samples, noise);
      if (!reference.ok()) {
        ++refs_failed;
        continue;
      }
      const ToolScene same =
          SimulateToolScene(Rig(), design, targets, gt_cell, gt_tool, noise, args.seed + 3 * t + 1);
      const ToolScene hit =
          SimulateToolScene(Rig(), design, targets, gt_cell, bumped, noise, args.seed + 3 * t + 2);
      const CheckOutcome a = Check(same, targets, *reference, noise, tol_mm, tol_deg);
      const CheckOutcome b = Check(hit, targets, *reference, noise, tol_mm, tol_deg);
      pos_alarms += a.position_failed;
      axis_alarms += a.axis_failed;
      false_alarms += a.position_failed || a.axis_failed;
      detections += b.position_failed || b.axis_failed;
      sum_angle += b.angle_deg;
      sum_dev += b.deviation_mm;
    }
    const int n = args.trials - refs_failed;
    std::printf(
        "| %.1f mm / %.1f deg | %d | %d (%.1f %%; position %d, axis %d) | %d (%.1f %%) | "
        "%.3f mm, %.3f deg | %d |\n",
        tol_mm, tol_deg, n, false_alarms, 100.0 * false_alarms / n, pos_alarms, axis_alarms,
        detections, 100.0 * detections / n, sum_dev / n, sum_angle / n, refs_failed);
  }
}

}  // namespace
}  // namespace tcpcal

int main(int argc, char** argv) {
  using namespace tcpcal;
  const Args args = Parse(argc, argv);
  const std::vector<ToolTarget> three = {{"tip", {0, 0, 0}}, {"x", {20, 0, 0}}, {"y", {0, 20, 0}}};
  const std::vector<ToolTarget> sleeve = {{"tip", {0, 0, 0}}, {"back", {0, 0, -20}}};
  std::printf(
      "## Tool frame (paper-2015, 6 + 6 poses, sigma_px %.3f, robot 0.02 mm / 0.002 deg, "
      "seed %llu)\n\n",
      args.sigma_px, static_cast<unsigned long long>(args.seed));
  std::printf(
      "| tool | trials | TCP RMS mm | bound mm | ratio | reported mm | axis RMS deg | "
      "bound deg | ratio | reported deg | rejected poses | failed |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  PartA(args, "3 targets, 20 mm apart", three);
  PartA(args, "sleeve, 2 targets 20 mm apart (axis only)", sleeve);
  std::printf(
      "\n## After-collision check (3 tilt poses; bump 0.8 mm along flange x, 0.5 deg about "
      "tool x; each test at significance 0.005)\n\n");
  std::printf(
      "| tolerance | trials | false alarms (unbumped) | detections (bumped) | mean "
      "|deviation|, angle (bumped) | reference failed |\n|---|---|---|---|---|---|\n");
  PartB(args, three);
  return 0;
}
