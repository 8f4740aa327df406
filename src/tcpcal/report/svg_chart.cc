#include "tcpcal/report/svg_chart.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "tcpcal/report/html.h"
#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

// Coordinates are written with 0.1 px resolution: finer is invisible and bloats the file.
std::string C(double v) { return FormatFixed(v, 1); }

// Tick labels with just enough decimals for the step.
std::string TickLabel(double value, double step) {
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  return FormatFixed(value, decimals);
}

constexpr const char* kFont = "font-family=\"sans-serif\"";
constexpr const char* kAxisColor = "#555";
constexpr const char* kGridColor = "#e3e3e3";
constexpr const char* kHighlightFill = "#fde2e1";
constexpr const char* kHighlightText = "#b42318";

}  // namespace

double NiceTickStep(double max_value, int target_ticks) {
  TCPCAL_CHECK(max_value > 0.0 && std::isfinite(max_value) && target_ticks >= 1);
  const double raw = max_value / target_ticks;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * decade >= raw * (1.0 - 1e-12)) return m * decade;
  }
  return 10.0 * decade;
}

void BarChartOptions::Check() const {
  TCPCAL_CHECK(width_px >= 200 && height_px >= 120);
  TCPCAL_CHECK(!reference_value || (std::isfinite(*reference_value) && *reference_value >= 0.0));
}

void ScatterOptions::Check() const {
  TCPCAL_CHECK(size_px >= 150);
  TCPCAL_CHECK(circle_labels.empty() || circle_labels.size() == circles.size());
  for (double r : circles) TCPCAL_CHECK(std::isfinite(r) && r > 0.0);
}

std::string SvgBarChart(const std::vector<std::string>& categories,
                        const std::vector<BarSeries>& series, const BarChartOptions& options) {
  options.Check();
  TCPCAL_CHECK(!categories.empty() && !series.empty());
  TCPCAL_CHECK(options.highlight.empty() || options.highlight.size() == categories.size());
  double max_value = options.reference_value.value_or(0.0);
  for (const BarSeries& s : series) {
    TCPCAL_CHECK(s.values.size() == categories.size());
    for (const auto& v : s.values) {
      if (!v) continue;
      TCPCAL_CHECK(std::isfinite(*v) && *v >= 0.0);
      max_value = std::max(max_value, *v);
    }
  }
  if (!(max_value > 0.0)) max_value = 1.0;
  const double step = NiceTickStep(max_value, 5);
  const double y_max = std::ceil(max_value / step - 1e-9) * step;

  const int n = static_cast<int>(categories.size());
  const bool rotate_labels = n > 16;
  const double left = 64, right = 16, top = options.title.empty() ? 28 : 44;
  const double bottom = rotate_labels ? 70 : 52;
  const double w = options.width_px, h = options.height_px;
  const double plot_w = w - left - right, plot_h = h - top - bottom;
  const double cw = plot_w / n;
  auto y_of = [&](double v) { return top + plot_h * (1.0 - v / y_max); };

  std::ostringstream svg;
  svg << "<svg class=\"chart\" width=\"" << w << "\" height=\"" << h << "\" viewBox=\"0 0 " << w
      << " " << h << "\" role=\"img\">";
  if (!options.title.empty()) {
    svg << "<text x=\"" << left << "\" y=\"18\" " << kFont
        << " font-size=\"14\" font-weight=\"bold\" fill=\"#222\">" << EscapeHtml(options.title)
        << "</text>";
  }
  // Highlighted categories first, under everything else.
  for (int i = 0; i < n; ++i) {
    if (options.highlight.empty() || options.highlight[i].empty()) continue;
    svg << "<rect x=\"" << C(left + i * cw) << "\" y=\"" << C(top) << "\" width=\"" << C(cw)
        << "\" height=\"" << C(plot_h) << "\" fill=\"" << kHighlightFill << "\"/>";
  }
  // Grid and y ticks.
  for (double v = 0.0; v <= y_max * (1.0 + 1e-9); v += step) {
    const double y = y_of(v);
    svg << "<line x1=\"" << C(left) << "\" y1=\"" << C(y) << "\" x2=\"" << C(left + plot_w)
        << "\" y2=\"" << C(y) << "\" stroke=\"" << (v == 0.0 ? kAxisColor : kGridColor)
        << "\" stroke-width=\"1\"/>";
    svg << "<text x=\"" << C(left - 6) << "\" y=\"" << C(y + 4) << "\" " << kFont
        << " font-size=\"11\" text-anchor=\"end\" fill=\"" << kAxisColor << "\">"
        << TickLabel(v, step) << "</text>";
  }
  svg << "<text transform=\"translate(14," << C(top + plot_h / 2) << ") rotate(-90)\" " << kFont
      << " font-size=\"12\" text-anchor=\"middle\" fill=\"#333\">"
      << EscapeHtml(options.value_label) << "</text>";
  // Bars.
  const int ns = static_cast<int>(series.size());
  const double group_w = 0.72 * cw, bar_w = group_w / ns;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < ns; ++k) {
      const auto& v = series[k].values[i];
      if (!v) continue;
      const double x = left + i * cw + (cw - group_w) / 2 + k * bar_w;
      const double y = y_of(*v);
      svg << "<rect x=\"" << C(x) << "\" y=\"" << C(y) << "\" width=\"" << C(bar_w * 0.92)
          << "\" height=\"" << C(top + plot_h - y) << "\" fill=\"" << EscapeHtml(series[k].color)
          << "\"><title>" << EscapeHtml(categories[i] + " " + series[k].name + ": ")
          << FormatFixed(*v, 4) << "</title></rect>";
    }
    const double cx = left + (i + 0.5) * cw;
    const double ly = top + plot_h + 15;
    const bool hl = !options.highlight.empty() && !options.highlight[i].empty();
    if (rotate_labels) {
      svg << "<text transform=\"translate(" << C(cx + 3) << "," << C(ly - 4) << ") rotate(-50)\" "
          << kFont << " font-size=\"10\" text-anchor=\"end\" fill=\""
          << (hl ? kHighlightText : "#333") << "\">" << EscapeHtml(categories[i]) << "</text>";
    } else {
      svg << "<text x=\"" << C(cx) << "\" y=\"" << C(ly) << "\" " << kFont
          << " font-size=\"11\" text-anchor=\"middle\" fill=\"" << (hl ? kHighlightText : "#333")
          << "\">" << EscapeHtml(categories[i]) << "</text>";
      if (hl) {
        svg << "<text x=\"" << C(cx) << "\" y=\"" << C(ly + 13) << "\" " << kFont
            << " font-size=\"9\" text-anchor=\"middle\" fill=\"" << kHighlightText << "\">"
            << EscapeHtml(options.highlight[i]) << "</text>";
      }
    }
  }
  if (options.reference_value) {
    const double y = y_of(*options.reference_value);
    svg << "<line x1=\"" << C(left) << "\" y1=\"" << C(y) << "\" x2=\"" << C(left + plot_w)
        << "\" y2=\"" << C(y) << "\" stroke=\"#444\" stroke-width=\"1\" stroke-dasharray=\"5 4\"/>";
    svg << "<text x=\"" << C(left + plot_w - 4) << "\" y=\"" << C(y - 4) << "\" " << kFont
        << " font-size=\"10\" text-anchor=\"end\" fill=\"#444\">"
        << EscapeHtml(options.reference_label) << "</text>";
  }
  // Legend, top right.
  double lx = w - right;
  for (int k = ns - 1; k >= 0; --k) {
    const double text_w = 7.0 * series[k].name.size() + 8;
    lx -= text_w + 14;
    svg << "<rect x=\"" << C(lx) << "\" y=\"" << C(top - 17)
        << "\" width=\"10\" height=\"10\" fill=\"" << EscapeHtml(series[k].color)
        << "\"/><text x=\"" << C(lx + 14) << "\" y=\"" << C(top - 8) << "\" " << kFont
        << " font-size=\"11\" fill=\"#333\">" << EscapeHtml(series[k].name) << "</text>";
  }
  svg << "</svg>";
  return svg.str();
}

std::string SvgScatter(const std::vector<ScatterSeries>& series, const ScatterOptions& options) {
  options.Check();
  double lim = 0.0;
  for (const ScatterSeries& s : series) {
    TCPCAL_CHECK(s.labels.empty() || s.labels.size() == s.points.size());
    TCPCAL_CHECK(s.highlight.empty() || s.highlight.size() == s.points.size());
    for (const Eigen::Vector2d& p : s.points) {
      TCPCAL_CHECK(p.allFinite());
      lim = std::max(lim, p.cwiseAbs().maxCoeff());
    }
  }
  for (double r : options.circles) lim = std::max(lim, r);
  if (!(lim > 0.0)) lim = 1.0;
  const double step = NiceTickStep(lim * 1.05, 3);
  lim = std::ceil(lim * 1.05 / step - 1e-9) * step;

  const double size = options.size_px;
  const double left = 56, right = 12, top = options.title.empty() ? 28 : 44, bottom = 40;
  const double plot = std::min(size - left - right, size - top - bottom);
  const double scale = plot / (2 * lim);
  const double ox = left + plot / 2, oy = top + plot / 2;
  auto sx = [&](double x) { return ox + x * scale; };
  auto sy = [&](double y) { return options.y_down ? oy + y * scale : oy - y * scale; };

  std::ostringstream svg;
  const double height = top + plot + bottom;
  svg << "<svg class=\"chart\" width=\"" << size << "\" height=\"" << C(height)
      << "\" viewBox=\"0 0 " << size << " " << C(height) << "\" role=\"img\">";
  if (!options.title.empty()) {
    svg << "<text x=\"" << left << "\" y=\"18\" " << kFont
        << " font-size=\"14\" font-weight=\"bold\" fill=\"#222\">" << EscapeHtml(options.title)
        << "</text>";
  }
  svg << "<rect x=\"" << C(left) << "\" y=\"" << C(top) << "\" width=\"" << C(plot)
      << "\" height=\"" << C(plot) << "\" fill=\"#fbfbfb\" stroke=\"" << kGridColor << "\"/>";
  const int num_ticks = static_cast<int>(std::round(lim / step));
  for (int t = -num_ticks; t <= num_ticks; ++t) {
    const double v = t * step;
    const char* color = t == 0 ? "#999" : kGridColor;
    svg << "<line x1=\"" << C(sx(v)) << "\" y1=\"" << C(top) << "\" x2=\"" << C(sx(v)) << "\" y2=\""
        << C(top + plot) << "\" stroke=\"" << color << "\"/>";
    svg << "<line x1=\"" << C(left) << "\" y1=\"" << C(sy(v)) << "\" x2=\"" << C(left + plot)
        << "\" y2=\"" << C(sy(v)) << "\" stroke=\"" << color << "\"/>";
    svg << "<text x=\"" << C(sx(v)) << "\" y=\"" << C(top + plot + 14) << "\" " << kFont
        << " font-size=\"10\" text-anchor=\"middle\" fill=\"" << kAxisColor << "\">"
        << TickLabel(v, step) << "</text>";
    svg << "<text x=\"" << C(left - 5) << "\" y=\"" << C(sy(v) + 3.5) << "\" " << kFont
        << " font-size=\"10\" text-anchor=\"end\" fill=\"" << kAxisColor << "\">"
        << TickLabel(v, step) << "</text>";
  }
  svg << "<text x=\"" << C(ox) << "\" y=\"" << C(top + plot + 32) << "\" " << kFont
      << " font-size=\"12\" text-anchor=\"middle\" fill=\"#333\">" << EscapeHtml(options.x_label)
      << "</text>";
  svg << "<text transform=\"translate(14," << C(oy) << ") rotate(-90)\" " << kFont
      << " font-size=\"12\" text-anchor=\"middle\" fill=\"#333\">" << EscapeHtml(options.y_label)
      << "</text>";
  for (size_t c = 0; c < options.circles.size(); ++c) {
    const double r = options.circles[c] * scale;
    svg << "<circle cx=\"" << C(ox) << "\" cy=\"" << C(oy) << "\" r=\"" << C(r)
        << "\" fill=\"none\" stroke=\"#777\" stroke-dasharray=\"4 3\"/>";
    if (!options.circle_labels.empty()) {
      svg << "<text x=\"" << C(ox + r * 0.7071 + 2) << "\" y=\"" << C(oy - r * 0.7071 - 2) << "\" "
          << kFont << " font-size=\"10\" fill=\"#555\">" << EscapeHtml(options.circle_labels[c])
          << "</text>";
    }
  }
  for (const ScatterSeries& s : series) {
    const std::string color = EscapeHtml(s.color);
    for (size_t i = 0; i < s.points.size(); ++i) {
      const bool hl = !s.highlight.empty() && s.highlight[i];
      const double x = sx(s.points[i].x()), y = sy(s.points[i].y());
      const std::string style = hl ? "fill=\"none\" stroke=\"" + color + "\" stroke-width=\"2\""
                                   : "fill=\"" + color + "\" fill-opacity=\"0.85\"";
      if (s.square) {
        svg << "<rect x=\"" << C(x - 4) << "\" y=\"" << C(y - 4) << "\" width=\"8\" height=\"8\" "
            << style << ">";
      } else {
        svg << "<circle cx=\"" << C(x) << "\" cy=\"" << C(y) << "\" r=\"4.5\" " << style << ">";
      }
      if (!s.labels.empty()) svg << "<title>" << EscapeHtml(s.labels[i]) << "</title>";
      svg << (s.square ? "</rect>" : "</circle>");
      if (hl) {
        svg << "<circle cx=\"" << C(x) << "\" cy=\"" << C(y) << "\" r=\"8\" fill=\"none\" stroke=\""
            << kHighlightText << "\" stroke-width=\"1.5\"/>";
      }
    }
  }
  // Legend under the title, right-aligned.
  double lx = size - right;
  for (int k = static_cast<int>(series.size()) - 1; k >= 0; --k) {
    lx -= 7.0 * series[k].name.size() + 22;
    const std::string color = EscapeHtml(series[k].color);
    if (series[k].square) {
      svg << "<rect x=\"" << C(lx) << "\" y=\"" << C(top - 16)
          << "\" width=\"8\" height=\"8\" fill=\"" << color << "\"/>";
    } else {
      svg << "<circle cx=\"" << C(lx + 4) << "\" cy=\"" << C(top - 12) << "\" r=\"4.5\" fill=\""
          << color << "\"/>";
    }
    svg << "<text x=\"" << C(lx + 13) << "\" y=\"" << C(top - 8) << "\" " << kFont
        << " font-size=\"11\" fill=\"#333\">" << EscapeHtml(series[k].name) << "</text>";
  }
  svg << "</svg>";
  return svg.str();
}

}  // namespace tcpcal
