#include "calibrate_json.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "tcpcal/geometry/so3.h"

namespace tcpcal::cli {

nlohmann::ordered_json EstimateJson(const TcpEstimate& e) {
  const Eigen::Quaterniond q = CanonicalQuaternion(e.sensor_from_base.rotation);
  const Eigen::Vector3d& t = e.sensor_from_base.translation;
  nlohmann::ordered_json j;
  j["method"] = TcpMethodName(e.method);
  j["tcp_mm"] = {e.tcp_in_flange.x(), e.tcp_in_flange.y(), e.tcp_in_flange.z()};
  j["tcp_sigma_mm"] = {e.tcp_sigma_mm.x(), e.tcp_sigma_mm.y(), e.tcp_sigma_mm.z()};
  j["tcp_95_radius_mm"] = e.tcp_95_radius_mm;
  j["sensor_from_base"] = {{"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}},
                           {"translation_mm", {t.x(), t.y(), t.z()}}};
  j[e.residual_unit == "px" ? "rms_px" : "rms_mm"] = e.rms;
  j["poses_used"] = e.poses_used.size();
  j["rejected_poses"] = e.rejected_poses;
  j["misfit_factor"] = e.misfit_factor;
  j["predicted_wander_mm"] =
      e.predicted_wander_mm ? nlohmann::ordered_json(*e.predicted_wander_mm) : nullptr;
  return j;
}

nlohmann::ordered_json CompareJson(const std::vector<MethodResult>& results) {
  nlohmann::ordered_json compare = nlohmann::ordered_json::array();
  for (const MethodResult& r : results) {
    if (r.estimate.ok()) {
      compare.push_back(EstimateJson(*r.estimate));
    } else {
      compare.push_back(
          {{"method", TcpMethodName(r.method)}, {"error", r.estimate.status().message()}});
    }
  }
  return compare;
}

nlohmann::ordered_json DetectionSummaryJson(const DetectionSummary& s) {
  const auto range = [](const ValueRange& r) {
    if (r.count == 0) return nlohmann::ordered_json(nullptr);
    return nlohmann::ordered_json{
        {"min", r.min}, {"median", r.median}, {"max", r.max}, {"images", r.count}};
  };
  nlohmann::ordered_json evidence = nlohmann::ordered_json::object();
  for (const auto& [name, count] : s.evidence) evidence[name] = count;
  return {{"pairs", s.pairs},
          {"pairs_used", s.pairs_used},
          {"candidates_per_image", range(s.candidates_per_image)},
          {"target_like_per_image", range(s.target_like_per_image)},
          {"evidence", evidence},
          {"contrast_dn", range(s.contrast_dn)},
          {"edge_width_px", range(s.edge_width_px)},
          {"saturated_fraction", range(s.saturated_fraction)}};
}

nlohmann::ordered_json DetectionJson(const ImageDataset& dataset) {
  const auto number = [](double x) {
    return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
  };
  const auto camera = [&](const CameraDetection& d) {
    nlohmann::ordered_json c = {{"candidates", d.num_candidates},
                                {"accepted", d.num_accepted},
                                {"identification", d.identification}};
    if (d.found) {
      c["contrast_dn"] = number(d.target.quality.contrast_dn);
      c["edge_width_px"] = number(d.target.quality.edge_width_px);
      c["saturated_fraction"] = number(d.target.quality.saturated_fraction);
    }
    return c;
  };
  nlohmann::ordered_json poses = nlohmann::ordered_json::array();
  for (const DatasetPose& p : dataset.poses) {
    nlohmann::ordered_json targets = nlohmann::ordered_json::array();
    for (const TargetDetection& t : p.targets) {
      targets.push_back({{"id", t.target_id},
                         {"evidence", IdentificationEvidenceName(t.evidence)},
                         {"evidence_detail", t.evidence_text},
                         {"left", camera(t.left)},
                         {"right", camera(t.right)}});
    }
    poses.push_back({{"id", p.pose.id}, {"used", p.used()}, {"targets", targets}});
  }
  return poses;
}

nlohmann::ordered_json RobotPredictionJson(const RobotPredictionSummary& summary) {
  nlohmann::ordered_json j = {{"ran", summary.ran},
                              {"first_solve_poses", summary.first_solve_poses},
                              {"remeasured", summary.remeasured},
                              {"recovered", summary.recovered},
                              {"contradicted", summary.contradicted}};
  if (!summary.why_not.empty()) j["why_not"] = summary.why_not;
  if (!summary.targets_recovered.empty() || !summary.tool_frame_note.empty()) {
    j["targets_recovered"] = summary.targets_recovered;
    if (!summary.tool_frame_note.empty()) j["tool_frame_note"] = summary.tool_frame_note;
  }
  if (summary.consistency_ran) {
    j["consistency"] = {{"resolved", summary.resolved}, {"note", summary.consistency_note}};
  }
  return j;
}

nlohmann::ordered_json DiskAxisJson(const NormalAxisEstimate& a) {
  return {{"axis_in_flange", {a.axis_in_flange.x(), a.axis_in_flange.y(), a.axis_in_flange.z()}},
          {"sigma_deg", a.sigma_deg},
          {"angle_to_flange_z_deg", a.angle_to_flange_z_deg},
          {"scatter_rms_deg", a.scatter_rms_deg},
          {"poses", a.poses},
          {"note", "the disk's normal: the tool axis only if the disk is mounted square to it"}};
}

}  // namespace tcpcal::cli
