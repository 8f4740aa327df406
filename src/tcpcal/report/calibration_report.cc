#include "tcpcal/report/calibration_report.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/camera/triangulation.h"
#include "tcpcal/report/html.h"
#include "tcpcal/report/svg_chart.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/gaussian_statistics.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

constexpr const char* kLeftColor = "#1f6fb4";
constexpr const char* kRightColor = "#e07b1a";
constexpr const char* k3dColor = "#5b4bb7";

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // atan2 of cross and dot stays accurate near 0 and 180 deg, where acos does not.
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kRadToDeg;
}

std::string F(double v, int decimals) { return FormatFixed(v, decimals); }
std::string E(const std::string& s) { return EscapeHtml(s); }

std::string Scientific(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1e", v);
  return buf;
}

std::string KindName(const std::optional<PoseKind>& kind) {
  return kind ? PoseKindName(*kind) : "";
}

// P(chi-square(dof) > chi2): how surprising a pose's residual is under the noise model.
double ChiSquareTail(double chi2, int dof) { return 1.0 - ChiSquareCdf(std::max(chi2, 0.0), dof); }

const char* StateName(PoseFit::State state) {
  switch (state) {
    case PoseFit::State::kUsed:
      return "used";
    case PoseFit::State::kRejected:
      return "rejected";
    case PoseFit::State::kSkipped:
      return "skipped";
    case PoseFit::State::kNotInEstimate:
      return "not used";
  }
  return "";
}

// An undistorted-pixel point (ideal pinhole u = K x_n) mapped into the distorted image.
Eigen::Vector2d DistortPixel(const Camera& camera, const Eigen::Vector2d& u_undistorted) {
  const Eigen::Vector2d xn((u_undistorted.x() - camera.cx) / camera.fx,
                           (u_undistorted.y() - camera.cy) / camera.fy);
  const Eigen::Vector2d xd = camera.Distort(xn);
  return Eigen::Vector2d(camera.fx * xd.x() + camera.cx, camera.fy * xd.y() + camera.cy);
}

double Rms(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / v.size());
}

// RMS of the per-component pixel residuals over the used poses, both cameras.
double ReprojectionRms(const std::vector<PoseFit>& fits) {
  std::vector<double> components;
  for (const PoseFit& f : fits) {
    if (f.state != PoseFit::State::kUsed) continue;
    for (const auto* r : {&f.residual_left_px, &f.residual_right_px}) {
      if (!*r) continue;
      components.push_back((**r).x());
      components.push_back((**r).y());
    }
  }
  return Rms(components);
}

double Rms3d(const std::vector<PoseFit>& fits) {
  std::vector<double> components;
  for (const PoseFit& f : fits) {
    if (f.state != PoseFit::State::kUsed || !f.residual_mm) continue;
    for (int k = 0; k < 3; ++k) components.push_back((*f.residual_mm)(k));
  }
  return Rms(components);
}

const char* kCss = R"css(
:root { --ink: #1d2433; --muted: #5d6778; --line: #dde2ea; --panel: #f6f8fb;
  --good: #137333; --good-bg: #e6f4ea; --bad: #b42318; --bad-bg: #fde8e6; --warn-bg: #fff6dc;
  --warn: #8a5a00; --accent: #1f6fb4; }
* { box-sizing: border-box; }
body { margin: 0; background: #eef1f5; color: var(--ink);
  font: 14px/1.45 "DejaVu Sans", "Segoe UI", Helvetica, Arial, sans-serif; }
main { max-width: 1120px; margin: 0 auto; padding: 24px 28px 40px; background: #fff;
  min-height: 100vh; box-shadow: 0 0 12px rgba(0, 0, 0, 0.06); }
h1 { font-size: 24px; margin: 0 0 4px; }
h2 { font-size: 18px; margin: 30px 0 10px; padding-bottom: 4px; border-bottom: 2px solid var(--line); }
h3 { font-size: 14px; margin: 14px 0 6px; }
p.sub { margin: 0; color: var(--muted); }
p.note { color: var(--muted); font-size: 12.5px; margin: 6px 0; }
.banner { margin: 18px 0 6px; padding: 12px 18px; border-radius: 6px; font-size: 18px;
  font-weight: bold; }
.banner span { font-weight: normal; font-size: 14px; margin-left: 12px; }
.banner.pass { background: var(--good-bg); color: var(--good); border: 1px solid #9fd3ae; }
.banner.fail { background: var(--bad-bg); color: var(--bad); border: 1px solid #f1a9a0; }
.result { display: flex; flex-wrap: wrap; gap: 14px; margin-top: 16px; }
.axis { flex: 1 1 180px; background: var(--panel); border: 1px solid var(--line);
  border-radius: 6px; padding: 10px 16px; }
.axis .label { color: var(--muted); font-size: 12px; text-transform: uppercase; letter-spacing: 0.05em; }
.axis .value { font-size: 26px; font-weight: bold; font-variant-numeric: tabular-nums; }
.axis .sigma { color: var(--muted); font-size: 15px; font-variant-numeric: tabular-nums; }
.axis.radius { background: #eaf2fb; border-color: #b9d3ee; }
.facts { margin: 12px 0 0; color: var(--muted); }
.facts b { color: var(--ink); }
table { border-collapse: collapse; width: 100%; margin: 6px 0; font-size: 12.5px; }
.wide { overflow-x: auto; }
th, td { padding: 5px 8px; border-bottom: 1px solid var(--line); text-align: left;
  vertical-align: top; }
th { background: var(--panel); font-weight: 600; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tr.rejected td { background: var(--bad-bg); }
tr.skipped td { background: #f1f1f1; color: var(--muted); }
tr.primary td { font-weight: 600; }
.tag { display: inline-block; padding: 0 6px; border-radius: 3px; font-size: 11.5px;
  font-weight: 600; }
.tag.used { background: var(--good-bg); color: var(--good); }
.tag.rejected { background: var(--bad); color: #fff; }
.tag.skipped, .tag.not-used { background: #ddd; color: #444; }
.warnings { background: var(--warn-bg); border: 1px solid #f0d48a; border-radius: 6px;
  padding: 8px 16px; color: var(--warn); }
.warnings li { margin: 3px 0; }
pre { background: #1f2430; color: #e8edf5; padding: 10px 12px; border-radius: 5px;
  overflow-x: auto; font: 12.5px/1.4 "DejaVu Sans Mono", Consolas, monospace; margin: 4px 0 10px;
  white-space: pre-wrap; word-break: break-all; }
.charts { display: flex; flex-wrap: wrap; gap: 10px; align-items: flex-start; }
svg.chart { background: #fff; border: 1px solid var(--line); border-radius: 4px; }
.crops { display: grid; grid-template-columns: repeat(auto-fill, minmax(330px, 1fr)); gap: 12px; }
.crop { border: 1px solid var(--line); border-radius: 6px; padding: 8px; background: var(--panel); }
.crop.rejected { border-color: var(--bad); background: var(--bad-bg); }
.crop.skipped { opacity: 0.75; }
.crop .head { display: flex; justify-content: space-between; margin-bottom: 4px; }
.crop .views { display: flex; gap: 8px; }
.crop .view { flex: 1; font-size: 11.5px; color: var(--muted); }
.crop .view .account { font-size: 10.5px; }
.crop .view svg { display: block; background: #000; border-radius: 3px; }
.crop .missing { height: 150px; display: flex; align-items: center; justify-content: center;
  background: #e4e4e4; border-radius: 3px; text-align: center; padding: 6px; }
.legend { font-size: 12px; color: var(--muted); }
.legend i { font-style: normal; font-weight: bold; }
footer { margin-top: 36px; color: var(--muted); font-size: 12px; border-top: 1px solid var(--line);
  padding-top: 8px; }
)css";

class Html {
 public:
  std::ostringstream out;
  void Row(const std::vector<std::string>& cells, const std::vector<bool>& numeric,
           const std::string& tr_class = "", bool header = false) {
    out << "<tr" << (tr_class.empty() ? "" : " class=\"" + tr_class + "\"") << ">";
    for (size_t i = 0; i < cells.size(); ++i) {
      const char* tag = header ? "th" : "td";
      const bool num = i < numeric.size() && numeric[i];
      out << "<" << tag << (num ? " class=\"num\"" : "") << ">" << cells[i] << "</" << tag << ">";
    }
    out << "</tr>";
  }
};

std::string Tag(PoseFit::State state) {
  std::string name = StateName(state);
  std::string cls = name == "not used" ? "not-used" : name;
  return "<span class=\"tag " + cls + "\">" + name + "</span>";
}

std::string OptPx(const std::optional<Eigen::Vector2d>& r) {
  return r ? F(r->norm(), 3) : "&#8211;";
}

// Why a pose is not in the fit, in words.
std::string WhyText(const ReportPose& pose, const PoseFit& fit) {
  switch (fit.state) {
    case PoseFit::State::kSkipped:
      return pose.skip_reason;
    case PoseFit::State::kRejected:
      if (fit.chi2) {
        return "rejected as an outlier: \xCF\x87\xC2\xB2 = " + F(*fit.chi2, 1) + " (dof " +
               std::to_string(fit.chi2_dof) + "), P(\xCF\x87\xC2\xB2 larger by chance) = " +
               Scientific(ChiSquareTail(*fit.chi2, fit.chi2_dof));
      }
      return "rejected by the solver";
    case PoseFit::State::kNotInEstimate:
      return "not used by this method";
    case PoseFit::State::kUsed:
      break;
  }
  std::string note;
  for (const ReportTargetView* v : {&pose.left, &pose.right}) {
    if (!v->failure.empty()) note += (v == &pose.left ? "left: " : "right: ") + v->failure + " ";
  }
  return note;
}

// The short label of a candidate that is not the target: "screened", "refused" (by
// identification), or the detector's verdict in words ("not convex").
std::string CandidateLabel(const TargetCandidate& c) {
  if (c.verdict == CandidateVerdict::kAccepted) return "refused";
  std::string label = CandidateVerdictName(c.verdict);
  std::replace(label.begin(), label.end(), '_', ' ');
  return label;
}

// Every candidate but the target inside the crop (w x h in SVG units, s per image pixel): its
// coarse ellipse, amber for a target-like one (screened, or refused by identification) with its
// label, dashed red for one the detector rejected; the reason is the outline's tooltip.
std::string CandidateOutlines(const ReportTargetView& view, double s, double w, double h) {
  const auto to_svg = [&](const Eigen::Vector2d& uv) {
    return Eigen::Vector2d((uv.x() - view.crop_origin_px.x() + 0.5) * s,
                           (uv.y() - view.crop_origin_px.y() + 0.5) * s);
  };
  std::ostringstream o;
  for (const TargetCandidate& c : view.candidates) {
    if (c.verdict == CandidateVerdict::kAccepted && c.reason.empty()) continue;  // the target
    const Eigen::Vector2d q = to_svg(c.center_px);
    const double rx = 0.5 * c.major_px * s, ry = 0.5 * c.minor_px * s;
    if (q.x() + rx < 0.0 || q.y() + rx < 0.0 || q.x() - rx > w || q.y() - rx > h) continue;
    const bool target_like =
        c.verdict == CandidateVerdict::kAccepted || c.verdict == CandidateVerdict::kScreened;
    const char* colour = target_like ? "#ff9f1c" : "#ff4d4d";
    o << "<g class=\"candidate\"><title>" << E(c.reason) << "</title><ellipse cx=\"" << F(q.x(), 1)
      << "\" cy=\"" << F(q.y(), 1) << "\" rx=\"" << F(rx, 1) << "\" ry=\"" << F(ry, 1)
      << "\" transform=\"rotate(" << F(c.angle_rad * kRadToDeg, 1) << " " << F(q.x(), 1) << " "
      << F(q.y(), 1) << ")\" fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"1\""
      << (target_like ? "" : " stroke-dasharray=\"3 2\"") << "/>";
    if (target_like) {
      o << "<text x=\"" << F(q.x(), 1) << "\" y=\"" << F(std::max(9.0, q.y() - ry - 2.0), 1)
        << "\" font-size=\"9\" text-anchor=\"middle\" fill=\"" << colour << "\">"
        << E(CandidateLabel(c)) << "</text>";
    }
    o << "</g>";
  }
  return o.str();
}

// One camera's crop as an SVG with the ellipse and the centres drawn over it.
std::string CropSvg(const ReportTargetView& view, const Camera& camera,
                    const std::optional<Eigen::Vector2d>& predicted_px, const std::string& name) {
  if (view.crop.empty()) {
    return "<div class=\"missing\">" + E(view.failure.empty() ? "no image" : view.failure) +
           "</div>";
  }
  constexpr double kDisplayPx = 150.0;
  const double s = kDisplayPx / std::max(view.crop.cols, view.crop.rows);
  const double w = view.crop.cols * s, h = view.crop.rows * s;
  // SVG position of an image point: pixel centre i sits at (i + 0.5) * s.
  auto to_svg = [&](const Eigen::Vector2d& uv) {
    return Eigen::Vector2d((uv.x() - view.crop_origin_px.x() + 0.5) * s,
                           (uv.y() - view.crop_origin_px.y() + 0.5) * s);
  };
  std::ostringstream svg;
  svg << "<svg width=\"" << F(w, 1) << "\" height=\"" << F(h, 1) << "\" viewBox=\"0 0 " << F(w, 1)
      << " " << F(h, 1) << "\" role=\"img\"><title>" << E(name) << "</title>";
  svg << "<image x=\"0\" y=\"0\" width=\"" << F(w, 1) << "\" height=\"" << F(h, 1)
      << "\" preserveAspectRatio=\"none\" style=\"image-rendering: pixelated\" href=\""
      << PngDataUri(view.crop) << "\"/>";
  svg << CandidateOutlines(view, s, w, h);
  if (view.target) {
    const CircularTarget& t = *view.target;
    svg << "<polygon fill=\"none\" stroke=\"#39d353\" stroke-width=\"1.2\" points=\"";
    constexpr int kSamples = 96;
    for (int i = 0; i < kSamples; ++i) {
      Eigen::Vector2d p = EllipsePoint(t.ellipse, 2.0 * M_PI * i / kSamples);
      if (t.undistorted) p = DistortPixel(camera, p);
      const Eigen::Vector2d q = to_svg(p);
      svg << F(q.x(), 1) << "," << F(q.y(), 1) << " ";
    }
    svg << "\"/>";
    const Eigen::Vector2d c = to_svg(t.center_px);
    svg << "<path d=\"M" << F(c.x() - 7, 1) << " " << F(c.y(), 1) << "h14M" << F(c.x(), 1) << " "
        << F(c.y() - 7, 1) << "v14\" stroke=\"#00e5ff\" stroke-width=\"1.3\"/>";
  }
  if (view.corrected_center_px) {
    const Eigen::Vector2d c = to_svg(*view.corrected_center_px);
    svg << "<path d=\"M" << F(c.x() - 5, 1) << " " << F(c.y() - 5, 1) << "l10 10M"
        << F(c.x() - 5, 1) << " " << F(c.y() + 5, 1) << "l10 -10\" stroke=\"#ff3df2\""
        << " stroke-width=\"1.3\"/>";
  }
  if (predicted_px) {
    const Eigen::Vector2d c = to_svg(*predicted_px);
    svg << "<circle cx=\"" << F(c.x(), 1) << "\" cy=\"" << F(c.y(), 1)
        << "\" r=\"4\" fill=\"none\" stroke=\"#ffd60a\" stroke-width=\"1.3\"/>";
  }
  svg << "</svg>";
  return svg.str();
}

std::string ViewCaption(const ReportTargetView& view) {
  std::ostringstream c;
  const std::string account = view.identification.empty() ? ""
                                                          : "<br/><span class=\"account\">" +
                                                                E(view.identification) + "</span>";
  if (!view.target) return E(view.failure) + account;
  const CircularTarget& t = *view.target;
  c << "centre (" << F(t.center_px.x(), 2) << ", " << F(t.center_px.y(), 2) << ") px<br/>"
    << "axes " << F(2 * t.ellipse.semi_major, 1) << " &#215; " << F(2 * t.ellipse.semi_minor, 1)
    << " px, edge RMS " << F(t.quality.edge_rms_px, 3) << " px<br/>"
    << "contrast " << F(t.quality.contrast_dn, 0) << " DN, edge width "
    << (std::isfinite(t.quality.edge_width_px) ? F(t.quality.edge_width_px, 2) + " px" : "n/a")
    << ", saturated " << F(100.0 * t.quality.saturated_fraction, 1) << " %";
  if (view.corrected_center_px) {
    c << "<br/>bias corrected " << F((*view.corrected_center_px - t.center_px).norm(), 3) << " px";
  }
  c << account;
  return c.str();
}

}  // namespace

std::optional<Eigen::Vector2d> ReportTargetView::MeasuredPx() const {
  if (corrected_center_px) return corrected_center_px;
  if (target) return target->center_px;
  return std::nullopt;
}

ReportTargetView MakeReportTargetView(const cv::Mat& image, const CircularTarget& target,
                                      const std::optional<Eigen::Vector2d>& corrected_center_px,
                                      double margin) {
  TCPCAL_CHECK(!image.empty() && margin >= 0.0 && std::isfinite(margin));
  const double half = target.ellipse.semi_major * (1.0 + margin);
  const cv::Rect wanted(static_cast<int>(std::floor(target.center_px.x() - half)),
                        static_cast<int>(std::floor(target.center_px.y() - half)),
                        static_cast<int>(std::ceil(2 * half)) + 1,
                        static_cast<int>(std::ceil(2 * half)) + 1);
  const cv::Rect rect = wanted & cv::Rect(0, 0, image.cols, image.rows);
  ReportTargetView view;
  view.target = target;
  view.corrected_center_px = corrected_center_px;
  if (rect.area() > 0) {
    view.crop = image(rect).clone();
    view.crop_origin_px = Eigen::Vector2i(rect.x, rect.y);
  }
  return view;
}

void CalibrationReport::Check() const {
  TCPCAL_CHECK_MSG(!estimates.empty(), "a report needs at least one estimate");
  std::set<std::string> ids;
  for (const ReportPose& pose : poses) {
    TCPCAL_CHECK_MSG(!pose.id.empty(), "a pose without an id");
    TCPCAL_CHECK_MSG(ids.insert(pose.id).second, "duplicate pose id " << pose.id);
    for (const ReportTargetView* v : {&pose.left, &pose.right}) {
      TCPCAL_CHECK(v->crop.empty() || v->crop.type() == CV_8UC1 || v->crop.type() == CV_8UC3);
    }
  }
  TCPCAL_CHECK(std::abs(tool_axis_in_flange.norm() - 1.0) < 1e-6);
  TCPCAL_CHECK(!sigma_px || (std::isfinite(*sigma_px) && *sigma_px > 0.0));
}

std::vector<PoseFit> ComputePoseFits(const CalibrationReport& report, const TcpEstimate& estimate) {
  report.Check();
  const StereoRigParams rig(report.rig);
  const Eigen::Quaterniond& q = estimate.sensor_from_base.rotation;
  const double q_wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
  const Eigen::Vector3d& t = estimate.sensor_from_base.translation;
  const Eigen::Vector3d& tcp = estimate.tcp_in_flange;
  const Eigen::Vector3d right_center_in_sensor = report.rig.right_from_left.Inverse().translation;
  const std::set<std::string> rejected(estimate.rejected_poses.begin(),
                                       estimate.rejected_poses.end());
  const std::set<std::string> used(estimate.poses_used.begin(), estimate.poses_used.end());
  const int dof = estimate.residual_unit == "mm" ? 3 : 4;

  std::vector<PoseFit> fits;
  for (const ReportPose& pose : report.poses) {
    PoseFit fit;
    fit.id = pose.id;
    fit.chi2_dof = dof;
    if (!pose.skip_reason.empty()) {
      fit.state = PoseFit::State::kSkipped;
    } else if (rejected.count(pose.id) > 0) {
      fit.state = PoseFit::State::kRejected;
    } else if (!used.empty() && used.count(pose.id) == 0) {
      fit.state = PoseFit::State::kNotInEstimate;
    }
    for (const PoseResidual& r : estimate.residuals) {
      if (r.id == pose.id) fit.chi2 = r.chi2;
    }

    const Eigen::Vector3d axis_in_base =
        pose.base_from_flange.rotation * report.tool_axis_in_flange;
    fit.tilt_from_first_deg = AngleDeg(
        report.poses.front().base_from_flange.rotation * report.tool_axis_in_flange, axis_in_base);

    Eigen::Vector3d p_in_sensor;
    PredictTcpInSensor<double>(pose.base_from_flange, q_wxyz, t.data(), tcp.data(), nullptr,
                               p_in_sensor.data());
    const Eigen::Vector3d axis_in_sensor = q * axis_in_base;
    fit.facing_left_deg = AngleDeg(axis_in_sensor, -p_in_sensor);
    fit.facing_right_deg = AngleDeg(axis_in_sensor, right_center_in_sensor - p_in_sensor);

    Eigen::Vector4d uv;
    const bool projects = ProjectStereo(rig, p_in_sensor.data(), uv.data());
    const std::optional<Eigen::Vector2d> left = pose.left.MeasuredPx();
    const std::optional<Eigen::Vector2d> right = pose.right.MeasuredPx();
    if (projects && left) fit.residual_left_px = *left - uv.head<2>();
    if (projects && right) fit.residual_right_px = *right - uv.tail<2>();
    if (left && right) {
      const StatusOr<Triangulation> tri = TriangulateOptimal(report.rig, *left, *right);
      if (tri.ok()) fit.residual_mm = tri->p_in_sensor - p_in_sensor;
    }
    fits.push_back(fit);
  }
  return fits;
}

std::string RenderCalibrationReportHtml(const CalibrationReport& report) {
  report.Check();
  const TcpEstimate& best = report.estimates.front();
  const std::vector<PoseFit> fits = ComputePoseFits(report, best);
  const std::string method = TcpMethodName(best.method);

  int num_used = 0, num_rejected = 0, num_skipped = 0;
  for (const PoseFit& f : fits) {
    num_used += f.state == PoseFit::State::kUsed;
    num_rejected += f.state == PoseFit::State::kRejected;
    num_skipped += f.state == PoseFit::State::kSkipped;
  }

  Html h;
  std::ostringstream& o = h.out;
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"/>"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>"
    << "<meta name=\"generator\" content=\"tcpcal\"/><title>" << E(report.title) << " &#8211; "
    << E(report.dataset) << "</title><style>" << kCss << "</style></head><body><main>\n";

  // Header and banner.
  o << "<h1>" << E(report.title) << "</h1><p class=\"sub\">";
  if (!report.dataset.empty()) o << "dataset <b>" << E(report.dataset) << "</b> &#183; ";
  o << "rig <b>" << E(report.rig.name) << "</b> &#183; method <b>" << E(method) << "</b>";
  for (const ReportKeyValue& kv : report.timestamps) {
    o << " &#183; " << E(kv.key) << " " << E(kv.value);
  }
  o << "</p>\n";
  if (report.quality_gate) {
    const QualityGateResult& g = *report.quality_gate;
    o << "<div class=\"banner " << (g.passed ? "pass" : "fail") << "\">"
      << (g.passed ? "PASSED" : "FAILED") << "<span>" << E(g.criterion)
      << (g.detail.empty() ? "" : " &#8212; " + E(g.detail)) << "</span></div>\n";
  }

  // The result.
  o << "<h2>Tool centre point (flange frame, tool0)</h2><div class=\"result\">";
  const char* axes[3] = {"X", "Y", "Z"};
  for (int k = 0; k < 3; ++k) {
    o << "<div class=\"axis\"><div class=\"label\">" << axes[k]
      << " (mm)</div><div class=\"value\">" << F(best.tcp_in_flange(k), 4)
      << "</div><div class=\"sigma\">&#177; " << F(best.tcp_sigma_mm(k), 4)
      << " mm (1&#963;)</div></div>";
  }
  o << "<div class=\"axis radius\"><div class=\"label\">95 % radius (3-D)</div><div "
       "class=\"value\">"
    << F(best.tcp_95_radius_mm, 4) << "</div><div class=\"sigma\">mm: the true TCP lies in this "
    << "ball with 95 % probability</div></div></div>\n";
  o << "<p class=\"facts\">Poses: <b>" << num_used << "</b> used, <b>" << num_rejected
    << "</b> rejected, <b>" << num_skipped << "</b> skipped of " << report.poses.size()
    << " &#183; RMS residual <b>" << F(best.rms, 4) << " " << E(best.residual_unit)
    << "</b> &#183; reprojection RMS <b>" << F(ReprojectionRms(fits), 4) << " px</b>"
    << " &#183; 3-D RMS <b>" << F(Rms3d(fits), 4) << " mm</b>";
  if (best.dof > 0) {
    o << " &#183; &#967;&#178;/dof <b>" << F(best.chi2 / best.dof, 3) << "</b> (" << best.dof
      << " dof)";
  }
  if (report.gt_tcp_in_flange) {
    const Eigen::Vector3d err = best.tcp_in_flange - *report.gt_tcp_in_flange;
    o << "<br/>Ground truth [" << F(report.gt_tcp_in_flange->x(), 4) << ", "
      << F(report.gt_tcp_in_flange->y(), 4) << ", " << F(report.gt_tcp_in_flange->z(), 4)
      << "] mm: error <b>" << F(err.norm(), 4) << " mm</b> (per axis " << F(err.x(), 4) << ", "
      << F(err.y(), 4) << ", " << F(err.z(), 4) << " mm)";
  }
  o << "<br/>sensor_from_base: translation [" << F(best.sensor_from_base.translation.x(), 3) << ", "
    << F(best.sensor_from_base.translation.y(), 3) << ", "
    << F(best.sensor_from_base.translation.z(), 3) << "] mm, q_wxyz [";
  {
    Eigen::Quaterniond q = best.sensor_from_base.rotation;
    if (q.w() < 0) q.coeffs() *= -1.0;  // canonical sign, w >= 0 (conventions.md)
    o << F(q.w(), 6) << ", " << F(q.x(), 6) << ", " << F(q.y(), 6) << ", " << F(q.z(), 6) << "]"
      << (best.sensor_from_base_fixed ? " (given, not estimated)" : "");
  }
  o << "</p>\n";

  // Warnings.
  std::vector<std::string> warnings = report.warnings;
  for (const TcpEstimate& e : report.estimates) {
    for (const std::string& w : e.warnings) {
      warnings.push_back(
          report.estimates.size() > 1 ? std::string(TcpMethodName(e.method)) + ": " + w : w);
    }
  }
  if (!warnings.empty()) {
    o << "<h2>Warnings</h2><div class=\"warnings\"><ul>";
    for (const std::string& w : warnings) o << "<li>" << E(w) << "</li>";
    o << "</ul></div>\n";
  }

  // Tool frame.
  if (!report.tool_frame.empty()) {
    o << "<h2>Tool frame</h2><p class=\"note\">The tool's orientation in the flange from "
         "several targets in one maximum-likelihood fit; the tool data below use it.</p><table>";
    h.Row({"item", "value"}, {}, "", true);
    for (const ReportKeyValue& kv : report.tool_frame) h.Row({E(kv.key), E(kv.value)}, {});
    o << "</table>\n";
  }

  // Tool data.
  if (!report.tool_data.empty()) {
    o << "<h2>Tool data for the controller</h2><p class=\"note\">The result above in each "
         "controller's own units and rotation convention, ready to paste.</p>";
    for (const ToolDataSnippet& s : report.tool_data) {
      o << "<h3>" << E(s.controller) << "</h3><pre>" << E(s.text) << "</pre>";
    }
    o << "\n";
  }

  // Method comparison.
  if (report.estimates.size() > 1) {
    // Eleven columns: at 1280 px they are wider than the page's column, so the table scrolls
    // inside its own box instead of spilling over the margin.
    o << "<h2>Method comparison</h2><div class=\"wide\"><table>";
    std::vector<std::string> head = {
        "method",           "X (mm)", "Y (mm)",           "Z (mm)",       "&#963; X, Y, Z (mm)",
        "95 % radius (mm)", "RMS",    "reproj. RMS (px)", "3-D RMS (mm)", "used / rej."};
    if (report.gt_tcp_in_flange) {
      head.push_back("|error| (mm)");
      head.push_back("max |err|/&#963;");
    }
    std::vector<bool> numeric(head.size(), true);
    numeric[0] = false;
    h.Row(head, numeric, "", true);
    for (size_t i = 0; i < report.estimates.size(); ++i) {
      const TcpEstimate& e = report.estimates[i];
      const std::vector<PoseFit> efits = i == 0 ? fits : ComputePoseFits(report, e);
      std::vector<std::string> row = {E(TcpMethodName(e.method)) + (i == 0 ? " (result)" : "")};
      for (int k = 0; k < 3; ++k) row.push_back(F(e.tcp_in_flange(k), 4));
      row.push_back("<span>" + F(e.tcp_sigma_mm.x(), 4) + "</span>, <span>" +
                    F(e.tcp_sigma_mm.y(), 4) + "</span>, <span>" + F(e.tcp_sigma_mm.z(), 4) +
                    "</span>");
      row.push_back(F(e.tcp_95_radius_mm, 4));
      row.push_back(F(e.rms, 4) + " " + E(e.residual_unit));
      row.push_back(F(ReprojectionRms(efits), 4));
      row.push_back(F(Rms3d(efits), 4));
      row.push_back(std::to_string(e.poses_used.size()) + " / " +
                    std::to_string(e.rejected_poses.size()));
      if (report.gt_tcp_in_flange) {
        const Eigen::Vector3d err = e.tcp_in_flange - *report.gt_tcp_in_flange;
        row.push_back(F(err.norm(), 4));
        double worst = 0.0;
        for (int k = 0; k < 3; ++k) {
          worst = std::max(
              worst, e.tcp_sigma_mm(k) > 0 ? std::abs(err(k)) / e.tcp_sigma_mm(k) : std::nan(""));
        }
        row.push_back(F(worst, 2));
      }
      h.Row(row, numeric, i == 0 ? "primary" : "");
    }
    o << "</table></div><p class=\"note\">&#963; is each method's own first-order standard "
         "deviation. "
         "Reprojection and 3-D RMS are recomputed here for every method with the same model, "
         "over the poses that method used.</p>\n";
  }

  // Residual charts.
  std::vector<std::string> ids;
  std::vector<std::string> highlight;
  BarSeries left_bars{"left camera", kLeftColor, {}}, right_bars{"right camera", kRightColor, {}};
  BarSeries bars_3d{"|3-D residual|", k3dColor, {}};
  ScatterSeries left_dots{"left", kLeftColor, false, {}, {}, {}};
  ScatterSeries right_dots{"right", kRightColor, true, {}, {}, {}};
  for (const PoseFit& f : fits) {
    ids.push_back(f.id);
    highlight.push_back(f.state == PoseFit::State::kUsed ? "" : StateName(f.state));
    auto norm = [](const auto& r) {
      return r ? std::optional<double>(r->norm()) : std::optional<double>();
    };
    left_bars.values.push_back(norm(f.residual_left_px));
    right_bars.values.push_back(norm(f.residual_right_px));
    bars_3d.values.push_back(norm(f.residual_mm));
    if (f.state != PoseFit::State::kUsed) continue;
    if (f.residual_left_px) {
      left_dots.points.push_back(*f.residual_left_px);
      left_dots.labels.push_back(f.id + " left: (" + F(f.residual_left_px->x(), 3) + ", " +
                                 F(f.residual_left_px->y(), 3) + ") px");
    }
    if (f.residual_right_px) {
      right_dots.points.push_back(*f.residual_right_px);
      right_dots.labels.push_back(f.id + " right: (" + F(f.residual_right_px->x(), 3) + ", " +
                                  F(f.residual_right_px->y(), 3) + ") px");
    }
  }
  if (!ids.empty()) {
    o << "<h2>Reprojection residuals (px)</h2><p class=\"note\">Measured target centre minus the "
         "centre predicted by the "
      << E(method) << " estimate, in each camera. Rejected and skipped poses are shaded red.</p>"
      << "<div class=\"charts\">";
    BarChartOptions bar_options;
    bar_options.title = "|measured - predicted| per pose";
    bar_options.value_label = "|residual| (px)";
    bar_options.width_px = 700;
    bar_options.highlight = highlight;
    if (report.sigma_px) {
      bar_options.reference_value = std::sqrt(2.0) * *report.sigma_px;
      bar_options.reference_label =
          "expected RMS |r| = \xE2\x88\x9A"
          "2 \xCF\x83 (\xCF\x83 = " +
          F(*report.sigma_px, 3) + " px)";
    }
    o << SvgBarChart(ids, {left_bars, right_bars}, bar_options);
    ScatterOptions scatter_options;
    scatter_options.title = "residual vectors (used poses)";
    scatter_options.x_label = "du (px)";
    scatter_options.y_label = "dv (px, down)";
    scatter_options.size_px = 340;
    if (report.sigma_px) {
      scatter_options.circles = {*report.sigma_px, 3 * *report.sigma_px};
      scatter_options.circle_labels = {"1\xCF\x83", "3\xCF\x83"};
    }
    o << SvgScatter({left_dots, right_dots}, scatter_options) << "</div>\n";

    o << "<h2>3-D residuals (mm)</h2><p class=\"note\">The target centre triangulated from both "
         "measured pixels minus the TCP predicted by the estimate, in the sensor (left camera) "
         "frame.</p>";
    BarChartOptions options_3d;
    options_3d.title = "|triangulated - predicted| per pose";
    options_3d.value_label = "|residual| (mm)";
    options_3d.width_px = 1060;
    options_3d.height_px = 220;
    options_3d.highlight = highlight;
    o << SvgBarChart(ids, {bars_3d}, options_3d) << "\n";
  }

  // Pose table.
  const std::string first_id = report.poses.empty() ? "" : report.poses.front().id;
  o << "<h2>Poses</h2><table>";
  h.Row({"id", "kind", "status", "tilt vs " + E(first_id) + " (&#176;)", "facing L / R (&#176;)",
         "|r| left (px)", "|r| right (px)", "3-D dx, dy, dz (mm)", "|3-D| (mm)", "&#967;&#178;",
         "why"},
        {false, false, false, true, true, true, true, true, true, true, false}, "", true);
  for (size_t i = 0; i < fits.size(); ++i) {
    const PoseFit& f = fits[i];
    const ReportPose& pose = report.poses[i];
    std::string d3 = "&#8211;", n3 = "&#8211;";
    if (f.residual_mm) {
      d3 = F(f.residual_mm->x(), 4) + ", " + F(f.residual_mm->y(), 4) + ", " +
           F(f.residual_mm->z(), 4);
      n3 = F(f.residual_mm->norm(), 4);
    }
    const std::string facing = F(f.facing_left_deg.value_or(std::nan("")), 1) + " / " +
                               F(f.facing_right_deg.value_or(std::nan("")), 1);
    const std::string cls = f.state == PoseFit::State::kRejected  ? "rejected"
                            : f.state == PoseFit::State::kSkipped ? "skipped"
                                                                  : "";
    h.Row({E(f.id), E(KindName(pose.kind)), Tag(f.state), F(f.tilt_from_first_deg, 2), facing,
           OptPx(f.residual_left_px), OptPx(f.residual_right_px), d3, n3,
           f.chi2 ? F(*f.chi2, 2) : "&#8211;", E(WhyText(pose, f))},
          {false, false, false, true, true, true, true, true, true, true, false}, cls);
  }
  o << "</table><p class=\"note\">Tilt: angle of the tool axis to its direction in the first "
       "pose. Facing: angle between the tool axis and the line of sight to each camera (0&#176; "
       "= the target faces the camera squarely). &#967;&#178;: the pose's whitened squared "
       "residual (dof "
    << (fits.empty() ? 4 : fits.front().chi2_dof) << ").</p>\n";

  // Target crops.
  o << "<h2>Target images</h2><p class=\"legend\">Over each crop: <i style=\"color:#1a9e3a\">"
       "green</i> the fitted ellipse, <i style=\"color:#00a5bb\">+</i> its centre (detected), "
       "<i style=\"color:#d21fc9\">&#215;</i> the perspective-corrected centre the solver used, "
       "<i style=\"color:#c9a400\">&#9675;</i> the centre predicted by the estimate; the other "
       "candidates the detector saw: <i style=\"color:#e08600\">amber</i> target-like ones "
       "(screened out by their stereo size, or refused by identification), <i "
       "style=\"color:#e03c3c\">dashed red</i> those the detector rejected (hover over an "
       "outline for why).</p>"
    << "<div class=\"crops\">";
  const StereoRigParams rig_params(report.rig);
  const Eigen::Quaterniond& q = best.sensor_from_base.rotation;
  const double q_wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
  for (size_t i = 0; i < fits.size(); ++i) {
    const ReportPose& pose = report.poses[i];
    const PoseFit& f = fits[i];
    Eigen::Vector3d p;
    PredictTcpInSensor<double>(pose.base_from_flange, q_wxyz,
                               best.sensor_from_base.translation.data(), best.tcp_in_flange.data(),
                               nullptr, p.data());
    Eigen::Vector4d uv;
    const bool projects = ProjectStereo(rig_params, p.data(), uv.data());
    const std::string cls = f.state == PoseFit::State::kRejected  ? " rejected"
                            : f.state == PoseFit::State::kSkipped ? " skipped"
                                                                  : "";
    o << "<div class=\"crop" << cls << "\"><div class=\"head\"><b>" << E(pose.id) << "</b> "
      << Tag(f.state) << "</div><div class=\"views\">";
    const std::string why = WhyText(pose, f);
    for (int cam = 0; cam < 2; ++cam) {
      const ReportTargetView& view = cam == 0 ? pose.left : pose.right;
      std::optional<Eigen::Vector2d> predicted;
      if (projects) predicted = cam == 0 ? Eigen::Vector2d(uv.head<2>()) : uv.tail<2>();
      o << "<div class=\"view\">" << (cam == 0 ? "left" : "right")
        << CropSvg(view, cam == 0 ? report.rig.left : report.rig.right, predicted,
                   pose.id + (cam == 0 ? " left" : " right"))
        << ViewCaption(view) << "</div>";
    }
    o << "</div>";
    if (f.state == PoseFit::State::kRejected || f.state == PoseFit::State::kSkipped) {
      o << "<p class=\"note\">" << E(why) << "</p>";
    }
    o << "</div>";
  }
  o << "</div>\n";

  // Inputs.
  o << "<h2>Inputs</h2><table>";
  h.Row({"item", "value"}, {}, "", true);
  h.Row({"rig", E(report.rig.name)}, {});
  for (const Camera* cam : {&report.rig.left, &report.rig.right}) {
    h.Row({cam == &report.rig.left ? "left camera" : "right camera",
           std::to_string(cam->width) + " &#215; " + std::to_string(cam->height) + " px, fx " +
               F(cam->fx, 2) + ", fy " + F(cam->fy, 2) + ", cx " + F(cam->cx, 2) + ", cy " +
               F(cam->cy, 2) + " px"},
          {});
  }
  for (const std::string& note : report.rig.notes) h.Row({"rig note", E(note)}, {});
  for (const ReportKeyValue& kv : report.settings) h.Row({E(kv.key), E(kv.value)}, {});
  for (const ReportKeyValue& kv : report.versions) h.Row({E(kv.key), E(kv.value)}, {});
  for (const ReportKeyValue& kv : report.timestamps) h.Row({E(kv.key), E(kv.value)}, {});
  o << "</table>";
  if (!report.inputs.empty()) {
    o << "<h3>Files read</h3><table>";
    h.Row({"file", "digest"}, {}, "", true);
    for (const ReportInputFile& f : report.inputs) {
      h.Row({E(f.path), "<code>" + E(f.digest) + "</code>"}, {});
    }
    o << "</table>";
  }
  o << "\n<footer>Generated by tcpcal. How to read this report: docs/report.md. Units: mm and "
       "degrees; pixel coordinates follow OpenCV (integer coordinates are pixel centres)."
       "</footer></main></body></html>\n";
  return o.str();
}

void WriteCalibrationReport(const std::filesystem::path& path, const CalibrationReport& report) {
  WriteFileAtomically(path, RenderCalibrationReportHtml(report));
}

}  // namespace tcpcal
