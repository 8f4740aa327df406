// bench/functional_accuracy: what a calibrated TCP gives the user of a robot whose kinematic
// model is off. A plain program printing a markdown table (BENCHMARKS.md, "Functional
// accuracy").
//
// One trial: Simulate() the paper's calibration (6 translations, 6 tilts of 25 deg, the IRB 2400
// with kinematic errors of the row's sizes, repeatability 0.02 mm / 0.002 deg), measure the
// target's centres as their exact projections plus 0.03 px of scatter (the detector's on the
// simulated images), calibrate with `paper`, `linear` and `ml` (CalibrateSamples, as `tcpcal
// calibrate --compare`), and then, for each method's TCP and for the physical one, let the
// simulated controller reorient the tool 30 times within 30 deg about that TCP
// (sim/functional_accuracy.h: nominal IK, true FK, no repeatability noise) at the calibration
// region and at a second region 300 mm away along the base's y axis. The table gives per method
// the distance of its TCP from the physical one and the tip's wander (RMS and max of its
// deviation from its mean position), medians over the trials, and how often the calibrated TCP
// wanders less than the physical one.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/calib/tool_frame.h"
#include "tcpcal/pipeline/calibration_methods.h"
#include "tcpcal/pipeline/misfit_verdict.h"
#include "tcpcal/robot/robot_error.h"
#include "tcpcal/sim/functional_accuracy.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/tool/tool_target.h"
#include "tcpcal/util/gaussian_statistics.h"
#include "tcpcal/util/robust_statistics.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

constexpr double kCentreSigmaPx = 0.03;
constexpr double kSecondRegionMm = 300.0;
constexpr TcpMethod kMethods[] = {TcpMethod::kPaper, TcpMethod::kLinear,
                                  TcpMethod::kMaximumLikelihood};

struct Setting {
  double length_mm;
  double angle_deg;
};

// One method's figures in one trial.
struct Figures {
  double distance_mm = 0.0;
  double rms_a_mm = 0.0, max_a_mm = 0.0;  // the calibration region
  double rms_b_mm = 0.0, max_b_mm = 0.0;  // 300 mm away
  bool flagged = false;                   // the misfit test failed (ml)
  bool flagged_at_1_percent = false;      // chi2/dof beyond its 99 % quantile
  // RMS over the poses of the 3-D fit residual |p_measured - p_predicted| (triangulated
  // centres against the estimate's model), mm: a residual statistic to predict the wander by.
  double residual_rms_mm = 0.0;
};

std::string FormatSetting(const Setting& s) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.1f mm / %.2f deg", s.length_mm, s.angle_deg);
  return buffer;
}

// The TCP that minimises the tip's wander RMS over the reorientations about it (what a perfect
// calibration of this robot at this work point would give): Gauss-Newton on the stacked
// deviations from the mean, central differences, from `initial`.
std::optional<Eigen::Vector3d> WanderOptimalTcp(const SimulatedController& robot,
                                                const Rigid3& start, const Joints& seed_q,
                                                const Rigid3& gt_tool,
                                                const VerificationTrajectoryOptions& reorient,
                                                Eigen::Vector3d tcp_mm) {
  constexpr double kStepMm = 1e-3;
  const auto deviations = [&](const Eigen::Vector3d& t) -> std::optional<Eigen::VectorXd> {
    const StatusOr<TipWander> w =
        SimulateTipWander(robot, start, seed_q, Rigid3::Translation(t), gt_tool, reorient);
    if (!w.ok()) return std::nullopt;
    Eigen::VectorXd d(3 * w->poses.size());
    for (size_t j = 0; j < w->poses.size(); ++j)
      d.segment<3>(3 * j) = w->poses[j].deviation_in_sensor_mm;
    return d;
  };
  for (int iteration = 0; iteration < 8; ++iteration) {
    const std::optional<Eigen::VectorXd> r = deviations(tcp_mm);
    if (!r) return std::nullopt;
    Eigen::MatrixXd j(r->size(), 3);
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d step = Eigen::Vector3d::Zero();
      step(c) = kStepMm;
      const std::optional<Eigen::VectorXd> plus = deviations(tcp_mm + step);
      const std::optional<Eigen::VectorXd> minus = deviations(tcp_mm - step);
      if (!plus || !minus) return std::nullopt;
      j.col(c) = (*plus - *minus) / (2.0 * kStepMm);
    }
    const Eigen::Vector3d delta = -(j.transpose() * j).ldlt().solve(j.transpose() * *r);
    tcp_mm += delta;
    if (delta.norm() < 1e-7) break;
  }
  return tcp_mm;
}

// The rows per setting: the three methods on the TCP target, and with a tool of several
// targets its whole frame (EstimateToolFrame, as `tcpcal calibrate` solves such a tool).
constexpr int kToolFrameRow = 3;

struct Trial {
  std::optional<Figures> truth;  // the physical TCP
  std::optional<Figures> method[4];
  std::optional<TcpEstimate> estimate[4];
  std::optional<Eigen::Vector3d> wander_optimal_tcp_mm;  // at the calibration region
  std::optional<TcpEstimate> ml;
  Eigen::Vector3d gt_tcp_mm = Eigen::Vector3d::Zero();
};

// The calibration design (sim/trajectory.h): the paper's 6 + 6 at 25 deg unless told.
struct Design {
  int num_translations = 6;
  int num_orientations = 6;
  double tilt_deg = 25.0;
  bool three_disks = false;  // the tool of `tcpcal simulate --tool three-disks`
};

// Every target's exact projections plus N(0, sigma_px^2) per coordinate, pose by pose.
std::vector<ToolPixelSample> MeasuredTargets(const SimulatedDataset& ds, double sigma_px,
                                             std::mt19937_64& rng) {
  std::vector<ToolPixelSample> samples;
  for (const SimulatedPose& p : ds.poses) {
    ToolPixelSample s{p.id, p.base_from_flange, p.kind, {}};
    for (const SimulatedTargetProjection& t : p.gt_targets) {
      const double a = NormalDraw(rng), b = NormalDraw(rng), c = NormalDraw(rng),
                   d = NormalDraw(rng);
      s.targets.push_back({t.id, t.gt_uv_left + sigma_px * Eigen::Vector2d(a, b),
                           t.gt_uv_right + sigma_px * Eigen::Vector2d(c, d),
                           Eigen::Matrix4d::Identity() * sigma_px * sigma_px});
    }
    samples.push_back(std::move(s));
  }
  return samples;
}

// One row of the misfit-scale table: estimate m of every trial judged by JudgeMisfit.
std::string MisfitScaleRow(const std::string& setting, const char* name,
                           const std::vector<Trial>& all, int m) {
  std::vector<double> factors;
  int beyond = 0, kept = 0;
  double min_share = 1.0, max_share = 0.0;
  for (const Trial& t : all) {
    if (!t.estimate[m] || t.estimate[m]->misfit_factor <= 0.0) continue;
    const MisfitVerdict v = JudgeMisfit(*t.estimate[m], MisfitInputs{});
    factors.push_back(v.factor);
    if (v.factor <= kGrossMisfitFactor) continue;
    ++beyond;
    kept += v.level == MisfitLevel::kModerate ? 1 : 0;
    min_share = std::min(min_share, v.rotation_trend_share);
    max_share = std::max(max_share, v.rotation_trend_share);
  }
  char row[256];
  if (factors.empty()) {
    std::snprintf(row, sizeof(row), "| %s | %s | - | 0 | - | - |\n", setting.c_str(), name);
  } else if (beyond == 0) {
    std::snprintf(row, sizeof(row), "| %s | %s | %.1f; %.1f | 0 / %zu | - | - |\n", setting.c_str(),
                  name, Median(factors), *std::max_element(factors.begin(), factors.end()),
                  factors.size());
  } else {
    std::snprintf(row, sizeof(row), "| %s | %s | %.1f; %.1f | %d / %zu | %d / %d | %.2f - %.2f |\n",
                  setting.c_str(), name, Median(factors),
                  *std::max_element(factors.begin(), factors.end()), beyond, factors.size(), kept,
                  beyond, min_share, max_share);
  }
  return row;
}

Trial RunTrial(const Setting& setting, const Design& design, std::uint64_t seed) {
  Trial t;
  SimulationOptions o;
  o.seed = seed;
  o.trajectory.num_translations = design.num_translations;
  o.trajectory.num_orientations = design.num_orientations;
  o.trajectory.tilt_rad = design.tilt_deg * kDegToRad;
  if (design.three_disks) o.cell.markers = ThreeDiskToolTargets();
  o.render_images = false;
  o.kinematic_errors = setting.length_mm > 0.0 || setting.angle_deg > 0.0;
  o.kinematic_error_sizes.length_sigma_mm = setting.length_mm;
  o.kinematic_error_sizes.twist_sigma_rad = setting.angle_deg * kDegToRad;
  o.kinematic_error_sizes.joint_zero_sigma_rad = setting.angle_deg * kDegToRad;
  const StatusOr<SimulatedDataset> ds = Simulate(o);
  if (!ds.ok()) {
    std::fprintf(stderr, "seed %llu: %s\n", static_cast<unsigned long long>(seed),
                 ds.status().ToString().c_str());
    return t;
  }
  std::mt19937_64 rng(seed * 31337 + 5);
  const std::vector<PixelSample> pixels = MeasuredCentres(*ds, kCentreSigmaPx, rng);
  NoiseModel noise;
  noise.sigma_px = kCentreSigmaPx;
  noise.robot_sigma_mm = o.repeatability.position_sigma_mm;
  noise.robot_sigma_deg = o.repeatability.rotation_sigma_rad * kRadToDeg;
  const std::vector<MethodResult> results =
      CalibrateSamples(ds->cell.rig, pixels, {std::begin(kMethods), std::end(kMethods)}, noise);

  const StatusOr<std::vector<PointSample>> points =
      TriangulatePixelSamples(ds->cell.rig, pixels, noise);
  if (!points.ok()) return t;
  const SimulatedController robot(ds->cell.nominal_robot, SimulatedControllerOptionsOf(o));
  const Rigid3& gt_tool = ds->cell.gt_flange_from_tool;
  const Rigid3 start_a = ds->cell.start_base_from_flange;
  Rigid3 start_b = start_a;
  start_b.translation.y() += kSecondRegionMm;
  const StatusOr<Joints> seed_b = SolveIk(ds->cell.nominal_robot, start_b, ds->cell.start_q_serial);
  if (!seed_b.ok()) return t;
  VerificationTrajectoryOptions reorient;
  reorient.num_poses = 30;
  reorient.max_tilt_rad = 30.0 * kDegToRad;
  const auto figures = [&](const Eigen::Vector3d& tcp_mm) -> std::optional<Figures> {
    const Rigid3 told = Rigid3::Translation(tcp_mm);
    const StatusOr<TipWander> a =
        SimulateTipWander(robot, start_a, ds->cell.start_q_serial, told, gt_tool, reorient);
    const StatusOr<TipWander> b =
        SimulateTipWander(robot, start_b, *seed_b, told, gt_tool, reorient);
    if (!a.ok() || !b.ok()) return std::nullopt;
    return Figures{.distance_mm = (tcp_mm - gt_tool.translation).norm(),
                   .rms_a_mm = a->rms_mm,
                   .max_a_mm = a->max_mm,
                   .rms_b_mm = b->rms_mm,
                   .max_b_mm = b->max_mm};
  };
  t.truth = figures(gt_tool.translation);
  t.gt_tcp_mm = gt_tool.translation;
  t.wander_optimal_tcp_mm = WanderOptimalTcp(robot, start_a, ds->cell.start_q_serial, gt_tool,
                                             reorient, gt_tool.translation);
  if (results[2].estimate.ok()) t.ml = *results[2].estimate;
  for (int m = 0; m < 3; ++m)
    if (results[m].estimate.ok()) t.estimate[m] = *results[m].estimate;
  if (design.three_disks) {
    std::mt19937_64 frame_rng(seed * 31337 + 7);
    const StatusOr<ToolFrameEstimate> frame = EstimateToolFrame(
        ds->cell.rig, ds->cell.markers, MeasuredTargets(*ds, kCentreSigmaPx, frame_rng), noise);
    if (frame.ok()) {
      t.estimate[kToolFrameRow] = AsTcpEstimate(*frame);
    } else {
      std::fprintf(stderr, "seed %llu: tool frame: %s\n", static_cast<unsigned long long>(seed),
                   frame.status().ToString().c_str());
    }
  }
  for (int m = 0; m < 4; ++m) {
    if (!t.estimate[m]) continue;
    const TcpEstimate& e = *t.estimate[m];
    t.method[m] = figures(e.tcp_in_flange);
    if (!t.method[m]) continue;
    t.method[m]->flagged = e.misfit_factor > 0.0;
    t.method[m]->flagged_at_1_percent = e.dof > 0 && ChiSquareCdf(e.chi2, e.dof) > 0.99;
    // The TCP target's triangulated centres against the estimate's model (the tool frame's TCP
    // is that target's position: it sits at the tool origin).
    double sum2 = 0.0;
    for (const PointSample& p : *points) {
      const Eigen::Vector3d predicted = e.sensor_from_base * (p.base_from_flange * e.tcp_in_flange);
      sum2 += (p.p_in_sensor - predicted).squaredNorm();
    }
    t.method[m]->residual_rms_mm = std::sqrt(sum2 / points->size());
  }
  return t;
}

// One robot: the physical and the wander-optimal TCP, and ml's TCP with its sigma against them.
int PrintOne(const Setting& s, const Design& design, std::uint64_t seed) {
  const Trial t = RunTrial(s, design, seed);
  if (!t.ml || !t.wander_optimal_tcp_mm) return 1;
  const Eigen::Vector3d& o = *t.wander_optimal_tcp_mm;
  const Eigen::Vector3d d = t.ml->tcp_in_flange - o;
  std::printf("seed %llu, kinematic errors %s\n", static_cast<unsigned long long>(seed),
              FormatSetting(s).c_str());
  std::printf("physical TCP       [%.4f, %.4f, %.4f] mm, wander RMS %.4f mm\n", t.gt_tcp_mm.x(),
              t.gt_tcp_mm.y(), t.gt_tcp_mm.z(), t.truth ? t.truth->rms_a_mm : 0.0);
  std::printf("wander-optimal TCP [%.4f, %.4f, %.4f] mm\n", o.x(), o.y(), o.z());
  std::printf(
      "ml TCP             [%.4f, %.4f, %.4f] +- [%.4f, %.4f, %.4f] mm, 95 %% radius %.4f mm, "
      "wander RMS %.4f mm\n",
      t.ml->tcp_in_flange.x(), t.ml->tcp_in_flange.y(), t.ml->tcp_in_flange.z(),
      t.ml->tcp_sigma_mm.x(), t.ml->tcp_sigma_mm.y(), t.ml->tcp_sigma_mm.z(),
      t.ml->tcp_95_radius_mm, t.method[2] ? t.method[2]->rms_a_mm : 0.0);
  std::printf("ml - wander-optimal [%.4f, %.4f, %.4f] mm = [%.2f, %.2f, %.2f] sigma, |d| %.4f mm\n",
              d.x(), d.y(), d.z(), d.x() / t.ml->tcp_sigma_mm.x(), d.y() / t.ml->tcp_sigma_mm.y(),
              d.z() / t.ml->tcp_sigma_mm.z(), d.norm());
  return 0;
}

int Main(int argc, char** argv) {
  int trials = 100;
  std::uint64_t first_seed = 1;  // of the first setting; each next one starts 1000 later
  std::optional<std::uint64_t> one_seed;
  Setting one_setting{0.3, 0.03};
  Design design;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--trials" && i + 1 < argc) {
      trials = std::atoi(argv[++i]);
    } else if (arg == "--first-seed" && i + 1 < argc) {
      first_seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (arg == "--seed" && i + 1 < argc) {
      one_seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (arg == "--kinematic-errors" && i + 2 < argc) {
      one_setting.length_mm = std::atof(argv[++i]);
      one_setting.angle_deg = std::atof(argv[++i]);
    } else if (arg == "--translations" && i + 1 < argc) {
      design.num_translations = std::atoi(argv[++i]);
    } else if (arg == "--tilts" && i + 1 < argc) {
      design.num_orientations = std::atoi(argv[++i]);
    } else if (arg == "--tilt-deg" && i + 1 < argc) {
      design.tilt_deg = std::atof(argv[++i]);
    } else if (arg == "--three-disks") {
      design.three_disks = true;
    } else {
      std::fprintf(
          stderr,
          "usage: %s [--trials N] [--first-seed S] [--seed S [--kinematic-errors MM DEG]]\n"
          "          [--translations N] [--tilts M] [--tilt-deg D] [--three-disks]\n",
          argv[0]);
      return 2;
    }
  }
  if (one_seed) return PrintOne(one_setting, design, *one_seed);
  if (trials < 1 || design.num_translations < 0 || design.num_orientations < 3 ||
      !(design.tilt_deg > 0.0 && design.tilt_deg < 90.0)) {
    return 2;
  }
  const Setting settings[] = {{0.0, 0.0}, {0.1, 0.01}, {0.3, 0.03}, {1.0, 0.1}};
  std::printf(
      "%d trials per setting (seeds from %llu, each setting 1000 later); design %d + %d at %.0f "
      "deg (the paper's: 6 + 6 at 25), "
      "centres exact + %.2f px, repeatability 0.02 mm "
      "/ 0.002 deg; wander: 30 reorientations within 30 deg, medians over the trials\n\n",
      trials, static_cast<unsigned long long>(first_seed), design.num_translations,
      design.num_orientations, design.tilt_deg, kCentreSigmaPx);
  std::printf(
      "| kinematic errors | TCP from | solved | distance to physical TCP | wander RMS | wander "
      "max | wander RMS 300 mm away | wander max 300 mm away | wanders less than the physical "
      "TCP (here / 300 mm away) | misfit flagged (ml: its test at 1 %%; the total chi2 alone at p "
      "< 0.01) | 3-D fit residual RMS | "
      "residual / wander RMS | within 1.5 x (all; flagged) | wander-optimal TCP within the 95 %% "
      "radius (ml) |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::string scale_rows;
  for (const Setting& s : settings) {
    std::vector<Trial> all;
    for (int k = 0; k < trials; ++k) all.push_back(RunTrial(s, design, first_seed + k));
    const std::string setting = s.length_mm > 0.0 ? FormatSetting(s) : "off";
    for (int m = 2; m < (design.three_disks ? 4 : 3); ++m)
      scale_rows +=
          MisfitScaleRow(setting, m == kToolFrameRow ? "tool frame (ml, 3 targets)" : "ml", all, m);
    for (int m = -1; m < (design.three_disks ? 4 : 3); ++m) {
      std::vector<double> distance, rms_a, max_a, rms_b, max_b, residual, ratio;
      int within = 0, flagged_within = 0, flagged_1 = 0;
      int better_a = 0, better_b = 0, flagged = 0, compared = 0, covered = 0, optimal = 0;
      for (const Trial& t : all) {
        const std::optional<Figures>& f = m < 0 ? t.truth : t.method[m];
        if (!f) continue;
        distance.push_back(f->distance_mm);
        rms_a.push_back(f->rms_a_mm);
        max_a.push_back(f->max_a_mm);
        rms_b.push_back(f->rms_b_mm);
        max_b.push_back(f->max_b_mm);
        flagged += f->flagged ? 1 : 0;
        residual.push_back(f->residual_rms_mm);
        ratio.push_back(f->residual_rms_mm / f->rms_a_mm);
        const bool close = ratio.back() <= 1.5 && ratio.back() >= 1.0 / 1.5;
        within += close ? 1 : 0;
        flagged_within += close && f->flagged ? 1 : 0;
        flagged_1 += f->flagged_at_1_percent ? 1 : 0;
        if (m >= 2 && t.estimate[m] && t.wander_optimal_tcp_mm) {
          ++optimal;
          const TcpEstimate& e = *t.estimate[m];
          covered +=
              (e.tcp_in_flange - *t.wander_optimal_tcp_mm).norm() <= e.tcp_95_radius_mm ? 1 : 0;
        }
        if (m >= 0 && t.truth) {
          ++compared;
          better_a += f->rms_a_mm < t.truth->rms_a_mm ? 1 : 0;
          better_b += f->rms_b_mm < t.truth->rms_b_mm ? 1 : 0;
        }
      }
      if (distance.empty()) continue;
      const int n = static_cast<int>(distance.size());
      std::printf("| %s | %s | %d / %d | %.4f mm | %.4f mm | %.4f mm | %.4f mm | %.4f mm | ",
                  setting.c_str(),
                  m < 0                ? "physical TCP"
                  : m == kToolFrameRow ? "tool frame (ml, 3 targets)"
                                       : TcpMethodName(kMethods[m]),
                  n, trials, Median(distance), Median(rms_a), Median(max_a), Median(rms_b),
                  Median(max_b));
      if (m < 0) {
        std::printf("- | - | - | - | - | - |\n");
      } else {
        std::printf("%d / %d, %d / %d | %d / %d; %d / %d | %.4f mm | %.3f | %d / %d; %d / %d | ",
                    better_a, compared, better_b, compared, flagged, n, flagged_1, n,
                    Median(residual), Median(ratio), within, n, flagged_within, flagged);
        if (m >= 2) {
          std::printf("%d / %d |\n", covered, optimal);
        } else {
          std::printf("- |\n");
        }
      }
    }
    std::fflush(stdout);
    first_seed += 1000;
  }
  std::printf(
      "\nThe misfit scale (pipeline/misfit_verdict.h, JudgeMisfit without the pose file's other "
      "readings) on the same estimates:\n\n"
      "| kinematic errors | TCP from | misfit factor f (median of the flagged; max) | beyond the "
      "gross limit 25 | of them with a kinematic error's shape (kept, moderate) | their share "
      "in the rotation trend (min - max) |\n|---|---|---|---|---|---|\n%s",
      scale_rows.c_str());
  return 0;
}

}  // namespace
}  // namespace tcpcal

int main(int argc, char** argv) { return tcpcal::Main(argc, argv); }
