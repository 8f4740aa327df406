#include "tcpcal/report/history_report.h"

#include <gtest/gtest.h>

#include "tcpcal/report/testing/xml_check.h"

namespace tcpcal {
namespace {

std::vector<HistoryRecord> Records() {
  std::vector<HistoryRecord> rs;
  auto add = [&](const std::string& command, const std::string& status, double x,
                 std::optional<double> dev_x, const std::string& tool = "torch-1") {
    HistoryRecord r;
    r.id = static_cast<std::int64_t>(rs.size()) + 1;
    r.time_utc = "2026-12-1" + std::to_string(rs.size()) + "T06:00:00Z";
    r.command = command;
    r.status = status;
    r.tool = tool;
    r.tcp_mm = Eigen::Vector3d(x, 0.2, 165.5);
    r.tcp_sigma_mm = Eigen::Vector3d::Constant(0.02);
    if (dev_x) r.deviation_mm = Eigen::Vector3d(*dev_x, 0, 0);
    if (command == "check") r.tolerance_mm = 0.1;
    r.input_digest = "0123456789abcdef";
    rs.push_back(r);
  };
  add("calibrate", "ok", 0.15, std::nullopt);
  add("check", "pass", 0.17, 0.02);
  add("check", "fail", 0.95, 0.80);
  add("recalibrate", "ok", 0.94, 0.79);
  add("check", "pass", 0.93, -0.01);
  add("calibrate", "ok", 1.0, std::nullopt, "gun <2>");
  return rs;
}

TEST(HistoryReport, IsWellFormedWithAChartPerComponentAndTool) {
  const std::string html = HistoryReportHtml(Records(), {});
  EXPECT_EQ(testing::XmlWellFormednessError(html), "");
  size_t charts = 0;
  for (size_t at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at + 1))
    ++charts;
  EXPECT_EQ(charts, 6u);  // 2 tools x 3 components
  EXPECT_NE(html.find("Tool gun &lt;2&gt;"), std::string::npos);
  EXPECT_NE(html.find("class=\"l fail\">fail"), std::string::npos);
}

// The y of every dashed reference line of a drift chart, in drawing order.
std::vector<std::string> ReferenceLineHeights(const std::string& svg) {
  std::vector<std::string> y1;
  for (size_t at = svg.find("stroke-dasharray"); at != std::string::npos;
       at = svg.find("stroke-dasharray", at + 1)) {
    const size_t start = svg.rfind("y1=\"", at) + 4;
    y1.push_back(svg.substr(start, svg.find('"', start) - start));
  }
  return y1;
}

// The band of a check is centred on its reference, TCP - deviation: for record 3, 0.15.
TEST(HistoryReport, CheckBandIsCentredOnItsReference) {
  const std::vector<HistoryRecord> rs = Records();
  const std::string svg = SvgDriftChart({rs[0], rs[2]}, 0, {});
  EXPECT_EQ(testing::XmlWellFormednessError(svg), "");
  // Both records are judged against 0.15: the two reference lines are at the same height.
  const std::vector<std::string> y1 = ReferenceLineHeights(svg);
  ASSERT_EQ(y1.size(), 2u);
  EXPECT_EQ(y1[0], y1[1]);
  EXPECT_NE(svg.find("fail: 0.9500"), std::string::npos);
}

// A verification's deviation is the tip's wander in the sensor frame: its band is centred on
// its own TCP, as a calibration's.
TEST(HistoryReport, VerificationBandIsCentredOnItsOwnTcp) {
  HistoryRecord calibration = Records()[0];  // TCP x 0.15, no deviation
  HistoryRecord verification = calibration;
  verification.command = "verify";
  verification.status = "pass";
  verification.deviation_mm = Eigen::Vector3d(0.07, 0, 0);
  verification.tolerance_mm = 0.1;
  const std::string svg = SvgDriftChart({calibration, verification}, 0, {});
  EXPECT_EQ(testing::XmlWellFormednessError(svg), "");
  const std::vector<std::string> y1 = ReferenceLineHeights(svg);
  ASSERT_EQ(y1.size(), 2u);
  EXPECT_EQ(y1[0], y1[1]);
  EXPECT_NE(svg.find("<circle"), std::string::npos);  // drawn as a check is
}

TEST(HistoryReport, EmptyHistoryStillGivesADocument) {
  const std::string html = HistoryReportHtml({}, {});
  EXPECT_EQ(testing::XmlWellFormednessError(html), "");
  EXPECT_NE(html.find("No records."), std::string::npos);
}

}  // namespace
}  // namespace tcpcal
