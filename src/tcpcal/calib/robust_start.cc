#include "tcpcal/calib/robust_start.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "tcpcal/util/check.h"
#include "tcpcal/util/number_format.h"
#include "tcpcal/util/robust_statistics.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

// The declared sigma per axis (mm) of a pose's TCP point in the base frame: the robot's
// translation repeatability, its rotation over the lever arm of the point from the flange (a
// nominal 200 mm tool), and the median point noise.
double DeclaredSigmaMm(const std::vector<PointSample>& points, const NoiseModel& noise) {
  std::vector<double> point_var;
  for (const PointSample& p : points) {
    point_var.push_back(p.covariance_mm2 ? p.covariance_mm2->trace() / 3.0
                                         : noise.point_sigma_mm * noise.point_sigma_mm);
  }
  const double lever_mm = 200.0 * noise.robot_sigma_deg * kDegToRad;
  return std::sqrt(noise.robot_sigma_mm * noise.robot_sigma_mm + lever_mm * lever_mm +
                   (point_var.empty() ? 0.0 : Median(point_var)));
}

// The warning of one excluded pose.
std::string GrossOutlierWarning(const std::string& id, double distance_mm, int others,
                                double scale_mm) {
  return "rejected pose " + id + " as a gross outlier: its TCP is " +
         FormatSignificant(distance_mm, 3) + " mm from where the other " + std::to_string(others) +
         " poses agree it is (their residual scale " + FormatSignificant(scale_mm, 2) +
         " mm; robust start)";
}

// The median of chi-square with 3 degrees of freedom: a 3-D Gaussian's median squared distance
// in units of its per-axis variance.
constexpr double kChi2Dof3Median = 2.36597;

// Non-finite input is the solver's to refuse, naming the pose; the start leaves it alone.
bool AllFinite(const std::vector<PointSample>& points) {
  for (const PointSample& p : points) {
    if (!p.p_in_sensor.allFinite() || !p.base_from_flange.translation.allFinite() ||
        !p.base_from_flange.rotation.coeffs().allFinite())
      return false;
  }
  return true;
}

// A start that has not run yet, or why it cannot: off, or input for the solver to refuse.
RobustStart NotRun(size_t num_samples, const std::vector<PointSample>& points,
                   const RobustStartOptions& options) {
  RobustStart out;
  out.excluded.assign(num_samples, false);
  if (!options.enabled) {
    out.why_not = "off";
  } else if (!AllFinite(points)) {
    out.why_not = "a pose or point is not finite";
  }
  return out;
}

}  // namespace

void RobustStartOptions::Check() const {
  TCPCAL_CHECK(min_poses >= consensus.sample_size + 1);
  TCPCAL_CHECK(std::isfinite(min_outlier_distance_mm) && min_outlier_distance_mm >= 0.0);
  consensus.Check();
}

RobustStart FindRobustStart(const std::vector<std::string>& sample_ids,
                            const std::vector<PointSample>& points, const NoiseModel& noise,
                            const RobustStartOptions& options) {
  options.Check();
  RobustStart out = NotRun(sample_ids.size(), points, options);
  if (!out.why_not.empty()) return out;
  if (static_cast<int>(points.size()) < options.min_poses) {
    out.why_not = "only " + std::to_string(points.size()) + " poses with a measured point (" +
                  std::to_string(options.min_poses) + " needed)";
    return out;
  }
  std::vector<CandidatePose> poses;
  for (const PointSample& p : points)
    poses.push_back({p.id, p.base_from_flange, p.kind, {p.p_in_sensor}});
  PoseConsensusOptions consensus = options.consensus;
  consensus.min_scale_mm = std::max(consensus.min_scale_mm, DeclaredSigmaMm(points, noise));
  consensus.max_scale_mm = std::max(consensus.max_scale_mm, consensus.min_scale_mm);
  consensus.min_support = std::min(consensus.min_support, static_cast<int>(points.size()));
  consensus.min_support = std::max(consensus.min_support, consensus.sample_size);
  const StatusOr<PoseConsensus> found = FindPoseConsensus(poses, consensus);
  if (!found.ok()) {
    out.why_not = found.status().message();
    return out;
  }
  out.ran = true;
  out.initial = found->solution;
  out.scale_mm = found->scale_mm;
  // The data's scale without the small-sample factor of the least-median estimate (it guards
  // the gate; here the ratio to the noise model is wanted).
  const double n = static_cast<double>(points.size());
  const double small_sample = n > 5.0 ? 1.0 + 5.0 / (n - 5.0) : 2.0;
  const double ratio = found->data_scale_mm / small_sample / consensus.min_scale_mm;
  out.scale2 = std::max(1.0, ratio * ratio);
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < sample_ids.size(); ++i) index.emplace(sample_ids[i], i);
  for (size_t k = 0; k < poses.size(); ++k) {
    if (found->choice[k] != PoseConsensus::kOutside) continue;
    if (!(found->distance_mm[k] > options.min_outlier_distance_mm)) continue;
    const auto it = index.find(poses[k].id);
    if (it == index.end()) continue;
    out.excluded[it->second] = true;
    out.excluded_ids.push_back(poses[k].id);
    out.warnings.push_back(
        GrossOutlierWarning(poses[k].id, found->distance_mm[k], found->support, found->scale_mm));
  }
  return out;
}

RobustStart FindRobustStartKnownCell(const std::vector<std::string>& sample_ids,
                                     const std::vector<PointSample>& points,
                                     const Rigid3& sensor_from_base, const NoiseModel& noise,
                                     const RobustStartOptions& options) {
  options.Check();
  RobustStart out = NotRun(sample_ids.size(), points, options);
  if (!out.why_not.empty()) return out;
  constexpr size_t kMinPoses = 3;
  if (points.size() < kMinPoses) {
    out.why_not = "only " + std::to_string(points.size()) + " poses with a measured point (" +
                  std::to_string(kMinPoses) + " needed)";
    return out;
  }
  const Rigid3 base_from_sensor = sensor_from_base.Inverse();
  std::vector<Eigen::Vector3d> tcp;
  for (const PointSample& p : points)
    tcp.push_back(p.base_from_flange.Inverse() * (base_from_sensor * p.p_in_sensor));
  Eigen::Vector3d center;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> values;
    for (const Eigen::Vector3d& t : tcp) values.push_back(t(axis));
    center(axis) = Median(values);
  }
  const double floor_mm = DeclaredSigmaMm(points, noise);
  const double gate2 = options.consensus.inlier_chi2;
  double scale_mm = floor_mm, data_scale_mm = floor_mm;
  std::vector<bool> inside(tcp.size(), true);
  // Two refinements: the median's scale and gate, then the inliers' mean and its scale.
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<double> d2;
    for (const Eigen::Vector3d& t : tcp) d2.push_back((t - center).squaredNorm());
    data_scale_mm = std::sqrt(Median(d2) / kChi2Dof3Median);
    scale_mm =
        std::clamp(data_scale_mm, floor_mm, std::max(floor_mm, options.consensus.max_scale_mm));
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    for (size_t k = 0; k < tcp.size(); ++k) {
      inside[k] = d2[k] <= gate2 * scale_mm * scale_mm;
      if (inside[k]) sum += tcp[k], ++count;
    }
    if (count == 0) break;
    center = sum / count;
  }
  int support = 0;
  std::vector<double> distance(tcp.size());
  for (size_t k = 0; k < tcp.size(); ++k) {
    distance[k] = (tcp[k] - center).norm();
    inside[k] = distance[k] * distance[k] <= gate2 * scale_mm * scale_mm;
    support += inside[k];
  }
  // Without a majority the consensus is not one: nothing is excluded.
  if (2 * support <= static_cast<int>(tcp.size())) {
    out.why_not = "no majority of the poses agrees on one TCP";
    return out;
  }
  out.ran = true;
  out.initial = CellAndTcp{sensor_from_base, center};
  out.scale_mm = scale_mm;
  const double ratio = data_scale_mm / floor_mm;
  out.scale2 = std::max(1.0, ratio * ratio);
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < sample_ids.size(); ++i) index.emplace(sample_ids[i], i);
  for (size_t k = 0; k < tcp.size(); ++k) {
    if (inside[k] || !(distance[k] > options.min_outlier_distance_mm)) continue;
    const auto it = index.find(points[k].id);
    if (it == index.end()) continue;
    out.excluded[it->second] = true;
    out.excluded_ids.push_back(points[k].id);
    out.warnings.push_back(GrossOutlierWarning(points[k].id, distance[k], support, scale_mm));
  }
  return out;
}

Status AfterExclusions(const Status& status, const std::vector<std::string>& excluded) {
  if (excluded.empty() || status.ok()) return status;
  std::string ids;
  for (const std::string& id : excluded) ids += (ids.empty() ? "" : ", ") + id;
  return Status(status.code(),
                status.message() + " (without the " + std::to_string(excluded.size()) +
                    " poses the robust start found to be gross outliers: " + ids + ")");
}

}  // namespace tcpcal
