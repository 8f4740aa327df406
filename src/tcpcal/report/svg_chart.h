// Small static SVG charts for the HTML report: grouped bars per category (per-pose residuals)
// and a scatter of 2-D vectors about the origin (residual vectors du, dv). Pure text output:
// an <svg> element with inline presentation attributes, no scripts, no external references,
// well-formed XML. Values are drawn in the units given; axis ticks are "nice" (1, 2, 5 x 10^k).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace tcpcal {

// Tick spacing for an axis from 0 to `max_value` (> 0) with about `target_ticks` intervals:
// the smallest of 1, 2, 5 x 10^k giving at most that many.
double NiceTickStep(double max_value, int target_ticks = 5);

struct BarSeries {
  std::string name;   // legend text
  std::string color;  // CSS colour, e.g. "#1f77b4"
  // One value per category, >= 0 (bars grow up from 0); nullopt draws nothing (no data).
  std::vector<std::optional<double>> values;
};

struct BarChartOptions {
  std::string title;        // drawn above the plot; empty: none
  std::string value_label;  // y-axis label including the unit, e.g. "|residual| (px)"
  int width_px = 860;       // the whole SVG
  int height_px = 260;
  // Categories drawn with a tinted background and this label below their name (e.g. the
  // rejected poses); empty string: not highlighted. Same length as the categories or empty.
  std::vector<std::string> highlight;
  // A horizontal dashed reference line (e.g. the expected noise), with its label.
  std::optional<double> reference_value;
  std::string reference_label;
  void Check() const;
};

// Grouped bars: for each category one bar per series, side by side. Every series has one value
// per category (CHECKed). Each bar carries a <title> with its exact value (a hover tooltip).
std::string SvgBarChart(const std::vector<std::string>& categories,
                        const std::vector<BarSeries>& series, const BarChartOptions& options);

struct ScatterSeries {
  std::string name;
  std::string color;
  bool square = false;  // marker: square, else circle
  std::vector<Eigen::Vector2d> points;
  std::vector<std::string> labels;  // tooltip per point (same length) or empty
  std::vector<bool> highlight;      // drawn hollow with a red ring (same length) or empty
};

struct ScatterOptions {
  std::string title;
  std::string x_label;  // e.g. "du (px)"
  std::string y_label;
  int size_px = 340;  // square SVG
  // When true y grows downward (image coordinates: +v is down), else up.
  bool y_down = true;
  // Dashed circles at these radii (e.g. 1 and 3 sigma), labelled.
  std::vector<double> circles;
  std::vector<std::string> circle_labels;
  void Check() const;
};

// Scatter of vectors about the origin with equal scales on both axes, symmetric limits that
// include every point and circle.
std::string SvgScatter(const std::vector<ScatterSeries>& series, const ScatterOptions& options);

}  // namespace tcpcal
