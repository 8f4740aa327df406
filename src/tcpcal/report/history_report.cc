#include "tcpcal/report/history_report.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "tcpcal/report/html.h"
#include "tcpcal/report/svg_chart.h"
#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

// The TCP a record was judged against, and the band's half-width.
struct Reference {
  Eigen::Vector3d tcp_mm;
  double tolerance_mm;
};

std::vector<Reference> References(const std::vector<HistoryRecord>& records,
                                  const HistoryReportOptions& options) {
  std::vector<Reference> out;
  for (const HistoryRecord& r : records) {
    // A verification's deviation is the tip's wander in the sensor frame, not a TCP change:
    // its reference is the TCP it verified.
    const Eigen::Vector3d reference = r.deviation_mm && r.command != "verify"
                                          ? Eigen::Vector3d(r.tcp_mm - *r.deviation_mm)
                                          : r.tcp_mm;
    out.push_back({reference, r.tolerance_mm.value_or(options.tolerance_mm)});
  }
  return out;
}

std::string Num(double x) { return FormatFixed(x, 2); }

}  // namespace

void HistoryReportOptions::Check() const {
  TCPCAL_CHECK(std::isfinite(tolerance_mm) && tolerance_mm >= 0.0);
}

std::string SvgDriftChart(const std::vector<HistoryRecord>& records, int axis,
                          const HistoryReportOptions& options) {
  options.Check();
  TCPCAL_CHECK(!records.empty() && axis >= 0 && axis < 3);
  const std::vector<Reference> refs = References(records, options);
  const int n = static_cast<int>(records.size());
  double lo = INFINITY, hi = -INFINITY;
  for (int i = 0; i < n; ++i) {
    const double v = records[i].tcp_mm[axis], s = records[i].tcp_sigma_mm[axis];
    lo = std::min({lo, v - s, refs[i].tcp_mm[axis] - refs[i].tolerance_mm});
    hi = std::max({hi, v + s, refs[i].tcp_mm[axis] + refs[i].tolerance_mm});
  }
  const double span = std::max(hi - lo, 1e-3);
  const double step = NiceTickStep(span * 1.2, 5);
  lo = std::floor((lo - 0.1 * span) / step) * step;
  hi = std::ceil((hi + 0.1 * span) / step) * step;

  const int width = 860, height = 240, left = 80, right = 20, top = 28, bottom = 44;
  const double plot_w = width - left - right, plot_h = height - top - bottom;
  const double slot = plot_w / n;
  auto x_of = [&](int i) { return left + slot * (i + 0.5); };
  auto y_of = [&](double v) { return top + plot_h * (hi - v) / (hi - lo); };
  const char axis_name = "xyz"[axis];

  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(width) +
                    "\" height=\"" + std::to_string(height) + "\" viewBox=\"0 0 " +
                    std::to_string(width) + " " + std::to_string(height) +
                    "\" font-family=\"sans-serif\" font-size=\"11\">";
  svg += "<text x=\"" + std::to_string(left) + "\" y=\"16\" font-size=\"13\">TCP " +
         std::string(1, axis_name) +
         " (mm, flange frame): value &#177; 1 sigma on the tolerance band</text>";
  // Bands, one slot per record.
  for (int i = 0; i < n; ++i) {
    const double r = refs[i].tcp_mm[axis], t = refs[i].tolerance_mm;
    svg += "<rect x=\"" + Num(left + slot * i) + "\" y=\"" + Num(y_of(r + t)) + "\" width=\"" +
           Num(slot) + "\" height=\"" + Num(std::max(y_of(r - t) - y_of(r + t), 0.5)) +
           "\" fill=\"#2ca02c\" fill-opacity=\"0.12\"/>";
    svg += "<line x1=\"" + Num(left + slot * i) + "\" x2=\"" + Num(left + slot * (i + 1)) +
           "\" y1=\"" + Num(y_of(r)) + "\" y2=\"" + Num(y_of(r)) +
           "\" stroke=\"#2ca02c\" stroke-dasharray=\"4 3\"/>";
  }
  // Axes and ticks.
  svg += "<rect x=\"" + std::to_string(left) + "\" y=\"" + std::to_string(top) + "\" width=\"" +
         Num(plot_w) + "\" height=\"" + Num(plot_h) + "\" fill=\"none\" stroke=\"#444\"/>";
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step))));
  for (double v = lo; v <= hi + 1e-9 * step; v += step) {
    svg += "<line x1=\"" + std::to_string(left - 4) + "\" x2=\"" + std::to_string(left) +
           "\" y1=\"" + Num(y_of(v)) + "\" y2=\"" + Num(y_of(v)) + "\" stroke=\"#444\"/>";
    svg += "<text x=\"" + std::to_string(left - 6) + "\" y=\"" + Num(y_of(v) + 4) +
           "\" text-anchor=\"end\">" + FormatFixed(v, decimals) + "</text>";
  }
  // Records.
  for (int i = 0; i < n; ++i) {
    const HistoryRecord& r = records[i];
    const double v = r.tcp_mm[axis], s = r.tcp_sigma_mm[axis];
    const bool check = r.command == "check" || r.command == "verify";
    const std::string color = r.status == "fail" || r.status == "refused" || r.status == "failed"
                                  ? "#d62728"
                              : check ? "#2ca02c"
                                      : "#1f77b4";
    svg += "<g><title>" +
           EscapeHtml("#" + std::to_string(r.id) + " " + r.time_utc + " " + r.command + " " +
                      r.status + ": " + FormatFixed(v, 4) + " +- " + FormatFixed(s, 4) + " mm") +
           "</title>";
    svg += "<line x1=\"" + Num(x_of(i)) + "\" x2=\"" + Num(x_of(i)) + "\" y1=\"" +
           Num(y_of(v - s)) + "\" y2=\"" + Num(y_of(v + s)) + "\" stroke=\"" + color + "\"/>";
    if (check) {
      svg += "<circle cx=\"" + Num(x_of(i)) + "\" cy=\"" + Num(y_of(v)) + "\" r=\"4\" fill=\"" +
             color + "\"/>";
    } else {
      svg += "<rect x=\"" + Num(x_of(i) - 4) + "\" y=\"" + Num(y_of(v) - 4) +
             "\" width=\"8\" height=\"8\" fill=\"" + color + "\"/>";
    }
    svg += "</g>";
    svg += "<text x=\"" + Num(x_of(i)) + "\" y=\"" + std::to_string(height - bottom + 14) +
           "\" text-anchor=\"middle\">#" + std::to_string(r.id) + "</text>";
    svg += "<text x=\"" + Num(x_of(i)) + "\" y=\"" + std::to_string(height - bottom + 28) +
           "\" text-anchor=\"middle\" fill=\"#666\">" + EscapeHtml(r.time_utc.substr(0, 10)) +
           "</text>";
  }
  svg += "</svg>";
  return svg;
}

std::string HistoryReportHtml(const std::vector<HistoryRecord>& records,
                              const HistoryReportOptions& options) {
  options.Check();
  std::vector<std::string> tools;
  std::map<std::string, std::vector<HistoryRecord>> by_tool;
  for (const HistoryRecord& r : records) {
    if (!by_tool.count(r.tool)) tools.push_back(r.tool);
    by_tool[r.tool].push_back(r);
  }
  std::string html =
      "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\"><head>"
      "<meta charset=\"utf-8\"/><meta name=\"generator\" content=\"tcpcal\"/><title>" +
      EscapeHtml(options.title) +
      "</title><style>body{font-family:sans-serif;margin:24px;max-width:920px}"
      "table{border-collapse:collapse;font-size:12px}td,th{border:1px solid #ccc;padding:2px "
      "6px;text-align:right}td.l,th.l{text-align:left}.fail{color:#d62728;font-weight:bold}"
      "</style></head><body><h1>" +
      EscapeHtml(options.title) + "</h1><p>" + EscapeHtml(options.source) + ": " +
      std::to_string(records.size()) +
      " records. Squares: calibrations; circles: checks and verifications (red: FAIL, refused or a "
      "failed gate). "
      "Bars: &#177; 1 sigma. Band: the reference each record was judged against &#177; the "
      "tolerance (a check's own, else " +
      FormatFixed(options.tolerance_mm, 3) + " mm).</p>";
  if (records.empty()) html += "<p>No records.</p>";
  for (const std::string& tool : tools) {
    const std::vector<HistoryRecord>& rs = by_tool[tool];
    html += "<h2>Tool " + EscapeHtml(tool) + "</h2>";
    for (int axis = 0; axis < 3; ++axis)
      html += "<div>" + SvgDriftChart(rs, axis, options) + "</div>";
    html +=
        "<table><tr><th>id</th><th class=\"l\">time (UTC)</th><th class=\"l\">command</th>"
        "<th class=\"l\">status</th><th>x mm</th><th>y mm</th><th>z mm</th><th>|deviation| "
        "mm</th><th class=\"l\">input digest</th></tr>";
    for (const HistoryRecord& r : rs) {
      const bool bad = r.status == "fail" || r.status == "refused" || r.status == "failed";
      html += "<tr><td>" + std::to_string(r.id) + "</td><td class=\"l\">" + EscapeHtml(r.time_utc) +
              "</td><td class=\"l\">" + EscapeHtml(r.command) + "</td><td class=\"l" +
              std::string(bad ? " fail" : "") + "\">" + EscapeHtml(r.status) + "</td>";
      for (int k = 0; k < 3; ++k) html += "<td>" + FormatFixed(r.tcp_mm[k], 4) + "</td>";
      html += "<td>" + (r.deviation_mm ? FormatFixed(r.deviation_mm->norm(), 4) : "-") +
              "</td><td class=\"l\">" + EscapeHtml(r.input_digest) + "</td></tr>";
    }
    html += "</table>";
  }
  html += "</body></html>\n";
  return html;
}

}  // namespace tcpcal
