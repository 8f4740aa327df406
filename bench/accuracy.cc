// bench/accuracy: Monte-Carlo accuracy of the whole pipeline against ground truth and the
// Cramer-Rao bound. A plain program, not Google Benchmark: it measures errors, not
// time, and prints markdown tables (BENCHMARKS.md holds a full run with its command).
//
// One trial of one setting: Simulate() the paper-2015 cell with images (sim/simulation.h) ->
// detect the target in every image and correct its perspective bias, exactly as
// LoadImageDataset does (pipeline/image_dataset.h) but on the in-memory images, so that no PNGs
// are written -> solve with `paper`, `linear`, `ml`, and `ml` on the raw (uncorrected) ellipse
// centres, all on the same images. Trial t of every setting uses seed + t (common random
// numbers: settings differ only in what the sweep changes).
//
// Per method and setting: TCP 3-D RMS error against the truth, the mean error vector (bias),
// the mean reported 3-D sigma sqrt(trace(tcp covariance)) against the empirical one
// sqrt(trace(sample covariance of the estimates)), the bound sqrt(trace(CRLB_Pe)) and the
// ratio RMS error / bound. The bound is CramerRaoBound() at the truth, for the commanded design
// (the controller's reports, which do not depend on the seed), the setting's robot noise and an
// isotropic centre noise equal to the measured RMS per-coordinate error of the corrected
// centres against the exact projections, pooled over all trials of the setting.
//
// Also the paper's repeatability metric (Table 1: sum over runs 2..10 of |Pe_1 - Pe_k|^2 / 9,
// mm^2), on consecutive groups of 10 trials of the baseline setting, and the contact (pivot)
// method of its Table 2 with simulated touch-up misalignment.
#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <limits>
#include <list>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tcpcal/calib/cramer_rao_bound.h"
#include "tcpcal/calib/linear_method.h"
#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/calib/paper_method.h"
#include "tcpcal/calib/pivot_calibration.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/robot/robot_error.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/util/number_format.h"
#include "tcpcal/util/units.h"
#include "tcpcal/vision/stereo_target_measurement.h"

namespace tcpcal {
namespace {

// The simulator's default repeatability is 0.02 mm and 0.002 deg per axis; the robot-noise
// sweep scales both together (a robot twice as repeatable in position is in rotation too).
constexpr double kRobotDegPerMm = 0.002 / 0.02;

enum Method { kPaperMethod, kLinearMethod, kMlMethod, kMlRawMethod, kNumMethods };
const char* kMethodNames[kNumMethods] = {"paper", "linear", "ml", "ml (raw centres)"};

struct Flags {
  int trials = 100;
  bool trials_given = false;
  bool quick = false;
  std::uint64_t seed = 1;
  std::string table = "all";
  int threads = 1;
};

// One setting of a sweep: the simulation and the noise model the solvers are told.
struct Setting {
  std::string label;  // the swept value, e.g. "2 DN"
  SimulationOptions sim;
  double robot_sigma_mm = 0.02;
};

struct MethodTrial {
  bool ok = false;
  std::string failure;                                 // the solver's message when !ok
  Eigen::Vector3d error_mm = Eigen::Vector3d::Zero();  // estimate - truth
  double reported_sigma_mm = 0.0;                      // sqrt(trace(tcp covariance))
};

struct Trial {
  bool simulated = false;
  std::string failure;
  MethodTrial methods[kNumMethods];
  // Sums over the detected centres of squared per-coordinate errors (px^2), and their count.
  double corrected_sq_px2 = 0.0;
  double raw_sq_px2 = 0.0;
  int num_coordinates = 0;
  int skipped_poses = 0;
};

struct StereoCentres {
  Eigen::Vector2d raw_left, raw_right, corrected_left, corrected_right;
  Eigen::Matrix4d covariance_px2 = Eigen::Matrix4d::Zero();
};

// What LoadImageDataset does for one pose, on the in-memory images: MeasureStereoTargets
// (vision/stereo_target_measurement.h: detection, identification, the stereo check and the
// perspective-bias correction), keeping the raw ellipse centres beside the corrected ones.
std::optional<StereoCentres> DetectPose(const StereoRig& rig, const ToolTarget& marker,
                                        const cv::Mat& left, const cv::Mat& right) {
  const StereoTargetMeasurement m =
      MeasureStereoTargets(left, right, rig, {marker}, StereoTargetOptions{}, "pose");
  if (!m.used() || !m.targets.front().used()) return std::nullopt;
  const TargetDetection& t = m.targets.front();
  StereoCentres c;
  c.raw_left = t.left.raw_center_px;
  c.raw_right = t.right.raw_center_px;
  c.corrected_left = t.left.center_px;
  c.corrected_right = t.right.center_px;
  c.covariance_px2.topLeftCorner<2, 2>() = t.left.covariance_px2;
  c.covariance_px2.bottomRightCorner<2, 2>() = t.right.covariance_px2;
  return c;
}

NoiseModel SolverNoise(const Setting& s) {
  NoiseModel noise;
  noise.sigma_px = 0.05;  // unused: every sample carries the detector's covariance
  noise.robot_sigma_mm = s.robot_sigma_mm;
  noise.robot_sigma_deg = s.robot_sigma_mm * kRobotDegPerMm;
  return noise;
}

MethodTrial Score(const StatusOr<TcpEstimate>& estimate, const Eigen::Vector3d& gt_tcp) {
  MethodTrial m;
  if (!estimate.ok()) {
    m.failure = estimate.status().message();
    return m;
  }
  m.ok = true;
  m.error_mm = estimate->tcp_in_flange - gt_tcp;
  m.reported_sigma_mm = std::sqrt(estimate->tcp_covariance_mm2.trace());
  return m;
}

Trial RunTrial(const Setting& setting, std::uint64_t seed) {
  Trial trial;
  SimulationOptions sim = setting.sim;
  sim.seed = seed;
  StatusOr<SimulatedDataset> ds = Simulate(sim);
  if (!ds.ok()) {
    trial.failure = ds.status().message();
    return trial;
  }
  trial.simulated = true;
  const StereoRig& rig = ds->cell.rig;
  const ToolTarget& marker = ds->cell.markers.front();
  std::vector<PixelSample> corrected, raw;
  for (const SimulatedPose& p : ds->poses) {
    const auto c = DetectPose(rig, marker, p.left_image, p.right_image);
    if (!c) {
      ++trial.skipped_poses;
      continue;
    }
    PixelSample s;
    s.id = p.id;
    s.base_from_flange = p.base_from_flange;
    s.kind = p.kind;
    s.covariance_px2 = c->covariance_px2;
    s.uv_left = c->corrected_left;
    s.uv_right = c->corrected_right;
    corrected.push_back(s);
    s.uv_left = c->raw_left;
    s.uv_right = c->raw_right;
    raw.push_back(s);
    trial.corrected_sq_px2 += (c->corrected_left - p.gt_uv_left).squaredNorm() +
                              (c->corrected_right - p.gt_uv_right).squaredNorm();
    trial.raw_sq_px2 +=
        (c->raw_left - p.gt_uv_left).squaredNorm() + (c->raw_right - p.gt_uv_right).squaredNorm();
    trial.num_coordinates += 4;
  }
  const NoiseModel noise = SolverNoise(setting);
  const Eigen::Vector3d gt_tcp = ds->cell.gt_flange_from_tool.translation;
  trial.methods[kPaperMethod] = Score(EstimateTcpPaper(rig, corrected, noise), gt_tcp);
  trial.methods[kLinearMethod] = Score(EstimateTcpLinear(rig, corrected, noise), gt_tcp);
  trial.methods[kMlMethod] = Score(EstimateTcpMaximumLikelihood(rig, corrected, noise), gt_tcp);
  trial.methods[kMlRawMethod] = Score(EstimateTcpMaximumLikelihood(rig, raw, noise), gt_tcp);
  return trial;
}

// Runs `count` jobs on up to `threads` threads; job i writes only its own slot.
void ParallelFor(int count, int threads, const std::function<void(int)>& job) {
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int i = next++; i < count; i = next++) job(i);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, count); ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
}

struct SettingResult {
  Setting setting;
  std::vector<Trial> trials;
  std::optional<double> crlb_mm;  // sqrt(trace(CRLB_Pe))
  double centre_sigma_px = 0.0;   // corrected, RMS per coordinate
  double raw_centre_sigma_px = 0.0;
  int simulated = 0;
  std::string failure;  // of the first failed simulation
  double seconds = 0.0;
};

SettingResult RunSetting(const Setting& setting, const Flags& flags) {
  SettingResult out;
  out.setting = setting;
  out.trials.resize(flags.trials);
  const auto start = std::chrono::steady_clock::now();
  ParallelFor(flags.trials, flags.threads,
              [&](int i) { out.trials[i] = RunTrial(setting, flags.seed + i); });
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  double sq = 0.0, raw_sq = 0.0;
  int n = 0;
  for (const Trial& t : out.trials) {
    if (!t.simulated) {
      if (out.failure.empty()) out.failure = t.failure;
      continue;
    }
    ++out.simulated;
    sq += t.corrected_sq_px2;
    raw_sq += t.raw_sq_px2;
    n += t.num_coordinates;
  }
  if (n == 0) return out;
  out.centre_sigma_px = std::sqrt(sq / n);
  out.raw_centre_sigma_px = std::sqrt(raw_sq / n);
  // The design: the controller's reports do not depend on the seed, so any trial's will do.
  SimulationOptions sim = setting.sim;
  sim.render_images = false;
  sim.seed = flags.seed;
  StatusOr<SimulatedDataset> ds = Simulate(sim);
  if (!ds.ok()) return out;
  std::vector<Rigid3> design;
  for (const SimulatedPose& p : ds->poses) design.push_back(p.base_from_flange);
  NoiseModel noise = SolverNoise(setting);
  noise.sigma_px = out.centre_sigma_px;
  CellAndTcp gt;
  gt.sensor_from_base = ds->cell.gt_sensor_from_base;
  gt.tcp_in_flange = ds->cell.gt_flange_from_tool.translation;
  const StatusOr<Matrix9d> crlb = CramerRaoBound(ds->cell.rig, design, gt, noise);
  if (crlb.ok()) out.crlb_mm = std::sqrt(crlb->block<3, 3>(kTcpIndex, kTcpIndex).trace());
  return out;
}

std::string VectorText(const Eigen::Vector3d& v, int digits) {
  return "(" + FormatFixed(v.x(), digits) + ", " + FormatFixed(v.y(), digits) + ", " +
         FormatFixed(v.z(), digits) + ")";
}

void PrintTableHeader(const std::string& sweep) {
  std::cout << "| " << sweep
            << " | method | ok | centre err px | TCP RMS err mm | mean bias mm (x, y, z) | "
               "reported sigma mm | empirical sigma mm | sqrt tr CRLB mm | err / CRLB |\n"
            << "|---|---|---|---|---|---|---|---|---|---|\n";
}

// Why methods failed, once per setting and method (the first trial's message).
std::vector<std::string> FailureNotes(const SettingResult& r) {
  std::vector<std::string> notes;
  for (int m = 0; m < kNumMethods; ++m) {
    for (const Trial& t : r.trials) {
      if (t.simulated && !t.methods[m].ok) {
        notes.push_back(r.setting.label + ", " + kMethodNames[m] + ": " + t.methods[m].failure);
        break;
      }
    }
  }
  return notes;
}

void PrintSettingRows(const SettingResult& r) {
  if (r.simulated == 0) {
    std::cout << "| " << r.setting.label << " | all | 0/" << r.trials.size()
              << " | simulation failed: " << r.failure << " | | | | | | |\n";
    return;
  }
  for (int m = 0; m < kNumMethods; ++m) {
    std::vector<const MethodTrial*> ok;
    for (const Trial& t : r.trials) {
      if (t.simulated && t.methods[m].ok) ok.push_back(&t.methods[m]);
    }
    const double centre = m == kMlRawMethod ? r.raw_centre_sigma_px : r.centre_sigma_px;
    std::cout << "| " << r.setting.label << " | " << kMethodNames[m] << " | " << ok.size() << "/"
              << r.simulated << " | " << FormatFixed(centre, 3) << " | ";
    if (ok.empty()) {
      std::cout << "n/a | n/a | n/a | n/a | " << (r.crlb_mm ? FormatFixed(*r.crlb_mm, 4) : "n/a")
                << " | n/a |\n";
      continue;
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double sq = 0.0, reported = 0.0;
    for (const MethodTrial* t : ok) {
      mean += t->error_mm;
      sq += t->error_mm.squaredNorm();
      reported += t->reported_sigma_mm;
    }
    const double n = static_cast<double>(ok.size());
    mean /= n;
    reported /= n;
    const double rms = std::sqrt(sq / n);
    double spread = 0.0;
    for (const MethodTrial* t : ok) spread += (t->error_mm - mean).squaredNorm();
    const double empirical = ok.size() > 1 ? std::sqrt(spread / (n - 1.0)) : NAN;
    std::cout << FormatFixed(rms, 4) << " | " << VectorText(mean, 4) << " | "
              << FormatFixed(reported, 4) << " | " << FormatFixed(empirical, 4) << " | "
              << (r.crlb_mm ? FormatFixed(*r.crlb_mm, 4) : "n/a") << " | "
              << (r.crlb_mm ? FormatFixed(rms / *r.crlb_mm, 2) : "n/a") << " |\n";
  }
}

Setting Baseline() {
  Setting s;
  s.label = "baseline";
  s.sim.render.read_noise_dn = 2.0;
  s.sim.trajectory.tilt_rad = 25.0 * kDegToRad;
  s.robot_sigma_mm = 0.02;
  s.sim.repeatability.position_sigma_mm = s.robot_sigma_mm;
  s.sim.repeatability.rotation_sigma_rad = s.robot_sigma_mm * kRobotDegPerMm * kDegToRad;
  return s;
}

struct Sweep {
  std::string name;    // --table NAME
  std::string title;   // the table's heading
  std::string column;  // the first column
  std::vector<Setting> settings;
};

std::vector<Sweep> MakeSweeps() {
  std::vector<Sweep> sweeps;
  const char* fixed_text =
      "baseline: 2 DN read noise, 25 deg tilt, 6+6 poses, robot 0.02 mm / 0.002 deg, no "
      "kinematic errors, 6 mm disk";
  {
    Sweep w{"noise", std::string("Image noise (") + fixed_text + ")", "read noise", {}};
    for (double dn : {1.0, 2.0, 4.0}) {
      Setting s = Baseline();
      s.sim.render.read_noise_dn = dn;
      s.label = FormatFixed(dn, 0) + " DN";
      w.settings.push_back(s);
    }
    sweeps.push_back(w);
  }
  {
    Sweep w{"tilt", std::string("Tilt of the orientation poses (") + fixed_text + ")", "tilt", {}};
    for (double deg : {15.0, 25.0, 40.0}) {
      Setting s = Baseline();
      s.sim.trajectory.tilt_rad = deg * kDegToRad;
      s.label = FormatFixed(deg, 0) + " deg";
      w.settings.push_back(s);
    }
    sweeps.push_back(w);
  }
  {
    Sweep w{
        "poses", std::string("Pose count, translations + tilts (") + fixed_text + ")", "poses", {}};
    for (auto [nt, no] : {std::pair{6, 6}, std::pair{12, 12}, std::pair{0, 12}}) {
      Setting s = Baseline();
      s.sim.trajectory.num_translations = nt;
      s.sim.trajectory.num_orientations = no;
      s.label = std::to_string(nt) + "+" + std::to_string(no);
      w.settings.push_back(s);
    }
    sweeps.push_back(w);
  }
  {
    Sweep w{"robot",
            std::string("Robot repeatability, sigma per axis (rotation scaled with it, 0.002 deg "
                        "per 0.02 mm; ") +
                fixed_text + ")",
            "robot noise",
            {}};
    for (double mm : {0.0, 0.02, 0.05}) {
      Setting s = Baseline();
      s.robot_sigma_mm = mm;
      s.sim.repeatability.position_sigma_mm = mm;
      s.sim.repeatability.rotation_sigma_rad = mm * kRobotDegPerMm * kDegToRad;
      s.label = FormatFixed(mm, 2) + " mm";
      w.settings.push_back(s);
    }
    sweeps.push_back(w);
  }
  {
    Sweep w{"kinematic",
            std::string("Robot kinematic errors (DH lengths 0.1 mm, twists and joint zeros "
                        "0.01 deg; systematic, not in the bound; ") +
                fixed_text + ")",
            "kinematic errors",
            {}};
    for (bool on : {false, true}) {
      Setting s = Baseline();
      s.sim.kinematic_errors = on;
      s.label = on ? "on" : "off";
      w.settings.push_back(s);
    }
    sweeps.push_back(w);
  }
  {
    Sweep w{"marker", std::string("ToolTarget (") + fixed_text + ")", "marker", {}};
    Setting disk = Baseline();
    disk.label = "disk 6 mm";
    w.settings.push_back(disk);
    Setting sphere = Baseline();
    ToolTarget ball;
    ball.type = TargetType::kSphere;
    ball.diameter_mm = 10.0;
    sphere.sim.cell.markers = {ball};
    sphere.label = "sphere 10 mm";
    w.settings.push_back(sphere);
    sweeps.push_back(w);
  }
  return sweeps;
}

// Settings shared between sweeps (every sweep contains the baseline) run once.
std::string SettingKey(const Setting& s) {
  std::ostringstream os;
  os.precision(17);
  os << s.sim.render.read_noise_dn << '/' << s.sim.trajectory.tilt_rad << '/'
     << s.sim.trajectory.num_translations << '/' << s.sim.trajectory.num_orientations << '/'
     << s.robot_sigma_mm << '/' << s.sim.kinematic_errors << '/'
     << static_cast<int>(s.sim.cell.markers.front().type) << '/'
     << s.sim.cell.markers.front().diameter_mm;
  return os.str();
}

// A list: references handed out stay valid as settings are added.
struct Cache {
  std::list<std::pair<std::string, SettingResult>> results;
  const SettingResult& Get(const Setting& s, const Flags& flags) {
    const std::string key = SettingKey(s);
    for (const auto& [k, r] : results) {
      if (k == key) return r;
    }
    results.emplace_back(key, RunSetting(s, flags));
    std::cerr << "  " << s.label << ": " << FormatFixed(results.back().second.seconds, 1) << " s\n";
    return results.back().second;
  }
};

void PrintSweep(const Sweep& w, const Flags& flags, Cache* cache) {
  std::cerr << "sweep " << w.name << "\n";
  std::vector<const SettingResult*> rows;
  for (const Setting& s : w.settings) rows.push_back(&cache->Get(s, flags));
  std::cout << "\n### " << w.title << "\n\n";
  PrintTableHeader(w.column);
  // A shared setting keeps the label of the sweep that ran it first: use this sweep's.
  std::vector<std::string> notes;
  for (size_t i = 0; i < rows.size(); ++i) {
    SettingResult r = *rows[i];
    r.setting.label = w.settings[i].label;
    PrintSettingRows(r);
    for (const std::string& n : FailureNotes(r)) notes.push_back(n);
  }
  if (!notes.empty()) std::cout << "\nFailures (first message):\n\n";
  for (const std::string& n : notes) std::cout << "- " << n << "\n";
  std::cout.flush();  // a long run shows each table as it is done
}

// The paper's Table 1 metric over groups of 10 consecutive runs.
void PrintRepeatability(const Flags& flags, Cache* cache) {
  std::cerr << "repeatability\n";
  const SettingResult& r = cache->Get(Baseline(), flags);
  std::cout << "\n### Repeatability metric of the paper's Table 1 (baseline setting)\n\n"
            << "sum over runs k = 2..10 of |Pe_1 - Pe_k|^2 / 9 (mm^2), on consecutive groups of "
               "10 trials; the paper measured 0.4411 mm^2.\n\n"
            << "| method | groups | mean mm^2 | min mm^2 | max mm^2 | paper / ours |\n"
            << "|---|---|---|---|---|---|\n";
  for (int m : {kPaperMethod, kMlMethod}) {
    std::vector<double> metrics;
    for (size_t g = 0; g + 10 <= r.trials.size(); g += 10) {
      bool all_ok = true;
      for (size_t k = g; k < g + 10; ++k) {
        all_ok = all_ok && r.trials[k].simulated && r.trials[k].methods[m].ok;
      }
      if (!all_ok) continue;
      double sum = 0.0;
      for (size_t k = g + 1; k < g + 10; ++k) {
        sum += (r.trials[g].methods[m].error_mm - r.trials[k].methods[m].error_mm).squaredNorm();
      }
      metrics.push_back(sum / 9.0);
    }
    if (metrics.empty()) {
      std::cout << "| " << kMethodNames[m] << " | 0 | n/a (needs 10 trials) | | | |\n";
      continue;
    }
    double mean = 0.0;
    for (double v : metrics) mean += v;
    mean /= static_cast<double>(metrics.size());
    std::cout << "| " << kMethodNames[m] << " | " << metrics.size() << " | " << FormatFixed(mean, 5)
              << " | " << FormatFixed(*std::min_element(metrics.begin(), metrics.end()), 5) << " | "
              << FormatFixed(*std::max_element(metrics.begin(), metrics.end()), 5) << " | "
              << FormatFixed(0.4411 / mean, 0) << "x |\n";
  }
}

// The contact method of the paper's Table 2: six touch-ups of one fixed point from tilted
// orientations. Each touch-up misses the point by a random 3-D offset whose RMS length is the
// alignment error (per-axis sigma = error / sqrt(3)); the reported pose also carries the
// robot's repeatability noise (0.02 mm, 0.002 deg per axis).
void PrintContact(const Flags& flags) {
  std::cerr << "contact\n";
  const int runs = std::max(flags.trials, 10) * 10;  // cheap: no images
  const Eigen::Vector3d gt_tcp = kPaperTcpInFlangeMm;
  const Eigen::Vector3d fixed_point_in_base(1100.0, 0.0, 900.0);
  // The cell's start orientation, Ry(135 deg): flange z forward and 45 deg down.
  const Eigen::Matrix3d r_start =
      Eigen::AngleAxisd(135.0 * kDegToRad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  RepeatabilityOptions robot;
  std::cout << "\n### Contact (pivot) method, the paper's Table 2\n\n"
            << "6 touch-ups tilted 30 deg about axes 60 deg apart around the tool axis; " << runs
            << " runs per row; repeatability metric as Table 1 over groups of 10 runs "
               "(the paper's Table 2 'Error' column, 0.87-2.32 mm, is the calibration error its "
               "least squares reports, comparable to the residual RMS here).\n\n"
            << "| alignment error (3-D RMS) | ok | TCP RMS err mm | mean bias mm (x, y, z) | "
               "reported sigma mm | mean residual RMS mm | repeatability mm^2 |\n"
            << "|---|---|---|---|---|---|---|\n";
  for (double error_mm : {0.3, 1.0}) {
    std::mt19937_64 rng(flags.seed);
    std::vector<std::optional<Eigen::Vector3d>> estimates;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double sq = 0.0, reported = 0.0, residual = 0.0;
    int ok = 0;
    for (int run = 0; run < runs; ++run) {
      std::vector<TouchUpPose> poses;
      for (int i = 0; i < 6; ++i) {
        const double azimuth = 2.0 * M_PI * i / 6.0;
        const Eigen::Vector3d axis(std::cos(azimuth), std::sin(azimuth), 0.0);
        const Eigen::Matrix3d r =
            r_start * Eigen::AngleAxisd(30.0 * kDegToRad, axis).toRotationMatrix();
        Eigen::Vector3d miss;
        for (int k = 0; k < 3; ++k) miss[k] = NormalDraw(rng) * error_mm / std::sqrt(3.0);
        // Where the flange really is when the TCP is at the (missed) point.
        const Rigid3 gt_base_from_flange(Eigen::Quaterniond(r),
                                         fixed_point_in_base + miss - r * gt_tcp);
        // The controller reports the pose without its repeatability error.
        const Rigid3 noise = DrawRepeatabilityNoise(robot, rng);
        poses.push_back({"p" + std::to_string(i + 1), gt_base_from_flange * noise.Inverse()});
      }
      const StatusOr<PivotCalibration> c = CalibratePivot(poses);
      if (!c.ok()) {
        estimates.push_back(std::nullopt);
        continue;
      }
      ++ok;
      const Eigen::Vector3d e = c->tcp_in_flange - gt_tcp;
      estimates.push_back(c->tcp_in_flange);
      mean += e;
      sq += e.squaredNorm();
      reported += std::sqrt(c->tcp_covariance_mm2.trace());
      residual += c->rms_mm;
    }
    std::vector<double> metrics;
    for (size_t g = 0; g + 10 <= estimates.size(); g += 10) {
      bool all_ok = true;
      for (size_t k = g; k < g + 10; ++k) all_ok = all_ok && estimates[k].has_value();
      if (!all_ok) continue;
      double sum = 0.0;
      for (size_t k = g + 1; k < g + 10; ++k) sum += (*estimates[g] - *estimates[k]).squaredNorm();
      metrics.push_back(sum / 9.0);
    }
    double metric = 0.0;
    for (double v : metrics) metric += v;
    metric = metrics.empty() ? NAN : metric / static_cast<double>(metrics.size());
    const double n = std::max(ok, 1);
    std::cout << "| " << FormatFixed(error_mm, 1) << " mm | " << ok << "/" << runs << " | "
              << FormatFixed(std::sqrt(sq / n), 3) << " | " << VectorText(mean / n, 3) << " | "
              << FormatFixed(reported / n, 3) << " | " << FormatFixed(residual / n, 3) << " | "
              << FormatFixed(metric, 4) << " |\n";
  }
}

int Usage(const char* argv0) {
  std::cerr << "usage: " << argv0
            << " [--trials N] [--quick] [--seed S] [--threads 1|2] [--table NAME]\n"
               "  NAME: all, noise, tilt, poses, robot, kinematic, marker, repeatability, "
               "contact\n"
               "  --quick: 4 trials unless --trials is given (what `make bench` runs)\n";
  return 2;
}

int Main(int argc, char** argv) {
  Flags flags;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::optional<std::string> {
      if (i + 1 >= argc) return std::nullopt;
      return std::string(argv[++i]);
    };
    std::optional<std::string> v;
    if (a == "--quick") {
      flags.quick = true;
    } else if (a == "--trials" && (v = value())) {
      flags.trials = std::atoi(v->c_str());
      flags.trials_given = true;
    } else if (a == "--seed" && (v = value())) {
      flags.seed = std::strtoull(v->c_str(), nullptr, 10);
    } else if (a == "--threads" && (v = value())) {
      flags.threads = std::atoi(v->c_str());
    } else if (a == "--table" && (v = value())) {
      flags.table = *v;
    } else {
      return Usage(argv[0]);
    }
  }
  if (flags.quick && !flags.trials_given) flags.trials = 4;
  if (flags.trials < 1 || flags.threads < 1 || flags.threads > 2) return Usage(argv[0]);
  const std::vector<Sweep> sweeps = MakeSweeps();
  bool known = flags.table == "all" || flags.table == "repeatability" || flags.table == "contact";
  for (const Sweep& w : sweeps) known = known || w.name == flags.table;
  if (!known) return Usage(argv[0]);

  std::cout << "## bench/accuracy: " << flags.trials << " trials per setting, seeds " << flags.seed
            << ".." << flags.seed + flags.trials - 1 << ", " << flags.threads << " thread(s)\n\n"
            << "Errors are estimate - truth of the TCP (Pe, flange frame). centre err: RMS per "
               "coordinate of the centres the method used against the exact projections of "
               "the marker centre. sigma and CRLB are 3-D: sqrt(trace(3x3 covariance)).\n";
  Cache cache;
  const auto start = std::chrono::steady_clock::now();
  for (const Sweep& w : sweeps) {
    if (flags.table == "all" || flags.table == w.name) PrintSweep(w, flags, &cache);
  }
  if (flags.table == "all" || flags.table == "repeatability") PrintRepeatability(flags, &cache);
  if (flags.table == "all" || flags.table == "contact") PrintContact(flags);
  std::cout << "\nTotal wall time: "
            << FormatFixed(
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                   0)
            << " s\n";
  return 0;
}

}  // namespace
}  // namespace tcpcal

int main(int argc, char** argv) { return tcpcal::Main(argc, argv); }
