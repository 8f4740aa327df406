// bench/verify_tip: does `tcpcal verify` measure the wander the robot produces, and does its
// tolerance test tell a right TCP from a wrong one? A plain program printing a markdown table
// (BENCHMARKS.md, "Verification").
//
// One trial: Simulate() a verification run of the paper-2015 cell (sim/simulation.h with
// `verification`: 8 reorientations within 30 deg about the TCP the controller is told, as
// `tcpcal simulate --verify` writes it) with rendered images, measure the images as `tcpcal
// verify DIR` does (MeasureImageDataset then VerifyTip, pipeline/tip_verification.h: detection,
// the bias correction, triangulation), and compare the measured wander (RMS and max of the
// tip's deviation from its mean position) with the true tip's, from the ground truth. Rows: a
// perfect robot (repeatability 0.02 mm / 0.002 deg only) told its true TCP, the same told a TCP
// 0.5 mm off in a random direction, and robots with kinematic errors told their true TCP.
// --centres measures the exact projections plus 0.03 px of scatter instead of images (fast).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "tcpcal/pipeline/image_dataset.h"
#include "tcpcal/pipeline/pipeline_test_scenes.h"
#include "tcpcal/pipeline/tip_verification.h"
#include "tcpcal/robot/robot_error.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/util/robust_statistics.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

struct Row {
  const char* name;
  double tcp_error_mm;  // the told TCP's distance from the true one, random direction
  double kinematic_mm;  // 0: no kinematic errors
  double kinematic_deg;
};

struct Outcome {
  double true_rms_mm = 0.0, measured_rms_mm = 0.0;
  double true_max_mm = 0.0, measured_max_mm = 0.0;
  bool passed = false;
};

std::optional<Outcome> Trial(const Row& row, std::uint64_t seed, bool centres) {
  std::mt19937_64 rng(seed * 104729 + 17);
  SimulationOptions o;
  o.seed = seed;
  o.render_images = !centres;
  o.verification = VerificationTrajectoryOptions{};
  const Eigen::Vector3d u(NormalDraw(rng), NormalDraw(rng), NormalDraw(rng));
  o.trajectory.nominal_flange_from_tool =
      Rigid3::Translation(kPaperTcpInFlangeMm + row.tcp_error_mm * u.normalized());
  o.kinematic_errors = row.kinematic_mm > 0.0;
  o.kinematic_error_sizes.length_sigma_mm = row.kinematic_mm;
  o.kinematic_error_sizes.twist_sigma_rad = row.kinematic_deg * kDegToRad;
  o.kinematic_error_sizes.joint_zero_sigma_rad = row.kinematic_deg * kDegToRad;
  const StatusOr<SimulatedDataset> ds = Simulate(o);
  if (!ds.ok()) {
    std::fprintf(stderr, "seed %llu: %s\n", static_cast<unsigned long long>(seed),
                 ds.status().ToString().c_str());
    return std::nullopt;
  }
  TipVerificationMeasurements m;
  std::vector<TipPosition> truth;
  for (const SimulatedPose& p : ds->poses)
    truth.push_back({p.id, p.gt_tcp_in_sensor, std::nullopt});
  if (centres) {
    m.pixels = MeasuredCentres(*ds, 0.03, rng);
    m.rig = ds->cell.rig;
  } else {
    ImageDatasetOptions options;
    options.threads = 1;
    m.images = testing::MeasureSimulatedImages(*ds, options);
  }
  const StatusOr<TipVerification> v = VerifyTip(m, {});
  if (!v.ok()) {
    std::fprintf(stderr, "seed %llu: %s\n", static_cast<unsigned long long>(seed),
                 v.status().ToString().c_str());
    return std::nullopt;
  }
  const TipWander gt = MeasureTipWander(truth).value();
  const TipWander& w = v->work_points.front().wander;
  return Outcome{.true_rms_mm = gt.rms_mm,
                 .measured_rms_mm = w.rms_mm,
                 .true_max_mm = gt.max_mm,
                 .measured_max_mm = w.max_mm,
                 .passed = v->passed};
}

int Main(int argc, char** argv) {
  int trials = 100;
  bool centres = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--trials" && i + 1 < argc) {
      trials = std::atoi(argv[++i]);
    } else if (arg == "--centres") {
      centres = true;
    } else {
      std::fprintf(stderr, "usage: %s [--trials N] [--centres]\n", argv[0]);
      return 2;
    }
  }
  if (trials < 1) return 2;
  const Row rows[] = {{"perfect robot, TCP right", 0.0, 0.0, 0.0},
                      {"perfect robot, TCP 0.5 mm off", 0.5, 0.0, 0.0},
                      {"kinematic errors 0.1 mm / 0.01 deg, TCP right", 0.0, 0.1, 0.01},
                      {"kinematic errors 0.3 mm / 0.03 deg, TCP right", 0.0, 0.3, 0.03},
                      {"kinematic errors 1.0 mm / 0.1 deg, TCP right", 0.0, 1.0, 0.1}};
  std::printf("%d trials per row, 8 reorientations within 30 deg, %s, tolerance 0.1 mm\n\n", trials,
              centres ? "exact centres + 0.03 px" : "rendered images measured");
  std::printf(
      "| robot and TCP | trials | true wander RMS (median) | measured RMS (median) | measured / "
      "true RMS (median) | within 10 %% | true max (median) | measured max (median) | PASS |\n"
      "|---|---|---|---|---|---|---|---|---|\n");
  std::uint64_t first_seed = 1;
  for (const Row& row : rows) {
    std::vector<double> true_rms, measured_rms, ratio, true_max, measured_max;
    int passed = 0, within = 0;
    for (int k = 0; k < trials; ++k) {
      const std::optional<Outcome> o = Trial(row, first_seed + k, centres);
      if (!o) continue;
      true_rms.push_back(o->true_rms_mm);
      measured_rms.push_back(o->measured_rms_mm);
      ratio.push_back(o->measured_rms_mm / o->true_rms_mm);
      true_max.push_back(o->true_max_mm);
      measured_max.push_back(o->measured_max_mm);
      within += std::abs(ratio.back() - 1.0) <= 0.10 ? 1 : 0;
      passed += o->passed ? 1 : 0;
    }
    const int n = static_cast<int>(ratio.size());
    if (n == 0) continue;
    std::printf("| %s | %d | %.4f mm | %.4f mm | %.3f | %d / %d | %.4f mm | %.4f mm | %d / %d |\n",
                row.name, n, Median(true_rms), Median(measured_rms), Median(ratio), within, n,
                Median(true_max), Median(measured_max), passed, n);
    std::fflush(stdout);
    first_seed += 1000;
  }
  return 0;
}

}  // namespace
}  // namespace tcpcal

int main(int argc, char** argv) { return tcpcal::Main(argc, argv); }
