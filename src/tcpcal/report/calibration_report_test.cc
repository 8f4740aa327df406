#include "tcpcal/report/calibration_report.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <memory>

#include "tcpcal/report/html.h"
#include "tcpcal/report/testing/simulated_report.h"
#include "tcpcal/report/testing/xml_check.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/testing/count_occurrences.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using testing::CountOccurrences;
using testing::MakeSimulatedReport;
using testing::SimulatedReportOptions;

const char* kMaliciousId = "<script>alert(\"x&y\")</script>";

// The smallest design all three methods accept (paper: >= 4 translations and 3 tilts), rendered
// and detected like a real run, with a 2.5 px blunder in o02's left image and a skipped pose
// whose id is an injection attempt.
class CalibrationReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SimulatedReportOptions options;
    options.seed = 11;
    options.num_translations = 4;
    options.num_orientations = 3;
    options.outlier_pose = "o02";
    options.skipped_pose_id = kMaliciousId;
    report_ = new CalibrationReport(MakeSimulatedReport(options));
    report_->dataset = "cell <b>7</b> & co";
    report_->warnings.push_back("check the <marker> & its 'glue'");
    report_->tool_data.push_back({"Custom <ctrl>", "TOOL := <x & y>;"});
    html_ = new std::string(RenderCalibrationReportHtml(*report_));
  }
  static void TearDownTestSuite() {
    delete report_;
    delete html_;
  }
  static const TcpEstimate& Ml() { return report_->estimates.front(); }

  static CalibrationReport* report_;
  static std::string* html_;
};
CalibrationReport* CalibrationReportTest::report_ = nullptr;
std::string* CalibrationReportTest::html_ = nullptr;

TEST_F(CalibrationReportTest, IsWellFormedXml) {
  EXPECT_EQ(testing::XmlWellFormednessError(*html_), "");
  EXPECT_EQ(html_->rfind("<!DOCTYPE html>", 0), 0u);
}

TEST_F(CalibrationReportTest, ShowsTheTcpSigmaAndRadiusOfEveryMethod) {
  ASSERT_EQ(report_->estimates.size(), 3u);
  for (const TcpEstimate& e : report_->estimates) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_NE(html_->find(">" + FormatFixed(e.tcp_in_flange(k), 4) + "<"), std::string::npos);
      EXPECT_NE(html_->find(">" + FormatFixed(e.tcp_sigma_mm(k), 4) + "<"), std::string::npos);
    }
    EXPECT_NE(html_->find(">" + FormatFixed(e.tcp_95_radius_mm, 4) + "<"), std::string::npos);
    EXPECT_NE(html_->find(std::string(">") + TcpMethodName(e.method)), std::string::npos);
  }
  // The headline: the result's sigma as "± 0.0123 mm".
  EXPECT_NE(html_->find("&#177; " + FormatFixed(Ml().tcp_sigma_mm.z(), 4) + " mm"),
            std::string::npos);
  // Error vs truth of the result.
  const double error = (Ml().tcp_in_flange - *report_->gt_tcp_in_flange).norm();
  EXPECT_NE(html_->find("error <b>" + FormatFixed(error, 4) + " mm"), std::string::npos);
  EXPECT_NE(html_->find("Method comparison"), std::string::npos);
}

TEST_F(CalibrationReportTest, EscapesEveryInputText) {
  EXPECT_EQ(html_->find("<script"), std::string::npos);
  EXPECT_EQ(html_->find("<b>7</b>"), std::string::npos);
  EXPECT_EQ(html_->find("<marker>"), std::string::npos);
  EXPECT_EQ(html_->find("<x & y>"), std::string::npos);
  EXPECT_NE(html_->find("&lt;script&gt;alert(&quot;x&amp;y&quot;)&lt;/script&gt;"),
            std::string::npos);
  EXPECT_NE(html_->find("cell &lt;b&gt;7&lt;/b&gt; &amp; co"), std::string::npos);
  EXPECT_NE(html_->find("TOOL := &lt;x &amp; y&gt;;"), std::string::npos);
}

TEST_F(CalibrationReportTest, IsSelfContained) {
  EXPECT_EQ(html_->find("http://"), std::string::npos);
  EXPECT_EQ(html_->find("https://"), std::string::npos);
  EXPECT_EQ(html_->find("=\"//"), std::string::npos);
  EXPECT_EQ(html_->find("url("), std::string::npos);
  // Every crop is embedded: two per detected pose, none for the skipped one.
  const int detected = static_cast<int>(report_->poses.size()) - 1;
  EXPECT_EQ(CountOccurrences(*html_, "href=\"data:image/png;base64,"), 2 * detected);
  // Every ellipse is drawn over its crop.
  EXPECT_EQ(CountOccurrences(*html_, "<polygon fill=\"none\" stroke=\"#39d353\""), 2 * detected);
}

TEST_F(CalibrationReportTest, TheBlunderIsRejectedAndShownWithItsChiSquare) {
  const TcpEstimate& ml = Ml();
  ASSERT_EQ(ml.rejected_poses, std::vector<std::string>{"o02"});
  const std::vector<PoseFit> fits = ComputePoseFits(*report_, ml);
  const PoseFit* o02 = nullptr;
  for (const PoseFit& f : fits) {
    if (f.id == "o02") o02 = &f;
  }
  ASSERT_NE(o02, nullptr);
  EXPECT_EQ(o02->state, PoseFit::State::kRejected);
  ASSERT_TRUE(o02->chi2.has_value());
  EXPECT_NE(html_->find("rejected as an outlier: \xCF\x87\xC2\xB2 = " + FormatFixed(*o02->chi2, 1)),
            std::string::npos);
  // Its left residual is the blunder, its right one only noise: robot repeatability (0.02 mm
  // at ~14 px/mm) gives ~0.3 px per coordinate, so 1.2 px is about 3 sigma of the norm.
  EXPECT_NEAR(o02->residual_left_px->norm(), SimulatedReportOptions{}.outlier_shift_px.norm(), 1.0);
  EXPECT_LT(o02->residual_right_px->norm(), 1.2);
  EXPECT_EQ(CountOccurrences(*html_, "<tr class=\"rejected\">"), 1);
  EXPECT_EQ(CountOccurrences(*html_, "<tr class=\"skipped\">"), 1);
}

// The report recomputes the residuals with the solvers' model: at the ML estimate they must be
// the ML's own (its RMS over the used poses).
TEST_F(CalibrationReportTest, PixelResidualsAreTheSolversResiduals) {
  const TcpEstimate& ml = Ml();
  ASSERT_EQ(ml.residual_unit, "px");
  const std::vector<PoseFit> fits = ComputePoseFits(*report_, ml);
  double sum = 0.0;
  int n = 0;
  for (const PoseFit& f : fits) {
    if (f.state != PoseFit::State::kUsed) continue;
    ASSERT_TRUE(f.residual_left_px && f.residual_right_px && f.residual_mm) << f.id;
    sum += f.residual_left_px->squaredNorm() + f.residual_right_px->squaredNorm();
    n += 4;
    // A few hundredths of a pixel through a 165 mm, 2370 px rig: micrometres in 3-D.
    EXPECT_LT(f.residual_mm->norm(), 0.1) << f.id;
  }
  EXPECT_EQ(n, 4 * static_cast<int>(ml.poses_used.size()));
  EXPECT_NEAR(std::sqrt(sum / n), ml.rms, 1e-6 * ml.rms);
}

// At the true cell, true flange poses and exact projections every residual vanishes, and the
// tilts are the trajectory's: 0 for translations, the 25 deg tilt for orientation changes.
TEST_F(CalibrationReportTest, ResidualsVanishAtTheTruthAndTiltsAreTheTrajectorys) {
  SimulationOptions sim;
  sim.seed = 5;
  sim.render_images = false;
  const StatusOr<SimulatedDataset> dataset = Simulate(sim);
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  CalibrationReport report;
  report.rig = dataset->cell.rig;
  for (const SimulatedPose& pose : dataset->poses) {
    ReportPose rp;
    rp.id = pose.id;
    rp.kind = pose.kind;
    rp.base_from_flange = pose.gt_base_from_flange;
    rp.left.corrected_center_px = pose.gt_uv_left;
    rp.right.corrected_center_px = pose.gt_uv_right;
    report.poses.push_back(rp);
  }
  TcpEstimate truth;
  truth.tcp_in_flange = dataset->cell.gt_flange_from_tool.translation;
  truth.sensor_from_base = dataset->cell.gt_sensor_from_base;
  report.estimates = {truth};
  const std::vector<PoseFit> fits = ComputePoseFits(report, truth);
  ASSERT_EQ(fits.size(), 12u);
  for (size_t i = 0; i < fits.size(); ++i) {
    const PoseFit& f = fits[i];
    EXPECT_EQ(f.state, PoseFit::State::kUsed);
    ASSERT_TRUE(f.residual_left_px && f.residual_right_px && f.residual_mm) << f.id;
    EXPECT_LT(f.residual_left_px->norm(), 1e-8) << f.id;
    EXPECT_LT(f.residual_right_px->norm(), 1e-8) << f.id;
    EXPECT_LT(f.residual_mm->norm(), 1e-6) << f.id;
    // Repeatability noise (0.002 deg) moves the true flange a little off the commanded tilt.
    const double expected =
        report.poses[i].kind == PoseKind::kOrientation ? sim.trajectory.tilt_rad * kRadToDeg : 0.0;
    EXPECT_NEAR(f.tilt_from_first_deg, expected, 0.02) << f.id;
  }
  // At the start pose the cell makes the disk face both cameras at 18.4 deg (sim/cell.h).
  ReportPose start;
  start.id = "start";
  start.base_from_flange = dataset->cell.start_base_from_flange;
  report.poses.push_back(start);
  const PoseFit at_start = ComputePoseFits(report, truth).back();
  EXPECT_NEAR(*at_start.facing_left_deg, 18.4, 0.05);
  EXPECT_NEAR(*at_start.facing_right_deg, 18.4, 0.05);
}

TEST_F(CalibrationReportTest, QualityGateBanner) {
  CalibrationReport report = *report_;
  report.quality_gate = QualityGateResult{false, "max TCP sigma <= 0.001 mm", "too large"};
  const std::string failed = RenderCalibrationReportHtml(report);
  EXPECT_NE(failed.find("<div class=\"banner fail\">FAILED"), std::string::npos);
  report.quality_gate->passed = true;
  EXPECT_NE(RenderCalibrationReportHtml(report).find("<div class=\"banner pass\">PASSED"),
            std::string::npos);
  report.quality_gate.reset();
  EXPECT_EQ(RenderCalibrationReportHtml(report).find("class=\"banner"), std::string::npos);
}

TEST_F(CalibrationReportTest, OneEstimateHasNoComparisonTable) {
  CalibrationReport report = *report_;
  report.estimates.resize(1);
  report.gt_tcp_in_flange.reset();
  const std::string html = RenderCalibrationReportHtml(report);
  EXPECT_EQ(testing::XmlWellFormednessError(html), "");
  EXPECT_EQ(html.find("Method comparison"), std::string::npos);
  EXPECT_EQ(html.find("Ground truth"), std::string::npos);
}

TEST_F(CalibrationReportTest, WritesTheFileAtomically) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("tcpcal_report_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / "report.html";
  WriteCalibrationReport(path, *report_);
  EXPECT_EQ(ReadFileToString(path), *html_);
  EXPECT_THROW(WriteCalibrationReport(dir / "no" / "such" / "dir" / "r.html", *report_),
               InputError);
  std::filesystem::remove_all(dir);
}

// The other candidates of an image are outlined over its crop: a target-like one labelled, one
// the detector rejected dashed and unlabelled, each with its reason as the tooltip (escaped), one
// outside the crop not at all; the image's account is the caption.
TEST_F(CalibrationReportTest, OutlinesEveryOtherCandidateInsideTheCropWithItsReason) {
  CalibrationReport report = *report_;
  ReportTargetView* view = nullptr;
  for (ReportPose& pose : report.poses) {
    if (pose.left.target && !pose.left.crop.empty()) view = &pose.left;
    if (view != nullptr) break;
  }
  ASSERT_NE(view, nullptr);
  const Eigen::Vector2d c = view->target->center_px;
  TargetCandidate target;  // the target itself: accepted, no reason, not outlined again
  target.center_px = c;
  target.major_px = target.minor_px = 2.0 * view->target->ellipse.semi_major;
  TargetCandidate screw = target;
  screw.center_px = c + Eigen::Vector2d(0.4 * view->crop.cols - 1.0, 0.0);
  screw.major_px = screw.minor_px = 4.0;
  screw.verdict = CandidateVerdict::kScreened;
  screw.reason = "candidate <b>: 2.5 mm across & not refined";
  TargetCandidate speck = screw;
  speck.center_px = c - Eigen::Vector2d(0.0, 0.3 * view->crop.rows);
  speck.verdict = CandidateVerdict::kNotConvex;
  speck.reason = "speck: not convex";
  TargetCandidate far = screw;
  far.center_px = c + Eigen::Vector2d(10.0 * view->crop.cols, 0.0);
  far.reason = "far away";
  view->candidates = {target, screw, speck, far};
  view->identification = "left/o01.png: 4 candidates; 1 rejected as 2.5 mm across";
  const std::string html = RenderCalibrationReportHtml(report);
  EXPECT_EQ(testing::XmlWellFormednessError(html), "");
  EXPECT_EQ(CountOccurrences(html, "<g class=\"candidate\">"), 2);
  EXPECT_NE(html.find("<title>candidate &lt;b&gt;: 2.5 mm across &amp; not refined</title>"),
            std::string::npos);
  EXPECT_NE(html.find(">screened</text>"), std::string::npos);
  EXPECT_NE(html.find("<title>speck: not convex</title>"), std::string::npos);
  EXPECT_EQ(html.find(">not convex</text>"), std::string::npos);  // rejected: tooltip only
  EXPECT_EQ(html.find("far away"), std::string::npos);
  EXPECT_NE(html.find("left/o01.png: 4 candidates; 1 rejected as 2.5 mm across"),
            std::string::npos);
}

TEST(MakeReportTargetViewTest, CropsAroundTheTargetAndClipsAtTheBorder) {
  cv::Mat image(100, 120, CV_8UC1, cv::Scalar(0));
  CircularTarget target;
  target.ellipse.center = Eigen::Vector2d(10.0, 50.0);
  target.center_px = target.ellipse.center;
  target.ellipse.semi_major = 8.0;
  target.ellipse.semi_minor = 6.0;
  image.at<unsigned char>(50, 10) = 200;
  const ReportTargetView view = MakeReportTargetView(image, target, Eigen::Vector2d(10.2, 50.1));
  // 8 px * (1 + 1.2) = 17.6 px each side: from x = -8 (clipped to 0) and y = 32.
  EXPECT_EQ(view.crop_origin_px, Eigen::Vector2i(0, 32));
  EXPECT_EQ(view.crop.cols, 10 + 18 + 1);
  EXPECT_EQ(view.crop.at<unsigned char>(50 - 32, 10), 200);
  ASSERT_TRUE(view.MeasuredPx().has_value());
  EXPECT_EQ(*view.MeasuredPx(), Eigen::Vector2d(10.2, 50.1));
  // The crop is a copy.
  image.at<unsigned char>(50, 10) = 0;
  EXPECT_EQ(view.crop.at<unsigned char>(18, 10), 200);
}

}  // namespace
}  // namespace tcpcal
