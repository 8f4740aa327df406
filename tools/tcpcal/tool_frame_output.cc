#include "tool_frame_output.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_format.h"
#include "tcpcal/dataset/json_values.h"
#include "tcpcal/geometry/euler.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal::cli {
namespace {

std::string Deg(double x) {
  return std::isfinite(x) ? FormatFixed(x, 4) + " deg" : "not determined";
}

}  // namespace

std::string ToolFrameFlagMessage(const Status& status) {
  std::string message = status.message();
  for (const auto& [field, flag] :
       {std::pair<std::string, std::string>{"z_from: ", "--tool-z-from: "},
        {"x_toward: ", "--tool-x-toward: "}}) {
    if (message.rfind(field, 0) == 0) return flag + message.substr(field.size());
  }
  return message;
}

ToolFrameView MakeToolFrameView(const ToolFrameEstimate& frame,
                                const std::vector<ToolTarget>& targets, const std::string& z_from,
                                const std::string& x_toward) {
  if (frame.observability == ToolFrameObservability::kAxis && !x_toward.empty())
    throw InputError(
        "--tool-x-toward: the targets lie on one line, so the turn about the tool "
        "axis is not calibrated and no x direction can be set from them");
  const StatusOr<Eigen::Matrix3d> tool_from_user = ToolFromUserFrame(targets, z_from, x_toward);
  if (!tool_from_user.ok()) throw InputError(ToolFrameFlagMessage(tool_from_user.status()));
  ToolFrameView view;
  view.observability = frame.observability;
  view.targets = targets;
  view.z_from = z_from;
  view.x_toward = x_toward;
  view.declared_flange_from_tool = frame.flange_from_tool;
  view.axis_in_tool = frame.axis_in_tool;
  view.axis_sigma_deg = frame.axis_sigma_deg;
  view.excluded_sightings = frame.excluded_sightings;
  view.user =
      InUserAxes(frame.flange_from_tool, frame.flange_from_tool_covariance, *tool_from_user);
  if (frame.observability == ToolFrameObservability::kAxis)
    view.user.axes_sigma_deg.setConstant(std::nan(""));
  return view;
}

std::vector<ReportKeyValue> ToolFrameRows(const ToolFrameView& view) {
  const Rigid3& f = view.user.flange_from_tool;
  const Eigen::Quaterniond q = CanonicalQuaternion(f.rotation);
  const Eigen::Vector3d abc = EulerZyxDegFromQuaternion(f.rotation);
  std::vector<ReportKeyValue> rows;
  rows.push_back({"frame", std::string(view.observability == ToolFrameObservability::kFull
                                           ? "full"
                                           : "axis only (collinear targets)") +
                               ", " + std::to_string(view.targets.size()) + " targets"});
  rows.push_back({"rotation q_wxyz", "[" + FormatFixed(q.w(), 6) + ", " + FormatFixed(q.x(), 6) +
                                         ", " + FormatFixed(q.y(), 6) + ", " +
                                         FormatFixed(q.z(), 6) + "]"});
  rows.push_back({"rotation abc_deg (Z-Y-X)", Vec(abc, 4)});
  const Eigen::Vector3d z_in_flange = f.rotation * Eigen::Vector3d::UnitZ();
  rows.push_back({"tool z in the flange", Vec(z_in_flange, 6)});
  if (view.observability == ToolFrameObservability::kFull) {
    rows.push_back({"sigma of tool x, y, z directions",
                    Deg(view.user.axes_sigma_deg.x()) + ", " + Deg(view.user.axes_sigma_deg.y()) +
                        ", " + Deg(view.user.axes_sigma_deg.z())});
  } else {
    rows.push_back({"sigma of the axis direction", Deg(view.axis_sigma_deg)});
    rows.push_back({"turn about the axis", "not calibrated (the smallest rotation onto it)"});
  }
  std::string convention = "as the targets are declared (dataset.json)";
  if (!view.z_from.empty() || !view.x_toward.empty()) {
    convention.clear();
    if (!view.z_from.empty()) convention += "z from target " + view.z_from + " to the TCP";
    if (!view.x_toward.empty())
      convention +=
          std::string(convention.empty() ? "" : "; ") + "x toward target " + view.x_toward;
  }
  rows.push_back({"convention", convention});
  return rows;
}

nlohmann::ordered_json ToolFrameJson(const ToolFrameView& view) {
  nlohmann::ordered_json j;
  j["frame"] = ToolFrameObservabilityName(view.observability);
  j["flange_from_tool"] = TransformJson(view.user.flange_from_tool);
  const Eigen::Vector3d& s = view.user.axes_sigma_deg;
  auto number_or_null = [](double x) -> nlohmann::ordered_json {
    return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
  };
  j["axes_sigma_deg"] = {
      {"x", number_or_null(s.x())}, {"y", number_or_null(s.y())}, {"z", number_or_null(s.z())}};
  j["axis_in_tool"] = VectorJson(view.axis_in_tool);
  j["axis_sigma_deg"] = view.axis_sigma_deg;
  nlohmann::ordered_json cov = nlohmann::ordered_json::array();
  for (int r = 0; r < 6; ++r) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (int c = 0; c < 6; ++c) row.push_back(view.user.covariance(r, c));
    cov.push_back(row);
  }
  j["covariance"] = cov;
  j["z_from"] = view.z_from;
  j["x_toward"] = view.x_toward;
  j["declared_flange_from_tool"] = TransformJson(view.declared_flange_from_tool);
  nlohmann::ordered_json targets = nlohmann::ordered_json::array();
  for (const ToolTarget& t : view.targets)
    targets.push_back({{"id", t.id}, {"position_in_tool_mm", VectorJson(t.p_in_tool)}});
  j["targets"] = targets;
  nlohmann::ordered_json excluded = nlohmann::ordered_json::array();
  for (const auto& [pose_id, target_id] : view.excluded_sightings)
    excluded.push_back({{"pose", pose_id}, {"target", target_id}});
  j["excluded_sightings"] = excluded;
  return j;
}

}  // namespace tcpcal::cli
