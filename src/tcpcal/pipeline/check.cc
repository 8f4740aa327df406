#include "tcpcal/pipeline/check.h"

#include <cmath>

#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

bool AxisTestable(const CheckMeasurements& m, const CellFile& cell) {
  return cell.tool.frame != "position" && m.images && m.images->targets.size() >= 2;
}

// The turn of the tool axis from the stored one, when testable; notes say why not otherwise.
std::optional<AxisCheck> CheckAxis(const std::optional<ImageDataset>& images, const CellFile& cell,
                                   const NoiseModel& noise, const ToolAxisDeviationOptions& options,
                                   std::vector<std::string>* notes) {
  const bool several = images && images->targets.size() >= 2;
  if (cell.tool.frame == "position") {
    if (several)
      notes->push_back(
          "the cell file stores the TCP only (its calibration had one target): the "
          "tool axis is not checked; re-calibrate with the targets for that");
    return std::nullopt;
  }
  if (!several) {
    notes->push_back(
        "the check data have one target: the tool axis stored in the cell file is "
        "not checked (a dataset folder with the tool's targets checks it)");
    return std::nullopt;
  }
  ToolFrameOptions frame;
  frame.known_sensor_from_base = cell.sensor_from_base;
  frame.known_sensor_from_base_covariance = cell.sensor_from_base_covariance;
  AxisCheck out;
  out.targets = images->targets;
  const StatusOr<ToolFrameEstimate> now =
      EstimateToolFrame(images->rig, out.targets, images->ToolSamples(), noise, frame);
  if (!now.ok()) {
    notes->push_back("the tool axis gives no check: " + now.status().message());
    return std::nullopt;
  }
  out.now = *now;
  out.deviation = CompareToolAxis(now->flange_from_tool, now->flange_from_tool_covariance,
                                  cell.tool.flange_from_tool, cell.tool.flange_from_tool_covariance,
                                  cell.tool.axis_in_tool, options);
  if (!out.deviation.warning.empty()) notes->push_back(out.deviation.warning);
  return out;
}

}  // namespace

void ToolCheckOptions::Check() const {
  TCPCAL_CHECK(std::isfinite(tolerance_mm) && tolerance_mm >= 0.0);
  TCPCAL_CHECK(std::isfinite(tolerance_deg) && tolerance_deg >= 0.0);
  TCPCAL_CHECK(significance > 0.0 && significance < 1.0);
  noise.Check();
  robust_start.Check();
}

double SignificancePerTest(double significance, bool axis_tested) {
  return axis_tested ? significance / 2.0 : significance;
}

namespace {

// The robust start with the cell known (calib/robust_start.h): with three or more check poses, a
// pose whose TCP lies far from where the others agree it is (a typo in its pose row, a swapped
// image) is named in the notes and left out of the verdict. A moved tool moves every pose alike
// and is what the check reports.
void ExcludeGrossOutliers(const TcpEstimate& reference, const ToolCheckOptions& options,
                          ToolCheck* out) {
  std::vector<std::string> ids;
  std::vector<PointSample> points;
  for (size_t i = 0; i < out->poses.size(); ++i) {
    const TcpCheck& c = out->poses[i];
    ids.push_back(c.id);
    points.push_back({c.id, out->base_from_flange[i], std::nullopt, c.measured_in_sensor,
                      c.deviation_covariance_mm2});
  }
  const RobustStart start = FindRobustStartKnownCell(ids, points, reference.sensor_from_base,
                                                     options.noise, options.robust_start);
  if (start.excluded_ids.empty()) return;
  ToolCheck kept = *out;
  kept.poses.clear();
  kept.base_from_flange.clear();
  for (size_t i = 0; i < out->poses.size(); ++i) {
    if (start.excluded[i]) continue;
    kept.poses.push_back(out->poses[i]);
    kept.base_from_flange.push_back(out->base_from_flange[i]);
  }
  kept.excluded_poses = start.excluded_ids;
  for (const std::string& w : start.warnings) kept.notes.push_back(w);
  *out = std::move(kept);
}

}  // namespace

StatusOr<ToolCheck> CheckTool(const CheckMeasurements& m, const CellFile& cell,
                              const ToolCheckOptions& options) {
  options.Check();
  ToolCheck out;
  out.notes = m.notes;
  const TcpEstimate reference = cell.Estimate();
  auto add = [&](const std::string& id, const Rigid3& pose, const StatusOr<TcpCheck>& check) {
    if (!check.ok()) {
      out.notes.push_back("pose " + id + " gives no check: " + check.status().message());
      return;
    }
    out.poses.push_back(*check);
    out.base_from_flange.push_back(pose);
  };
  if (m.images) {
    for (const PixelSample& s : m.images->Samples())
      add(s.id, s.base_from_flange, CheckTcp(m.images->rig, s, reference, options.noise));
  }
  if (!m.pixels.empty()) TCPCAL_CHECK_MSG(cell.rig.has_value(), "pixels need the cell's rig");
  for (const PixelSample& s : m.pixels)
    add(s.id, s.base_from_flange, CheckTcp(*cell.rig, s, reference, options.noise));
  for (const PointSample& s : m.points)
    add(s.id, s.base_from_flange, CheckTcp(s, reference, options.noise));
  for (const std::string& id : m.unmeasured_poses)
    out.notes.push_back("pose " + id + " has no measurement");
  if (out.poses.empty()) {
    std::string message = "no pose gives a check";
    for (const std::string& n : out.notes) message += "; " + n;
    return Status(StatusCode::kNotFound, message);
  }
  ExcludeGrossOutliers(reference, options, &out);
  out.tolerance_mm = options.tolerance_mm;
  out.tolerance_deg = options.tolerance_deg;
  out.significance = options.significance;
  out.significance_per_test = SignificancePerTest(options.significance, AxisTestable(m, cell));
  TcpDeviationOptions tcp_options;
  tcp_options.tolerance_mm = options.tolerance_mm;
  tcp_options.significance = out.significance_per_test;
  out.tcp = CombineTcpChecks(out.poses, out.base_from_flange, reference, tcp_options);
  if (!out.tcp.warning.empty()) out.notes.push_back(out.tcp.warning);
  ToolAxisDeviationOptions axis_options;
  axis_options.tolerance_deg = options.tolerance_deg;
  axis_options.significance = out.significance_per_test;
  out.axis = CheckAxis(m.images, cell, options.noise, axis_options, &out.notes);
  out.passed = out.tcp.passed && (!out.axis || out.axis->deviation.passed);
  out.verdict = out.tcp.verdict + (out.axis ? "; " + out.axis->deviation.verdict : "");
  out.corrected_flange_from_tool = Rigid3::Translation(out.tcp.current_tcp_mm);
  if (out.axis) {
    ToolFrameEstimate now = out.axis->now;
    now.flange_from_tool.translation = out.tcp.current_tcp_mm;
    if (now.observability == ToolFrameObservability::kAxis && !cell.tool.x_toward.empty())
      return InvalidArgument(
          "the cell file's x_toward: the targets lie on one line, so the turn about the tool "
          "axis is not calibrated and no x direction can be set from them");
    const StatusOr<Eigen::Matrix3d> tool_from_user =
        ToolFromUserFrame(out.axis->targets, cell.tool.z_from, cell.tool.x_toward);
    if (!tool_from_user.ok())
      return InvalidArgument("the cell file's " + tool_from_user.status().message());
    out.corrected_flange_from_tool =
        InUserAxes(now.flange_from_tool, now.flange_from_tool_covariance, *tool_from_user)
            .flange_from_tool;
  }
  return out;
}

}  // namespace tcpcal
