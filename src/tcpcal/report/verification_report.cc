#include "tcpcal/report/verification_report.h"

#include <algorithm>

#include "tcpcal/report/html.h"
#include "tcpcal/report/svg_chart.h"
#include "tcpcal/util/number_format.h"

namespace tcpcal {
namespace {

std::string Mm(double v) { return FormatFixed(v, 4); }

std::string OptionalMm(const std::optional<double>& v) { return v ? Mm(*v) : "-"; }

std::string WorkPointSection(const WorkPointWander& w, double tolerance_mm, bool several) {
  const TipWander& t = w.wander;
  std::string html =
      "<section><h2>" + EscapeHtml(several ? "Work point " + w.work_point : "The tip's wander") +
      "</h2><p class=\"" + (t.passed ? "pass" : "fail") + "\">" + EscapeHtml(t.verdict) + "</p>";
  html +=
      "<table><tr><th class=\"l\">figure</th><th>mm</th></tr><tr><td class=\"l\">RMS of "
      "|deviation|</td><td>" +
      Mm(t.rms_mm) + "</td></tr><tr><td class=\"l\">max |deviation| (pose " +
      EscapeHtml(t.max_pose) + ")</td><td>" + Mm(t.max_mm) +
      "</td></tr><tr><td class=\"l\">RMS along the tool axis</td><td>" +
      OptionalMm(t.along_axis_rms_mm) +
      "</td></tr><tr><td class=\"l\">max along the tool axis</td><td>" +
      OptionalMm(t.along_axis_max_mm) + "</td></tr><tr><td class=\"l\">tolerance</td><td>" +
      Mm(tolerance_mm) + "</td></tr></table>";
  std::vector<std::string> ids;
  BarSeries norm{.name = "|deviation|", .color = "#1f77b4", .values = {}};
  BarSeries along{.name = "|along the tool axis|", .color = "#ff7f0e", .values = {}};
  for (const TipWanderPose& p : t.poses) {
    ids.push_back(p.id);
    norm.values.push_back(p.deviation_mm);
    along.values.push_back(p.along_tool_axis_mm
                               ? std::optional<double>(std::abs(*p.along_tool_axis_mm))
                               : std::nullopt);
  }
  BarChartOptions chart;
  chart.title = "deviation of the tip from its mean position";
  chart.value_label = "mm";
  chart.reference_value = tolerance_mm;
  chart.reference_label = "tolerance";
  html += SvgBarChart(ids, {norm, along}, chart);
  html +=
      "<table><tr><th class=\"l\">pose</th><th>dx mm</th><th>dy mm</th><th>dz mm</th>"
      "<th>|d| mm</th><th>along axis mm</th></tr>";
  for (const TipWanderPose& p : t.poses) {
    html += "<tr><td class=\"l\">" + EscapeHtml(p.id) + "</td>";
    for (int i = 0; i < 3; ++i) html += "<td>" + Mm(p.deviation_in_sensor_mm[i]) + "</td>";
    html += "<td" + std::string(p.deviation_mm > tolerance_mm ? " class=\"fail\"" : "") + ">" +
            Mm(p.deviation_mm) + "</td><td>" + OptionalMm(p.along_tool_axis_mm) + "</td></tr>";
  }
  return html + "</table></section>";
}

}  // namespace

std::string VerificationReportHtml(const TipVerification& v, const VerificationReportInput& in) {
  std::string html =
      "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\"><head>"
      "<meta charset=\"utf-8\"/><title>TCP verification</title><style>body{font-family:"
      "sans-serif;margin:24px;max-width:920px}table{border-collapse:collapse;font-size:12px;"
      "margin:8px 0}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}td.l,th.l{"
      "text-align:left}.fail{color:#d62728;font-weight:bold}.pass{color:#2ca02c;font-weight:"
      "bold}.banner{font-size:20px;padding:8px}</style></head><body><h1>TCP verification</h1>";
  html += "<p class=\"banner " + std::string(v.passed ? "pass\">PASS" : "fail\">FAIL") + ": " +
          EscapeHtml(v.verdict) + "</p>";
  html += "<p>The controller reoriented the tool about the TCP it was told";
  if (in.tcp_mm) {
    html +=
        " [" + Mm(in.tcp_mm->x()) + ", " + Mm(in.tcp_mm->y()) + ", " + Mm(in.tcp_mm->z()) + "] mm";
  }
  if (!in.tool.empty()) html += " (tool " + EscapeHtml(in.tool) + ")";
  html +=
      "; the tip was measured in every pose. Its deviation from its mean position is what "
      "the controller does with that TCP, the robot's own kinematic errors included: no "
      "model is fitted. PASS when no pose deviates more than the tolerance.</p>";
  html += "<p>Data: " + EscapeHtml(in.source) + ", " + EscapeHtml(in.time_utc) + "</p>";
  for (const WorkPointWander& w : v.work_points)
    html += WorkPointSection(w, v.tolerance_mm, v.work_points.size() > 1);
  if (!v.notes.empty()) {
    html += "<section><h2>Notes</h2><ul>";
    for (const std::string& n : v.notes) html += "<li>" + EscapeHtml(n) + "</li>";
    html += "</ul></section>";
  }
  return html + "</body></html>\n";
}

}  // namespace tcpcal
