// bench/tool_frame: Monte-Carlo accuracy of the full tool frame. A plain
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
// Part C, the whole pipeline: `tcpcal simulate --tool three-disks --tool-rotation-deg 0,0,30`
// as a library (Simulate() with images, the simulator's default render noise and robot
// repeatability), written to disk and loaded as a user's dataset (LoadImageDataset: detection,
// naming by size, bias correction), then EstimateToolFrame. The bound per trial is the
// Cramer-Rao bound at the truth with the detector's own centre covariances.
//
// Part D, one disk: the same pipeline on the default single 6 mm disk; the tool axis from the
// disk's stereo-resolved normal (calib/normal_axis.h) with the ml calibration's
// sensor_from_base, against the true tool z axis, and its reported sigma.
//
// Usage: tool_frame [--trials N] [--images N] [--quick] [--sigma-px S] [--seed N]
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "tcpcal/calib/recalibration.h"
#include "tcpcal/calib/tcp_deviation.h"
#include "tcpcal/calib/tool_axis_deviation.h"
#include "tcpcal/calib/tool_frame.h"
#include "tcpcal/dataset/dataset_writer.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/pipeline/dataset_calibration.h"
#include "tcpcal/pipeline/image_dataset.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/sim/synthetic_tool_scene.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

struct Args {
  int trials = 200;
  int image_trials = 50;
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
    } else if (k == "--images") {
      a.image_trials = std::atoi(value());
    } else if (k == "--quick") {
      a.trials = 20;
      a.image_trials = 4;
    } else if (k == "--sigma-px") {
      a.sigma_px = std::atof(value());
    } else if (k == "--seed") {
      a.seed = std::strtoull(value(), nullptr, 10);
    } else {
      std::fprintf(stderr,
                   "usage: tool_frame [--trials N] [--images N] [--quick] [--sigma-px S] "
                   "[--seed N]\n");
      std::exit(2);
    }
  }
  if (a.trials < 2 || a.image_trials < 1 || !(a.sigma_px > 0.0)) {
    std::fprintf(stderr, "tool_frame: --trials >= 2, --images >= 1 and --sigma-px > 0\n");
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

void PartC(const Args& args) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("tcpcal_tool_frame_bench_" + std::to_string(::getpid()));
  double sum_tcp = 0, sum_bound_tcp = 0, sum_axis = 0, sum_bound_axis = 0, sum_rep_axis = 0;
  int failed = 0, sightings = 0;
  double seconds = 0;
  for (int t = 0; t < args.image_trials; ++t) {
    SimulationOptions options;
    options.seed = args.seed + t;
    options.cell.markers = ThreeDiskToolTargets();
    options.cell.gt_flange_from_tool =
        Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 6.0, Eigen::Vector3d::UnitZ())),
               kPaperTcpInFlangeMm);
    const StatusOr<SimulatedDataset> sim = Simulate(options);
    if (!sim.ok()) {
      std::printf("| simulation failed: %s |\n", sim.status().ToString().c_str());
      return;
    }
    std::filesystem::remove_all(dir);
    WriteDataset(*sim, dir);
    const auto start = std::chrono::steady_clock::now();
    const ImageDataset dataset = LoadImageDataset(dir);
    const NoiseModel noise = Noise(args.sigma_px);  // robot part; centres carry their own
    const std::vector<ToolPixelSample> samples = dataset.ToolSamples();
    const StatusOr<ToolFrameEstimate> e =
        EstimateToolFrame(dataset.rig, dataset.targets, samples, noise);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const Rigid3& gt_tool = sim->cell.gt_flange_from_tool;
    const StatusOr<Matrix12d> crlb = ToolFrameCramerRaoBound(
        dataset.rig, dataset.targets, samples, sim->cell.gt_sensor_from_base, gt_tool, noise);
    if (!e.ok() || !crlb.ok()) {
      ++failed;
      continue;
    }
    sightings += e->observations;
    sum_tcp += (e->flange_from_tool.translation - gt_tool.translation).squaredNorm();
    sum_bound_tcp += crlb->block<3, 3>(kToolTranslationIndex, kToolTranslationIndex).trace();
    const double axis = ToolAxisAngleDeg(e->flange_from_tool, gt_tool);
    sum_axis += axis * axis;
    const Eigen::Matrix3d phi = crlb->block<3, 3>(kToolRotationIndex, kToolRotationIndex);
    sum_bound_axis += (phi(0, 0) + phi(1, 1)) * kRadToDeg * kRadToDeg;
    sum_rep_axis += e->axis_sigma_deg * e->axis_sigma_deg;
  }
  std::filesystem::remove_all(dir);
  const double n = args.image_trials - failed;
  const double rms_tcp = std::sqrt(sum_tcp / n), bound_tcp = std::sqrt(sum_bound_tcp / n);
  const double rms_axis = std::sqrt(sum_axis / n), bound_axis = std::sqrt(sum_bound_axis / n);
  std::printf("| %d | %.1f | %.5f | %.5f | %.3f | %.5f | %.5f | %.3f | %.5f | %.2f | %d |\n",
              args.image_trials, sightings / std::max(n, 1.0), rms_tcp, bound_tcp,
              rms_tcp / bound_tcp, rms_axis, bound_axis, rms_axis / bound_axis,
              std::sqrt(sum_rep_axis / n), seconds / args.image_trials, failed);
}

void PartD(const Args& args) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("tcpcal_disk_axis_bench_" + std::to_string(::getpid()));
  double sum_sq = 0, sum_rep = 0, sum_scatter = 0;
  int failed = 0;
  for (int t = 0; t < args.image_trials; ++t) {
    SimulationOptions options;
    options.seed = args.seed + 500 + t;
    const StatusOr<SimulatedDataset> sim = Simulate(options);
    if (!sim.ok()) {
      ++failed;
      continue;
    }
    std::filesystem::remove_all(dir);
    WriteDataset(*sim, dir);
    DatasetCalibrationOptions calibration;
    calibration.noise = Noise(args.sigma_px);
    const StatusOr<DatasetCalibration> c = CalibrateDataset(dir, calibration);
    if (!c.ok() || !c->disk_axis || !c->disk_axis->ok()) {
      ++failed;
      continue;
    }
    const NormalAxisEstimate& a = **c->disk_axis;
    const Eigen::Vector3d gt = sim->cell.gt_flange_from_tool.rotation * Eigen::Vector3d::UnitZ();
    const double angle = std::atan2(a.axis_in_flange.cross(gt).norm(), a.axis_in_flange.dot(gt));
    sum_sq += angle * angle * kRadToDeg * kRadToDeg;
    sum_rep += a.sigma_deg * a.sigma_deg;
    sum_scatter += a.scatter_rms_deg * a.scatter_rms_deg;
  }
  std::filesystem::remove_all(dir);
  const double n = args.image_trials - failed;
  std::printf("| %d | %.4f | %.4f | %.4f | %d |\n", args.image_trials, std::sqrt(sum_sq / n),
              std::sqrt(sum_rep / n), std::sqrt(sum_scatter / n), failed);
}

}  // namespace
}  // namespace tcpcal

int main(int argc, char** argv) {
  using namespace tcpcal;
  const Args args = Parse(argc, argv);
  const std::vector<ToolTarget> three = {{.id = "tip", .p_in_tool = Eigen::Vector3d(0, 0, 0)},
                                         {.id = "x", .p_in_tool = Eigen::Vector3d(20, 0, 0)},
                                         {.id = "y", .p_in_tool = Eigen::Vector3d(0, 20, 0)}};
  const std::vector<ToolTarget> sleeve = {{.id = "tip", .p_in_tool = Eigen::Vector3d(0, 0, 0)},
                                          {.id = "back", .p_in_tool = Eigen::Vector3d(0, 0, -20)}};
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
  std::printf(
      "\n## Whole pipeline: rendered images of the three-disk tool (tip 6 mm, 10 mm and "
      "8 mm disks on a 20 mm triangle), tool turned 30 deg about z, simulator defaults\n\n");
  std::printf(
      "| trials | sightings per trial | TCP RMS mm | bound mm | ratio | axis RMS deg | "
      "bound deg | ratio | reported deg | load + solve s | failed |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n");
  PartC(args);
  std::printf(
      "\n## One 6 mm disk: the tool axis from the disk's normal (rendered images, "
      "simulator defaults)\n\n");
  std::printf(
      "| trials | axis RMS error deg | reported sigma deg (RMS) | per-pose scatter deg "
      "(RMS) | failed |\n|---|---|---|---|---|\n");
  PartD(args);
  return 0;
}
