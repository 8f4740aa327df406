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
  RobustStart out;
  out.excluded.assign(sample_ids.size(), false);
  if (!options.enabled) {
    out.why_not = "off";
    return out;
  }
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
    out.warnings.push_back("rejected pose " + poses[k].id + " as a gross outlier: its TCP is " +
                           FormatSignificant(found->distance_mm[k], 3) +
                           " mm from where the other " + std::to_string(found->support) +
                           " poses agree it is (their residual scale " +
                           FormatSignificant(found->scale_mm, 2) + " mm; robust start)");
  }
  return out;
}

}  // namespace tcpcal
