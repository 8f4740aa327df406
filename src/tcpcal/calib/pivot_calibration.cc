#include "tcpcal/calib/pivot_calibration.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <utility>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/gaussian_statistics.h"
#include "tcpcal/util/linear_algebra.h"
#include "tcpcal/util/message_list.h"
#include "tcpcal/util/robust_statistics.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

struct PivotSolution {
  Eigen::Vector3d tcp, fixed;
  Eigen::Matrix<double, 6, 6> ata_inverse;
};

// The one-step least squares over `subset`; nullopt when A^T A is (numerically) singular.
std::optional<PivotSolution> SolveAlgebraic(const std::vector<TouchUpPose>& poses,
                                            const std::vector<int>& subset) {
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
  for (int i : subset) {
    Eigen::Matrix<double, 3, 6> a;
    a << poses[i].base_from_flange.RotationMatrix(), -Eigen::Matrix3d::Identity();
    ata += a.transpose() * a;
    atb += a.transpose() * (-poses[i].base_from_flange.translation);
  }
  const SymmetricEigen<6> eig(ata);
  if (!(eig.eigenvalues()(0) > 1e-10 * eig.eigenvalues()(5))) return std::nullopt;
  PivotSolution s;
  s.ata_inverse = eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() *
                  eig.eigenvectors().transpose();
  const Eigen::Matrix<double, 6, 1> x = s.ata_inverse * atb;
  s.tcp = x.head<3>();
  s.fixed = x.tail<3>();
  return s;
}

double Residual(const TouchUpPose& pose, const PivotSolution& s) {
  return (pose.base_from_flange * s.tcp - s.fixed).norm();
}

std::vector<int> Inliers(const std::vector<TouchUpPose>& poses, const PivotSolution& s,
                         double threshold) {
  std::vector<int> in;
  for (int i = 0; i < static_cast<int>(poses.size()); ++i)
    if (Residual(poses[i], s) <= threshold) in.push_back(i);
  return in;
}

// Three distinct pose indices drawn from [0, n).
std::vector<int> MinimalSample(int n, std::mt19937_64& rng) {
  std::vector<int> sample(n);
  for (int i = 0; i < n; ++i) sample[i] = i;
  for (int k = 0; k < 3; ++k) {
    std::uniform_int_distribution<int> pick(k, n - 1);
    std::swap(sample[k], sample[pick(rng)]);
  }
  sample.resize(3);
  return sample;
}

// The robust per-axis scale of the touch-ups' noise: least median of squares over minimal
// samples (no threshold needed, up to half the poses may be outliers), refit on the better
// half, then 1.4826 MAD of the 3n residual components. nullopt when no sample is solvable.
std::optional<double> RobustResidualSigma(const std::vector<TouchUpPose>& poses,
                                          const PivotCalibrationOptions& options) {
  const int n = static_cast<int>(poses.size());
  std::mt19937_64 rng(options.seed ^ 0x9e3779b97f4a7c15ULL);
  std::optional<PivotSolution> best;
  double best_median = std::numeric_limits<double>::infinity();
  std::vector<double> r(n);
  for (int it = 0; it < options.ransac_iterations; ++it) {
    const std::optional<PivotSolution> s = SolveAlgebraic(poses, MinimalSample(n, rng));
    if (!s) continue;
    for (int i = 0; i < n; ++i) r[i] = Residual(poses[i], *s);
    const double median = Median(r);
    if (median < best_median) best_median = median, best = s;
  }
  if (!best) return std::nullopt;
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i, r[i] = Residual(poses[i], *best);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return r[a] < r[b]; });
  order.resize(std::max(options.min_poses, (n + 1) / 2));
  std::sort(order.begin(), order.end());
  const std::optional<PivotSolution> half = SolveAlgebraic(poses, order);
  const PivotSolution& fit = half ? *half : *best;
  std::vector<double> components;
  for (const TouchUpPose& p : poses) {
    const Eigen::Vector3d e = p.base_from_flange * fit.tcp - fit.fixed;
    components.insert(components.end(), {e.x(), e.y(), e.z()});
  }
  const double center = Median(components);
  for (double& c : components) c = std::abs(c - center);
  return 1.4826 * Median(components);
}

std::string FormatMm(double value) {
  std::ostringstream os;
  os << std::setprecision(3) << value;
  return os.str();
}

}  // namespace

std::string FormatIndexRanges(const std::vector<int>& indices, int max_ranges) {
  std::vector<std::string> ids;
  for (int i : indices) ids.push_back(std::to_string(i));
  return FormatIdRanges(ids, max_ranges);
}

void PivotCalibrationOptions::Check() const {
  TCPCAL_CHECK(min_poses >= 3);
  TCPCAL_CHECK(inlier_threshold_mm >= 0.0 && std::isfinite(inlier_threshold_mm));
  TCPCAL_CHECK(warn_rejected_fraction >= 0.0 && warn_rejected_fraction <= 1.0);
  TCPCAL_CHECK(rejected_listed >= 0);
  TCPCAL_CHECK(ransac_iterations >= 1);
  TCPCAL_CHECK(min_orientation_spread_deg >= 0.0);
  observability.Check();
}

StatusOr<PivotCalibration> CalibratePivot(const std::vector<TouchUpPose>& poses,
                                          const PivotCalibrationOptions& options) {
  options.Check();
  std::vector<Rigid3> all;
  for (const TouchUpPose& p : poses) all.push_back(p.base_from_flange);
  // The pivot design has no sensor_from_base; its Pe-vs-P_fixed separation is exactly the
  // common-axis test of CheckTcpDesign with T0 replaced by P_fixed.
  const Status design = CheckTcpDesign(all, options.min_poses, false, options.observability);
  if (!design.ok()) return design;
  const int n = static_cast<int>(poses.size());

  std::vector<int> everything(n);
  for (int i = 0; i < n; ++i) everything[i] = i;
  std::vector<int> inliers = everything;
  const bool ransac = options.use_ransac && n > options.min_poses;
  double threshold_mm = options.inlier_threshold_mm;
  double robust_sigma_mm = 0.0;
  if (ransac && threshold_mm == 0.0) {
    const std::optional<double> sigma = RobustResidualSigma(poses, options);
    if (!sigma)
      return Degenerate(
          "no three touch-ups determine the TCP: add tilts about the tool's X and Y axes");
    robust_sigma_mm = *sigma;
    threshold_mm = std::max(kPivotAutoThresholdFloor_mm, kPivotAutoThresholdFactor * *sigma);
  }
  if (ransac) {
    std::mt19937_64 rng(options.seed);
    std::vector<int> best;
    double best_rss = std::numeric_limits<double>::infinity();
    for (int it = 0; it < options.ransac_iterations; ++it) {
      const std::optional<PivotSolution> s = SolveAlgebraic(poses, MinimalSample(n, rng));
      if (!s) continue;  // three orientations with a common axis
      const std::vector<int> in = Inliers(poses, *s, threshold_mm);
      double rss = 0.0;
      for (int i : in) rss += std::pow(Residual(poses[i], *s), 2);
      if (in.size() > best.size() || (in.size() == best.size() && rss < best_rss))
        best = in, best_rss = rss;
    }
    // Refit on the consensus set and re-select, until the set is stable.
    for (int pass = 0; pass < 5 && static_cast<int>(best.size()) >= options.min_poses; ++pass) {
      const std::optional<PivotSolution> s = SolveAlgebraic(poses, best);
      if (!s) break;
      const std::vector<int> in = Inliers(poses, *s, threshold_mm);
      if (in == best) break;
      best = in;
    }
    if (static_cast<int>(best.size()) < options.min_poses) {
      std::ostringstream os;
      os << "no consistent set of touch-ups: the largest agreeing within " << FormatMm(threshold_mm)
         << " mm has " << best.size() << " of " << n << " poses, need " << options.min_poses
         << ": check the poses or raise the inlier threshold";
      return Degenerate(os.str());
    }
    inliers = best;
  }

  std::vector<Rigid3> used_poses;
  for (int i : inliers) used_poses.push_back(poses[i].base_from_flange);
  const Status used_design =
      CheckTcpDesign(used_poses, options.min_poses, false, options.observability);
  if (!used_design.ok()) return used_design;
  const std::optional<PivotSolution> s = SolveAlgebraic(poses, inliers);
  if (!s)
    return Degenerate(
        "the touch-up orientations do not determine the TCP: add a tilt about the "
        "tool's X and Y axes");

  PivotCalibration out;
  out.inlier_threshold_mm = ransac ? threshold_mm : 0.0;
  out.inlier_threshold_automatic = ransac && options.inlier_threshold_mm == 0.0;
  out.robust_sigma_mm = robust_sigma_mm;
  out.tcp_in_flange = s->tcp;
  out.fixed_point_in_base = s->fixed;
  std::vector<bool> is_inlier(n, false);
  for (int i : inliers) is_inlier[i] = true;
  double sum_sq = 0.0;
  std::vector<int> rejected_indices;  // 1-based
  std::vector<std::pair<double, int>> rejected_by_residual;
  for (int i = 0; i < n; ++i) {
    const double r = Residual(poses[i], *s);
    PoseResidual pr;
    pr.id = poses[i].id;
    pr.rms = r / std::sqrt(3.0);
    pr.rejected = !is_inlier[i];
    out.residuals.push_back(pr);
    if (is_inlier[i]) {
      sum_sq += r * r;
      out.max_mm = std::max(out.max_mm, r);
      out.poses_used.push_back(poses[i].id);
    } else {
      out.rejected_poses.push_back(poses[i].id);
      rejected_indices.push_back(i + 1);
      rejected_by_residual.push_back({r, i});
    }
  }
  if (!rejected_indices.empty()) {
    // One line however many: the full list is rejected_poses (the CLI's --json).
    std::sort(rejected_by_residual.rbegin(), rejected_by_residual.rend());
    std::ostringstream os;
    os << "rejected " << rejected_indices.size() << " of " << n << " touch-ups (residual > "
       << FormatMm(threshold_mm) << " mm"
       << (out.inlier_threshold_automatic
               ? ", " + FormatMm(kPivotAutoThresholdFactor) + " x the robust sigma " +
                     FormatMm(robust_sigma_mm) + " mm"
               : std::string())
       << "): poses " << FormatIndexRanges(rejected_indices, 8) << "; worst";
    const int listed =
        std::min<int>(options.rejected_listed, static_cast<int>(rejected_by_residual.size()));
    for (int k = 0; k < listed; ++k) {
      os << (k ? ", " : " ") << poses[rejected_by_residual[k].second].id << " "
         << FormatMm(rejected_by_residual[k].first) << " mm";
    }
    out.warnings.push_back(os.str());
    const double fraction = static_cast<double>(rejected_indices.size()) / n;
    if (fraction > options.warn_rejected_fraction) {
      std::ostringstream big;
      big << std::setprecision(2) << 100.0 * fraction << " % of the touch-ups rejected (more than "
          << 100.0 * options.warn_rejected_fraction
          << " %): the threshold is below the touch-ups' noise or the fixed point moved during "
             "the run, and the TCP is fitted to a biased subset; check the setup, or give a "
             "fixed inlier threshold";
      out.warnings.push_back(big.str());
    }
  }
  const int m = static_cast<int>(inliers.size());
  out.rms_mm = std::sqrt(sum_sq / m);
  const int dof = 3 * m - 6;
  const double s2 = dof > 0 ? sum_sq / dof : 0.0;
  out.tcp_covariance_mm2 = s2 * s->ata_inverse.topLeftCorner<3, 3>();
  out.fixed_point_covariance_mm2 = s2 * s->ata_inverse.bottomRightCorner<3, 3>();
  out.tcp_sigma_mm = out.tcp_covariance_mm2.diagonal().cwiseMax(0.0).cwiseSqrt();
  out.tcp_95_radius_mm = GaussianBallRadius(out.tcp_covariance_mm2);
  if (dof <= 0)
    out.warnings.push_back("only " + std::to_string(m) +
                           " touch-ups: no redundancy, so no sigma can be estimated; add poses");

  for (size_t a = 0; a < used_poses.size(); ++a)
    for (size_t b = a + 1; b < used_poses.size(); ++b)
      out.orientation_spread_deg =
          std::max(out.orientation_spread_deg,
                   AngleBetween(used_poses[a].rotation, used_poses[b].rotation) * kRadToDeg);
  if (out.orientation_spread_deg < options.min_orientation_spread_deg) {
    std::ostringstream os;
    os << "the touch-up orientations span only " << std::setprecision(3)
       << out.orientation_spread_deg << " deg (< " << options.min_orientation_spread_deg
       << " deg): the TCP is poorly determined; tilt further about the tool's X and Y axes";
    out.warnings.push_back(os.str());
  }
  return out;
}

}  // namespace tcpcal
