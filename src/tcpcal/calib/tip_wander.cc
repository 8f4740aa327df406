#include "tcpcal/calib/tip_wander.h"

#include <algorithm>
#include <cmath>

#include "tcpcal/util/check.h"
#include "tcpcal/util/number_format.h"

namespace tcpcal {

void TipWanderOptions::Check() const {
  TCPCAL_CHECK_MSG(std::isfinite(tolerance_mm) && tolerance_mm >= 0.0,
                   "tolerance_mm = " << tolerance_mm);
}

double PredictTipWanderMm(const std::vector<PointSample>& points, const Rigid3& sensor_from_base,
                          const Eigen::Vector3d& tcp_in_flange) {
  TCPCAL_CHECK(!points.empty());
  double sum2 = 0.0;
  for (const PointSample& p : points) {
    const Eigen::Vector3d predicted = sensor_from_base * (p.base_from_flange * tcp_in_flange);
    sum2 += (p.p_in_sensor - predicted).squaredNorm();
  }
  return std::sqrt(sum2 / static_cast<double>(points.size()));
}

StatusOr<TipWander> MeasureTipWander(const std::vector<TipPosition>& positions,
                                     const TipWanderOptions& options) {
  options.Check();
  const int n = static_cast<int>(positions.size());
  if (n < 3) {
    return Degenerate("the tip's wander needs at least 3 poses, have " + std::to_string(n));
  }
  TipWander w;
  for (const TipPosition& p : positions) {
    if (!p.p_in_sensor.allFinite()) return InvalidArgument("pose " + p.id + ": non-finite tip");
    if (p.tool_axis_in_sensor &&
        !(p.tool_axis_in_sensor->allFinite() && p.tool_axis_in_sensor->norm() > 0.0)) {
      return InvalidArgument("pose " + p.id + ": tool axis is not a direction");
    }
    w.mean_in_sensor_mm += p.p_in_sensor / n;
  }
  double sum2 = 0.0, along_sum2 = 0.0;
  int along_count = 0;
  for (const TipPosition& p : positions) {
    TipWanderPose pose;
    pose.id = p.id;
    pose.deviation_in_sensor_mm = p.p_in_sensor - w.mean_in_sensor_mm;
    pose.deviation_mm = pose.deviation_in_sensor_mm.norm();
    sum2 += pose.deviation_mm * pose.deviation_mm;
    if (pose.deviation_mm > w.max_mm || w.max_pose.empty()) {
      w.max_mm = pose.deviation_mm;
      w.max_pose = p.id;
    }
    if (p.tool_axis_in_sensor) {
      const double along = p.tool_axis_in_sensor->normalized().dot(pose.deviation_in_sensor_mm);
      pose.along_tool_axis_mm = along;
      along_sum2 += along * along;
      ++along_count;
      w.along_axis_max_mm = std::max(w.along_axis_max_mm.value_or(0.0), std::abs(along));
    }
    w.poses.push_back(pose);
  }
  w.rms_mm = std::sqrt(sum2 / n);
  if (along_count > 0) w.along_axis_rms_mm = std::sqrt(along_sum2 / along_count);
  w.tolerance_mm = options.tolerance_mm;
  w.passed = w.max_mm <= options.tolerance_mm;
  const std::string over = " over " + std::to_string(n) + " poses";
  w.verdict = w.passed
                  ? "the tip stayed within " + FormatFixed(w.max_mm, 4) +
                        " mm of its mean position" + over + " (RMS " + FormatFixed(w.rms_mm, 4) +
                        " mm): within the tolerance " + FormatFixed(options.tolerance_mm, 4) + " mm"
                  : "the tip moved " + FormatFixed(w.max_mm, 4) +
                        " mm from its mean position at pose " + w.max_pose + " (RMS " +
                        FormatFixed(w.rms_mm, 4) + " mm" + over + "): beyond the tolerance " +
                        FormatFixed(options.tolerance_mm, 4) + " mm";
  return w;
}

}  // namespace tcpcal
