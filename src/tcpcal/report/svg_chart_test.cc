#include "tcpcal/report/svg_chart.h"

#include <gtest/gtest.h>

#include "tcpcal/report/testing/xml_check.h"
#include "tcpcal/util/testing/count_occurrences.h"

namespace tcpcal {
namespace {

using testing::CountOccurrences;

TEST(SvgChartTest, NiceTickStepIsOneTwoOrFiveTimesAPowerOfTen) {
  EXPECT_DOUBLE_EQ(NiceTickStep(1.0, 5), 0.2);
  EXPECT_DOUBLE_EQ(NiceTickStep(0.13, 5), 0.05);
  EXPECT_DOUBLE_EQ(NiceTickStep(7.0, 5), 2.0);
  EXPECT_DOUBLE_EQ(NiceTickStep(42.0, 5), 10.0);
  for (double max = 1e-4; max < 1e4; max *= 1.37) {
    const double step = NiceTickStep(max, 5);
    EXPECT_LE(max / step, 5.0 + 1e-9) << max;
    EXPECT_GT(max / step, 1.0) << max;  // never a single interval for the whole axis
  }
}

TEST(SvgChartTest, BarChartHasOneBarPerValueAndHighlights) {
  BarChartOptions options;
  options.title = "residuals <px>";
  options.value_label = "|r| (px)";
  options.highlight = {"", "rejected", ""};
  options.reference_value = 0.07;
  options.reference_label = "expected";
  const std::string svg = SvgBarChart(
      {"t01", "t02", "o&1"},
      {{"left", "#00f", {0.05, 2.5, 0.04}}, {"right", "#f80", {0.03, std::nullopt, 0.06}}},
      options);
  EXPECT_EQ(testing::XmlWellFormednessError(svg), "");
  EXPECT_EQ(CountOccurrences(svg, "<title>"),
            5);  // one tooltip per bar; the missing value draws nothing
  EXPECT_NE(svg.find("t02 left: 2.5000"), std::string::npos);
  EXPECT_NE(svg.find("o&amp;1"), std::string::npos);
  EXPECT_NE(svg.find("residuals &lt;px&gt;"), std::string::npos);
  EXPECT_NE(svg.find(">rejected<"), std::string::npos);
  // The y axis reaches the largest bar: ticks every 0.5 up to 2.5, none beyond.
  EXPECT_NE(svg.find(">2.5<"), std::string::npos);
  EXPECT_EQ(svg.find(">3.0<"), std::string::npos);
}

TEST(SvgChartTest, ScatterIsSymmetricAndEscapesLabels) {
  ScatterOptions options;
  options.circles = {0.05, 0.15};
  options.circle_labels = {"1s", "3s"};
  ScatterSeries s{"left", "#00f", false, {{0.01, -0.02}, {-0.3, 0.1}}, {"a<b", "c"}, {false, true}};
  const std::string svg = SvgScatter({s}, options);
  EXPECT_EQ(testing::XmlWellFormednessError(svg), "");
  EXPECT_NE(svg.find("a&lt;b"), std::string::npos);
  // Limits cover the largest |coordinate| 0.3 on both sides.
  EXPECT_NE(svg.find(">-0.4<"), std::string::npos);
  EXPECT_NE(svg.find(">0.4<"), std::string::npos);
}

}  // namespace
}  // namespace tcpcal
