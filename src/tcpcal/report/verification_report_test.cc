#include "tcpcal/report/verification_report.h"

#include <gtest/gtest.h>

#include "tcpcal/report/testing/xml_check.h"

namespace tcpcal {
namespace {

TipVerification TwoWorkPoints() {
  TipVerificationMeasurements m;
  for (int i = 0; i < 4; ++i) {
    PointSample v, w;
    v.id = "v0" + std::to_string(i + 1);
    v.p_in_sensor = Eigen::Vector3d(0.01 * i, 0, 165);
    w.id = "w0" + std::to_string(i + 1);
    w.p_in_sensor = Eigen::Vector3d(0, 0.1 * i, 165);
    m.points.push_back(v);
    m.points.push_back(w);
  }
  m.notes = {"skipped v09: <no target>"};
  return VerifyTip(m, {}).value();
}

TEST(VerificationReport, IsWellFormedWithASectionAndChartPerWorkPoint) {
  const TipVerification v = TwoWorkPoints();
  ASSERT_FALSE(v.passed);  // w spreads 0.15 mm
  const std::string html = VerificationReportHtml(v, {.source = "dir",
                                                      .tool = "torch <1>",
                                                      .tcp_mm = Eigen::Vector3d(0, 0, 165),
                                                      .time_utc = "2026-12-23T13:00:00Z"});
  EXPECT_EQ(testing::XmlWellFormednessError(html), "");
  EXPECT_NE(html.find("FAIL: work point v: the tip stayed within"), std::string::npos);
  EXPECT_NE(html.find("Work point w"), std::string::npos);
  EXPECT_NE(html.find("torch &lt;1&gt;"), std::string::npos);
  EXPECT_NE(html.find("&lt;no target&gt;"), std::string::npos);
  size_t charts = 0;
  for (size_t at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at + 1))
    ++charts;
  EXPECT_EQ(charts, 2u);
  // The pose beyond the tolerance is marked.
  EXPECT_NE(html.find("class=\"fail\">0.1500"), std::string::npos);
}

}  // namespace
}  // namespace tcpcal
