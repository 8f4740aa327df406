// bench/cluttered_scenes: does the right target get picked in a real-looking cell, and what does
// the clutter cost in accuracy? A plain program, not Google Benchmark: it counts and measures
// errors, and prints markdown tables (BENCHMARKS.md, "Cluttered scenes", holds a run with its
// command).
//
// One trial: Simulate() the paper-2015 cell with seed s, once with the clean scene and once with
// `--scene cluttered` (sim/scene.h: the disk on a dark plate with four screw heads, bolt heads
// and round parts on the tool and the flange, a textured defocused background, glints, a
// saturated glint on the target's rim in a quarter of the poses, uneven lighting; optionally the
// cable across the target), write the dataset folder as `tcpcal simulate` does
// (dataset/dataset_writer.h), and calibrate it as `tcpcal calibrate DIR` does
// (CalibrateDataset, pipeline/dataset_calibration.h: the images decoded from the PNGs, every
// target detected and identified, the `ml` solve with its outlier test). The clean and the
// cluttered trial of a seed share the robot, its noise and the images' noise: they differ only
// in what the cameras see besides the targets.
//
// Per scene: poses used (measured, and not rejected by the final solve), wrong-target picks (a
// used centre more than 1 px from the exact projection of the target's true centre; a centre
// is used when its pose is and the tool frame did not leave its sighting out), the centres over
// 1 px that the solve left out itself (a rejected pose, a sighting left out), the TCP's 3-D RMS
// error against the truth, and for poses whose target was crossed by the cable or touched by the
// rim glint: how many were skipped, and of the used ones how many centres lie within the 3-sigma
// region of their own reported covariance (chi-square with 2 degrees of freedom below 11.83, the
// 2-D counterpart of 3 sigma).
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "tcpcal/dataset/dataset_writer.h"
#include "tcpcal/pipeline/dataset_calibration.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/tool/tool_target.h"
#include "tcpcal/util/number_format.h"

namespace tcpcal {
namespace {

namespace fs = std::filesystem;

// A used centre further than this from the truth is a wrong target (the acceptance rule).
constexpr double kWrongPickPx = 1.0;
// chi-square(2) at P = 0.9973 (the 3-sigma probability of a 1-D Gaussian).
constexpr double kChi2Dof2ThreeSigma = 11.829;

struct Settings {
  int seeds = 100;
  int first_seed = 1;
  int threads = 0;  // 0: one per core
  bool three_disks = false;
  // false: every target-like candidate is refined (StereoTargetOptions::screen_candidates), to
  // compare with the stereo screen's choices.
  bool screen = true;
  double occlusion_fraction = 0.1;
};

// What one scene of one seed gave.
struct Trial {
  bool solved = false;
  std::string failure;
  int poses = 0;
  int poses_used = 0;
  int centres = 0;  // used target centres (both cameras, every target)
  int wrong_picks = 0;
  int caught = 0;  // centres > 1 px off in poses or sightings the final solve left out
  double worst_centre_error_px = 0.0;
  Eigen::Vector3d tcp_error_mm = Eigen::Vector3d::Zero();
  // Poses whose TCP target the cable crossed or the rim glint touched (either camera).
  int disturbed = 0;
  int disturbed_skipped = 0;
  int disturbed_centres = 0;
  int disturbed_within_3_sigma = 0;
  int recovered = 0;               // poses the robot's prediction recovered
  int contradicted = 0;            // first picks the robot's prediction refused
  int resolved = 0;                // ambiguous poses the robot's consistency resolved
  int ties = 0;                    // trials where the consistency search found a tie
  int targets_recovered = 0;       // other targets found at their predicted images
  std::vector<std::string> wrong;  // "seed 7 o03 left tcp: 4.2 px"
};

double Chi2(const Eigen::Vector2d& e, const Eigen::Matrix2d& covariance) {
  const Eigen::Matrix2d c = covariance + 1e-12 * Eigen::Matrix2d::Identity();
  return e.dot(c.inverse() * e);
}

Trial RunTrial(const Settings& settings, int seed, SceneKind scene) {
  SimulationOptions o;
  o.seed = static_cast<std::uint64_t>(seed);
  o.scene.kind = scene;
  if (scene == SceneKind::kCluttered) o.scene.occlusion_fraction = settings.occlusion_fraction;
  if (settings.three_disks) o.cell.markers = ThreeDiskToolTargets();
  Trial trial;
  StatusOr<SimulatedDataset> sim = Simulate(o);
  if (!sim.ok()) {
    trial.failure = "simulate: " + sim.status().ToString();
    return trial;
  }
  const fs::path dir =
      fs::temp_directory_path() / ("tcpcal_cluttered_bench_" + std::to_string(::getpid()) + "_" +
                                   std::to_string(seed) + "_" + SceneKindName(scene));
  fs::remove_all(dir);
  WriteDataset(*sim, dir);
  DatasetCalibrationOptions options;
  options.dataset.threads = 1;  // the bench runs trials in parallel instead
  options.dataset.measurement.screen_candidates = settings.screen;
  options.noise.robot_sigma_mm = 0.02;
  options.noise.robot_sigma_deg = 0.002;
  StatusOr<DatasetCalibration> calibration = CalibrateDataset(dir, options);
  fs::remove_all(dir);
  if (!calibration.ok()) {
    trial.failure = "calibrate: " + calibration.status().ToString();
    return trial;
  }
  const ImageDataset& ds = calibration->dataset;
  trial.recovered = static_cast<int>(calibration->robot_prediction.recovered.size());
  trial.contradicted = static_cast<int>(calibration->robot_prediction.contradicted.size());
  trial.resolved = static_cast<int>(calibration->robot_prediction.resolved.size());
  trial.ties = calibration->robot_prediction.consistency_note.empty() ? 0 : 1;
  trial.targets_recovered =
      static_cast<int>(calibration->robot_prediction.targets_recovered.size());
  trial.poses = static_cast<int>(ds.poses.size());
  const StatusOr<TcpEstimate>& estimate = calibration->results.front().estimate;
  const std::vector<std::string> rejected =
      estimate.ok() ? estimate->rejected_poses : std::vector<std::string>{};
  std::vector<std::pair<std::string, std::string>> left_out;
  if (calibration->tool_frame && calibration->tool_frame->ok())
    left_out = (*calibration->tool_frame)->excluded_sightings;
  auto contains = [](const auto& list, const auto& item) {
    return std::find(list.begin(), list.end(), item) != list.end();
  };
  for (const DatasetPose& pose : ds.poses) {
    const auto truth = std::find_if(sim->poses.begin(), sim->poses.end(),
                                    [&](const SimulatedPose& p) { return p.id == pose.pose.id; });
    if (truth == sim->poses.end()) continue;
    const bool disturbed = truth->scene_left.occluded_fraction > 0.0 ||
                           truth->scene_right.occluded_fraction > 0.0 ||
                           truth->scene_left.rim_glint || truth->scene_right.rim_glint;
    trial.disturbed += disturbed;
    if (!pose.used()) {
      trial.disturbed_skipped += disturbed;
      continue;
    }
    const bool pose_rejected = contains(rejected, pose.pose.id);
    trial.poses_used += !pose_rejected;
    for (size_t t = 0; t < pose.targets.size() && t < truth->gt_targets.size(); ++t) {
      const TargetDetection& target = pose.targets[t];
      const SimulatedTargetProjection& gt = truth->gt_targets[t];
      const bool sighting_left_out =
          pose_rejected || contains(left_out, std::make_pair(pose.pose.id, target.target_id));
      for (int camera = 0; camera < 2; ++camera) {
        const CameraDetection& d = camera == 0 ? target.left : target.right;
        if (!d.found) continue;
        const Eigen::Vector2d e = d.center_px - (camera == 0 ? gt.gt_uv_left : gt.gt_uv_right);
        if (sighting_left_out) {
          trial.caught += e.norm() > kWrongPickPx;
          continue;
        }
        ++trial.centres;
        trial.worst_centre_error_px = std::max(trial.worst_centre_error_px, e.norm());
        if (e.norm() > kWrongPickPx) {
          ++trial.wrong_picks;
          trial.wrong.push_back("seed " + std::to_string(seed) + " " + pose.pose.id + " " +
                                (camera == 0 ? "left " : "right ") + target.target_id + ": " +
                                FormatFixed(e.norm(), 2) + " px");
        }
        if (disturbed && t == 0) {
          ++trial.disturbed_centres;
          trial.disturbed_within_3_sigma += Chi2(e, d.covariance_px2) <= kChi2Dof2ThreeSigma;
        }
      }
    }
  }
  if (!estimate.ok()) {
    trial.failure = "ml: " + estimate.status().ToString();
    return trial;
  }
  trial.solved = true;
  trial.tcp_error_mm = estimate->tcp_in_flange - sim->cell.gt_flange_from_tool.translation;
  return trial;
}

struct Summary {
  int trials = 0;
  int solved = 0;
  int poses = 0;
  int poses_used = 0;
  int centres = 0;
  int wrong_picks = 0;
  int caught = 0;
  double worst_centre_error_px = 0.0;
  double sum_sq_tcp_error = 0.0;
  int disturbed = 0;
  int disturbed_skipped = 0;
  int disturbed_centres = 0;
  int disturbed_within_3_sigma = 0;
  int recovered = 0;
  int contradicted = 0;
  int resolved = 0;
  int ties = 0;
  int targets_recovered = 0;
  std::vector<std::string> failures;
  std::vector<std::string> wrong;

  void Add(int seed, const Trial& t) {
    ++trials;
    poses += t.poses;
    poses_used += t.poses_used;
    centres += t.centres;
    wrong_picks += t.wrong_picks;
    caught += t.caught;
    worst_centre_error_px = std::max(worst_centre_error_px, t.worst_centre_error_px);
    disturbed += t.disturbed;
    disturbed_skipped += t.disturbed_skipped;
    disturbed_centres += t.disturbed_centres;
    disturbed_within_3_sigma += t.disturbed_within_3_sigma;
    recovered += t.recovered;
    contradicted += t.contradicted;
    resolved += t.resolved;
    ties += t.ties;
    targets_recovered += t.targets_recovered;
    wrong.insert(wrong.end(), t.wrong.begin(), t.wrong.end());
    if (t.solved) {
      ++solved;
      sum_sq_tcp_error += t.tcp_error_mm.squaredNorm();
    } else {
      failures.push_back("seed " + std::to_string(seed) + ": " + t.failure);
    }
  }
  double TcpRms() const { return solved > 0 ? std::sqrt(sum_sq_tcp_error / solved) : NAN; }
};

std::string Percent(int part, int whole) {
  return whole > 0 ? FormatFixed(100.0 * part / whole, 1) + " %" : "n/a";
}

void PrintSummary(const char* name, const Summary& s, double clean_rms) {
  std::printf("| %s | %d / %d | %d / %d (%s) | %d of %d | %s | %s | %s |\n", name, s.solved,
              s.trials, s.poses_used, s.poses, Percent(s.poses_used, s.poses).c_str(),
              s.wrong_picks, s.centres, FormatFixed(s.worst_centre_error_px, 3).c_str(),
              FormatFixed(1000.0 * s.TcpRms(), 1).c_str(),
              std::isfinite(clean_rms) ? FormatFixed(s.TcpRms() / clean_rms, 2).c_str() : "1");
}

int Usage(const char* argv0) {
  std::fprintf(stderr,
               "usage: %s [--seeds N] [--first-seed S] [--threads T] [--three-disks]\n"
               "          [--occlusion-fraction F] [--no-screen]\n"
               "Calibrates N seeds of the clean and the cluttered scene (BENCHMARKS.md).\n",
               argv0);
  return 2;
}

int Main(int argc, char** argv) {
  Settings settings;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--seeds" && has_value) {
      settings.seeds = std::atoi(argv[++i]);
    } else if (arg == "--first-seed" && has_value) {
      settings.first_seed = std::atoi(argv[++i]);
    } else if (arg == "--threads" && has_value) {
      settings.threads = std::atoi(argv[++i]);
    } else if (arg == "--occlusion-fraction" && has_value) {
      settings.occlusion_fraction = std::atof(argv[++i]);
    } else if (arg == "--three-disks") {
      settings.three_disks = true;
    } else if (arg == "--no-screen") {
      settings.screen = false;
    } else {
      return Usage(argv[0]);
    }
  }
  if (settings.seeds < 1 || settings.threads < 0 || !(settings.occlusion_fraction >= 0.0) ||
      settings.occlusion_fraction > 1.0)
    return Usage(argv[0]);
  const int threads = settings.threads > 0
                          ? settings.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));

  std::vector<Trial> clean(settings.seeds), cluttered(settings.seeds);
  std::atomic<int> next{0};
  std::vector<std::thread> workers;
  for (int w = 0; w < threads; ++w) {
    workers.emplace_back([&] {
      for (int i = next++; i < settings.seeds; i = next++) {
        const int seed = settings.first_seed + i;
        clean[i] = RunTrial(settings, seed, SceneKind::kClean);
        cluttered[i] = RunTrial(settings, seed, SceneKind::kCluttered);
      }
    });
  }
  for (std::thread& t : workers) t.join();

  Summary clean_summary, cluttered_summary;
  for (int i = 0; i < settings.seeds; ++i) {
    clean_summary.Add(settings.first_seed + i, clean[i]);
    cluttered_summary.Add(settings.first_seed + i, cluttered[i]);
  }
  std::printf(
      "Seeds %d..%d, tool: %s, cable across the target in %s of the cluttered poses\n\n",
      settings.first_seed, settings.first_seed + settings.seeds - 1,
      settings.three_disks ? "three disks" : "one 6 mm disk",
      Percent(static_cast<int>(std::lround(100 * settings.occlusion_fraction)), 100).c_str());
  std::printf(
      "| scene | solved | poses used | wrong picks (> 1 px) of used centres | worst used "
      "centre error, px | TCP 3-D RMS error, um | RMS / clean |\n|---|---|---|---|---|---|---|\n");
  PrintSummary("clean", clean_summary, NAN);
  PrintSummary("cluttered", cluttered_summary, clean_summary.TcpRms());
  const Summary& c = cluttered_summary;
  std::printf(
      "\nCluttered poses whose TCP target the cable crossed or the rim glint touched: %d; "
      "skipped %d; of the %d used centres, %d (%s) within their own 3-sigma region.\n",
      c.disturbed, c.disturbed_skipped, c.disturbed_centres, c.disturbed_within_3_sigma,
      Percent(c.disturbed_within_3_sigma, c.disturbed_centres).c_str());
  std::printf(
      "The robot's prediction (pipeline/robot_prediction.h) recovered %d skipped cluttered poses "
      "and refused %d first picks outside the predicted image.\n",
      c.recovered, c.contradicted);
  std::printf(
      "Centres more than 1 px off that the final solve left out itself (a pose rejected as an "
      "outlier, or a sighting the tool frame left out): %d.\n",
      c.caught);
  std::printf(
      "The robot's consistency across poses (calib/pose_consensus.h) resolved %d ambiguous "
      "cluttered poses; %d trials had a tie or no consensus; other targets found at their "
      "predicted images: %d.\n",
      c.resolved, c.ties, c.targets_recovered);
  for (const Summary* s : {&clean_summary, &cluttered_summary}) {
    for (const std::string& f : s->failures)
      std::printf("failure (%s): %s\n", s == &clean_summary ? "clean" : "cluttered", f.c_str());
    for (const std::string& w : s->wrong) std::printf("wrong pick: %s\n", w.c_str());
  }
  return 0;
}

}  // namespace
}  // namespace tcpcal

int main(int argc, char** argv) { return tcpcal::Main(argc, argv); }
