// bench/gross_outliers: are gross errors in the poses named and left out, and what do they
// cost? A plain program, not Google Benchmark: it counts verdicts and measures errors, and prints
// a markdown table (BENCHMARKS.md, "Gross outliers", holds a run with its command).
//
// One trial (seed s): the paper's design with 6 translations and 6 to 18 tilts (12 to 24 poses),
// centres with 0.05 px noise and the robot with 0.02 mm / 0.002 deg (sim/synthetic_scene.h),
// then 1 to 5 gross errors of the kinds a hand-made pose file or a capture holds:
//   - a pose row's position off by 10 to 500 mm in a random direction (a typo),
//   - a pose row's orientation off by 5 to 90 deg about a random axis (a wrong angle),
//   - two poses' images swapped (both poses then wrong, counted as two).
// `ml` (calib/maximum_likelihood.h, with its robust start and outlier test) solves the corrupted
// poses and, as the reference, the uncorrupted ones of the same trial. Per trial: whether every
// corrupted pose was rejected, whether a good pose was, and the TCP error of both solves.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/calib/robust_start.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/sim/synthetic_scene.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

struct Settings {
  int seeds = 200;
  int first_seed = 1;
};

struct Totals {
  int trials = 0;
  int solved = 0;
  int outliers = 0;
  int outliers_rejected = 0;
  int trials_all_rejected = 0;
  int trials_good_rejected = 0;
  double sum_sq_clean = 0.0;
  double sum_sq_corrupted = 0.0;
  double sum_sq_good_only = 0.0;  // the clean solve on the poses that were not corrupted
  double sum_sq_corrupted_where_good_only = 0.0;  // the trials where that solve exists
  int good_only_solved = 0;
  std::vector<std::string> notes;
};

Eigen::Vector3d RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized();
}

void Trial(int seed, const StereoRig& rig, Totals* totals) {
  std::mt19937_64 rng(static_cast<uint64_t>(seed) * 7919u);
  const int num_poses = 12 + static_cast<int>(rng() % 13);  // 12..24
  PaperDesignOptions design_options;
  design_options.num_tilts = num_poses - 6;
  SyntheticSceneOptions scene_options;
  scene_options.noise.sigma_px = 0.05;
  scene_options.noise.robot_sigma_mm = 0.02;
  scene_options.noise.robot_sigma_deg = 0.002;
  scene_options.seed = static_cast<uint64_t>(seed);
  const SyntheticScene scene = SimulateTcpScene(PaperDesign(design_options), scene_options, &rig);
  const NoiseModel& noise = scene_options.noise;

  std::vector<PixelSample> corrupted = scene.pixels;
  std::vector<int> order(corrupted.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::shuffle(order.begin(), order.end(), rng);
  const int errors = 1 + static_cast<int>(rng() % 5);  // wrong poses
  std::set<std::string> bad;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  size_t next = 0;
  while (static_cast<int>(bad.size()) < errors && next + 1 < order.size()) {
    // An image swap makes two poses wrong: only when two more may be.
    const int kinds = static_cast<int>(bad.size()) + 2 <= errors ? 3 : 2;
    const int kind = static_cast<int>(rng() % kinds);
    PixelSample& s = corrupted[order[next++]];
    if (kind == 0) {
      s.base_from_flange.translation += (10.0 + 490.0 * u(rng)) * RandomUnit(rng);
    } else if (kind == 1) {
      const double angle_rad = (5.0 + 85.0 * u(rng)) * kDegToRad;
      s.base_from_flange =
          Rigid3::FromRotationVector(angle_rad * RandomUnit(rng), Eigen::Vector3d::Zero()) *
          s.base_from_flange;
      // Keep the flange position: the angle alone is wrong.
      s.base_from_flange.translation = scene.pixels[order[next - 1]].base_from_flange.translation;
    } else {
      PixelSample& t = corrupted[order[next++]];
      std::swap(s.uv_left, t.uv_left);
      std::swap(s.uv_right, t.uv_right);
      std::swap(s.covariance_px2, t.covariance_px2);
      bad.insert(t.id);
    }
    bad.insert(s.id);
  }

  ++totals->trials;
  // What the robust start saw, for the notes of a trial that went wrong.
  const auto start_note = [&]() {
    std::vector<PointSample> points;
    std::vector<std::string> ids;
    for (const PixelSample& p : corrupted) {
      ids.push_back(p.id);
      const StatusOr<std::vector<PointSample>> one = TriangulatePixelSamples(rig, {p}, noise);
      if (one.ok()) points.push_back(one->front());
    }
    const RobustStart start = FindRobustStart(ids, points, noise, {});
    std::string bad_ids;
    for (const std::string& id : bad) bad_ids += " " + id;
    std::string excluded;
    for (const std::string& id : start.excluded_ids) excluded += " " + id;
    return std::string(" [robust start: ") + (start.ran ? "ran" : "not run: " + start.why_not) +
           ", excluded" + excluded + "; corrupted" + bad_ids + "]";
  };
  const StatusOr<TcpEstimate> clean = EstimateTcpMaximumLikelihood(rig, scene.pixels, noise);
  const StatusOr<TcpEstimate> ml = EstimateTcpMaximumLikelihood(rig, corrupted, noise);
  if (!clean.ok() || !ml.ok()) {
    totals->notes.push_back("seed " + std::to_string(seed) + ": " +
                            (!ml.ok() ? ml.status().message() : clean.status().message()) +
                            start_note());
    return;
  }
  ++totals->solved;
  const std::set<std::string> rejected(ml->rejected_poses.begin(), ml->rejected_poses.end());
  int caught = 0;
  for (const std::string& id : bad) caught += rejected.count(id) ? 1 : 0;
  int good_rejected = 0;
  for (const std::string& id : rejected) good_rejected += bad.count(id) ? 0 : 1;
  totals->outliers += static_cast<int>(bad.size());
  totals->outliers_rejected += caught;
  if (caught == static_cast<int>(bad.size())) ++totals->trials_all_rejected;
  if (good_rejected > 0) {
    ++totals->trials_good_rejected;
    for (const std::string& w : ml->warnings) {
      for (const std::string& id : rejected)
        if (!bad.count(id) && w.find("pose " + id + " ") != std::string::npos)
          totals->notes.push_back("seed " + std::to_string(seed) + ": " + w);
    }
    totals->notes.push_back("seed " + std::to_string(seed) + ": " + std::to_string(good_rejected) +
                            " good poses rejected of " + std::to_string(num_poses));
  }
  if (caught < static_cast<int>(bad.size())) {
    totals->notes.push_back("seed " + std::to_string(seed) + ": " + std::to_string(caught) +
                            " of " + std::to_string(bad.size()) + " corrupted poses rejected" +
                            start_note());
  }
  totals->sum_sq_clean += (clean->tcp_in_flange - scene.gt_tcp_in_flange).squaredNorm();
  totals->sum_sq_corrupted += (ml->tcp_in_flange - scene.gt_tcp_in_flange).squaredNorm();
  // What an oracle that knew the bad rows would get: the same data without them. Leaving poses
  // out costs accuracy by itself (a third of the tilts gone is sqrt(1.5) in sigma), so this is
  // the fair reference for what the gross errors cost.
  std::vector<PixelSample> good;
  for (const PixelSample& p : scene.pixels)
    if (!bad.count(p.id)) good.push_back(p);
  const StatusOr<TcpEstimate> oracle = EstimateTcpMaximumLikelihood(rig, good, noise);
  if (oracle.ok()) {
    ++totals->good_only_solved;
    totals->sum_sq_good_only += (oracle->tcp_in_flange - scene.gt_tcp_in_flange).squaredNorm();
    totals->sum_sq_corrupted_where_good_only +=
        (ml->tcp_in_flange - scene.gt_tcp_in_flange).squaredNorm();
  }
}

std::string Percent(int a, int b) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %%", b > 0 ? 100.0 * a / b : 0.0);
  return buf;
}

int Main(int argc, char** argv) {
  Settings settings;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds" && i + 1 < argc) {
      settings.seeds = std::atoi(argv[++i]);
    } else if (a == "--first-seed" && i + 1 < argc) {
      settings.first_seed = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: gross_outliers [--seeds N] [--first-seed S]\n");
      return 2;
    }
  }
  const StereoRig rig = *StereoRigPreset("paper-2015");
  Totals t;
  for (int s = settings.first_seed; s < settings.first_seed + settings.seeds; ++s)
    Trial(s, rig, &t);
  const double clean_rms = std::sqrt(t.sum_sq_clean / std::max(t.solved, 1));
  const double corrupted_rms = std::sqrt(t.sum_sq_corrupted / std::max(t.solved, 1));
  const double good_only_rms = std::sqrt(t.sum_sq_good_only / std::max(t.good_only_solved, 1));
  const double corrupted_where_rms =
      std::sqrt(t.sum_sq_corrupted_where_good_only / std::max(t.good_only_solved, 1));
  std::printf(
      "Seeds %d..%d: 12-24 poses, 1-5 gross errors each (10-500 mm, 5-90 deg, image swaps)\n\n",
      settings.first_seed, settings.first_seed + settings.seeds - 1);
  std::printf(
      "| trials | solved | corrupted poses rejected | trials with every one rejected | trials "
      "with a good pose rejected | TCP RMS error, clean, um | with the errors, um | ratio | "
      "clean without the corrupted poses (trials), um | ratio to it |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  std::printf(
      "| %d | %d | %d of %d (%s) | %d (%s) | %d (%s) | %.1f | %.1f | %.2f | %.1f (%d) | %.2f |\n",
      t.trials, t.solved, t.outliers_rejected, t.outliers,
      Percent(t.outliers_rejected, t.outliers).c_str(), t.trials_all_rejected,
      Percent(t.trials_all_rejected, t.solved).c_str(), t.trials_good_rejected,
      Percent(t.trials_good_rejected, t.solved).c_str(), 1000.0 * clean_rms, 1000.0 * corrupted_rms,
      corrupted_rms / clean_rms, 1000.0 * good_only_rms, t.good_only_solved,
      corrupted_where_rms / good_only_rms);
  for (const std::string& n : t.notes) std::printf("\n- %s", n.c_str());
  std::printf("\n");
  return 0;
}

}  // namespace
}  // namespace tcpcal

int main(int argc, char** argv) { return tcpcal::Main(argc, argv); }
