#include "tcpcal/pipeline/tip_verification.h"

#include <cmath>
#include <map>

#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/util/check.h"

namespace tcpcal {

void TipVerificationOptions::Check() const {
  TCPCAL_CHECK(std::isfinite(tolerance_mm) && tolerance_mm >= 0.0);
  noise.Check();
}

std::string WorkPointOf(const std::string& pose_id) {
  size_t end = pose_id.size();
  while (end > 0 && pose_id[end - 1] >= '0' && pose_id[end - 1] <= '9') --end;
  return pose_id.substr(0, end);
}

bool IsVerificationRun(const std::vector<std::string>& pose_ids) {
  if (pose_ids.empty()) return false;
  for (const std::string& id : pose_ids) {
    const std::string w = WorkPointOf(id);
    if (w.size() != 1 || w.size() == id.size() ||
        std::string_view(kVerificationWorkPoints).find(w[0]) == std::string_view::npos)
      return false;
  }
  return true;
}

StatusOr<TipVerification> VerifyTip(const TipVerificationMeasurements& m,
                                    const TipVerificationOptions& options) {
  options.Check();
  TipVerification out;
  out.notes = m.notes;
  out.tolerance_mm = options.tolerance_mm;

  std::vector<TipPosition> tips;
  if (m.images) {
    StatusOr<std::vector<PointSample>> points =
        TriangulatePixelSamples(m.images->rig, m.images->Samples(), options.noise);
    if (!points.ok()) return points.status();
    std::map<std::string, std::optional<Eigen::Vector3d>> normal_of;
    for (const DatasetPose& pose : m.images->poses) normal_of[pose.pose.id] = pose.normal_in_sensor;
    for (const PointSample& p : *points) tips.push_back({p.id, p.p_in_sensor, normal_of[p.id]});
  } else if (!m.pixels.empty()) {
    TCPCAL_CHECK_MSG(m.rig.has_value(), "pixel samples need their rig");
    StatusOr<std::vector<PointSample>> points =
        TriangulatePixelSamples(*m.rig, m.pixels, options.noise);
    if (!points.ok()) return points.status();
    for (const PointSample& p : *points) tips.push_back({p.id, p.p_in_sensor, std::nullopt});
  } else {
    for (const PointSample& p : m.points) tips.push_back({p.id, p.p_in_sensor, std::nullopt});
  }
  if (tips.empty()) {
    std::string message = "no pose measured the tip";
    for (const std::string& note : m.notes) message += "; " + note;
    return NotFound(message);
  }

  std::vector<std::string> order;
  std::map<std::string, std::vector<TipPosition>> by_work_point;
  bool any_axis = false;
  for (const TipPosition& tip : tips) {
    const std::string w = WorkPointOf(tip.id);
    if (!by_work_point.count(w)) order.push_back(w);
    by_work_point[w].push_back(tip);
    any_axis = any_axis || tip.tool_axis_in_sensor.has_value();
  }
  if (!any_axis) {
    out.notes.push_back(
        "no pose measured the tool axis (a disk's normal, from a dataset folder of images): "
        "the wander along it is not reported");
  }
  out.passed = true;
  for (const std::string& w : order) {
    StatusOr<TipWander> wander =
        MeasureTipWander(by_work_point[w], TipWanderOptions{.tolerance_mm = options.tolerance_mm});
    if (!wander.ok()) {
      return Status(wander.status().code(), "work point '" + w + "': " + wander.status().message());
    }
    out.passed = out.passed && wander->passed;
    if (!out.verdict.empty()) out.verdict += "; ";
    out.verdict += (order.size() > 1 ? "work point " + w + ": " : std::string()) + wander->verdict;
    out.work_points.push_back({w, std::move(wander).value()});
  }
  return out;
}

}  // namespace tcpcal
