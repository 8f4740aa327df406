#include "tcpcal/vision/target_detector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "tcpcal/util/check.h"
#include "tcpcal/util/robust_statistics.h"
#include "tcpcal/util/units.h"
#include "tcpcal/vision/blob_boxes.h"
#include "tcpcal/vision/circle_pose.h"
#include "tcpcal/vision/contour_shape.h"

namespace tcpcal {
namespace {

// Automatic profile half length (px): plateaus of a step blurred by sigma <= ~1 px are reached
// within 3 sigma of the edge, plus up to 0.5 px of coarse-ellipse error.
constexpr double kAutoProfileHalfLengthPx = 3.5;
// Plateau levels are averaged over this length at each end of a profile (px).
constexpr double kPlateauLengthPx = 1.0;
// The line fit that locates the mid-level crossing uses the samples between these fractions of
// the local contrast: the near-linear part of a blurred step.
constexpr double kEdgeBandFraction = 0.25;
// More profiles than this fraction leaving the image means the target is cut by the border.
constexpr double kMaxOffImageFraction = 0.05;
constexpr int kMinEdgePoints = 12;
// The first pass's geometric fit stops when a step lowers its cost by less than this fraction.
constexpr double kFirstPassRelativeTolerance = 1e-3;
// The second threshold level is traced in boxes around the first level's blobs unless they
// cover more than this fraction of the search region.
constexpr double kMaxUpperBoxFraction = 0.5;

// "(u, v)" with one decimal: what std::ostream's fixed precision 1 prints, without building a
// stream (locale and buffer set-up cost more than the text; every candidate's verdict names its
// position).
std::string FormatPx(const Eigen::Vector2d& p) {
  char text[64];
  std::snprintf(text, sizeof(text), "(%.1f, %.1f)", p.x(), p.y());
  return text;
}

// A value with three significant digits, as std::ostream's precision 3 prints it.
std::string Sig3(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3g", value);
  return text;
}

// Bilinear interpolation; caller guarantees 0 <= u <= cols - 1, 0 <= v <= rows - 1.
double SampleBilinear(const cv::Mat& img, double u, double v) {
  const int u0 = std::min(static_cast<int>(u), img.cols - 2);
  const int v0 = std::min(static_cast<int>(v), img.rows - 2);
  const double fu = u - u0, fv = v - v0;
  // Rows by the step directly (cv::Mat::ptr reads the step through its size array).
  const uchar* r0 = img.data + static_cast<size_t>(v0) * img.step[0];
  const uchar* r1 = r0 + img.step[0];
  return (1.0 - fv) * ((1.0 - fu) * r0[u0] + fu * r0[u0 + 1]) +
         fv * ((1.0 - fu) * r1[u0] + fu * r1[u0 + 1]);
}

struct EdgePoint {
  Eigen::Vector2d point;  // in the working image's coordinates
  double high = 0.0;      // inner plateau (target) level, DN in the working polarity
  double low = 0.0;       // outer plateau (background) level
  double width = std::numeric_limits<double>::quiet_NaN();  // 10-90 % distance, px
};

enum class EdgeOutcome { kOk, kOffImage, kNoEdge };

// The mid-level crossing of the intensity profile through p along the outward normal n.
EdgeOutcome EdgeAlongNormal(const cv::Mat& img, const Eigen::Vector2d& p, const Eigen::Vector2d& n,
                            double half, double step, double min_contrast, EdgePoint* out) {
  const Eigen::Vector2d a = p - half * n, b = p + half * n;
  const double max_u = img.cols - 1, max_v = img.rows - 1;
  if (std::min(a.x(), b.x()) < 0.0 || std::min(a.y(), b.y()) < 0.0 ||
      std::max(a.x(), b.x()) > max_u || std::max(a.y(), b.y()) > max_v) {
    return EdgeOutcome::kOffImage;
  }
  const int num_steps = static_cast<int>(std::lround(half / step));
  const int num = 2 * num_steps + 1;
  double f[256];
  TCPCAL_CHECK_MSG(num <= 256, "profile of " << num << " samples");
  for (int k = 0; k < num; ++k) {
    const Eigen::Vector2d q = p + ((k - num_steps) * step) * n;
    f[k] = SampleBilinear(img, q.x(), q.y());
  }
  const int plateau =
      std::max(1, static_cast<int>(std::lround(std::min(kPlateauLengthPx, half / 3) / step)));
  double high = 0.0, low = 0.0;
  for (int k = 0; k < plateau; ++k) {
    high += f[k];
    low += f[num - 1 - k];
  }
  high /= plateau;
  low /= plateau;
  const double contrast = high - low;
  if (!(contrast >= min_contrast)) return EdgeOutcome::kNoEdge;
  const double mid = 0.5 * (high + low);
  // Among the downward mid-level crossings, the steepest is the edge (noise makes extra
  // crossings only where the profile is flat).
  int best = -1;
  double best_drop = 0.0;
  for (int k = 0; k + 1 < num; ++k) {
    if (f[k] >= mid && f[k + 1] < mid && f[k] - f[k + 1] > best_drop) {
      best_drop = f[k] - f[k + 1];
      best = k;
    }
  }
  if (best < 0) return EdgeOutcome::kNoEdge;
  const double band_high = high - kEdgeBandFraction * contrast;
  const double band_low = low + kEdgeBandFraction * contrast;
  int first = best, last = best + 1;
  while (first - 1 >= 0 && f[first - 1] <= band_high && f[first - 1] >= f[first]) --first;
  while (last + 1 < num && f[last + 1] >= band_low && f[last + 1] <= f[last]) ++last;
  // Least-squares line f = alpha + beta s over [first, last] (s in steps from `best`).
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const int m = last - first + 1;
  for (int k = first; k <= last; ++k) {
    const double s = k - best;
    sx += s;
    sy += f[k];
    sxx += s * s;
    sxy += s * f[k];
  }
  const double denom = m * sxx - sx * sx;
  const double beta = (m * sxy - sx * sy) / denom;
  const double alpha = (sy - beta * sx) / m;
  if (!(beta < 0.0)) return EdgeOutcome::kNoEdge;
  double s0 = (mid - alpha) / beta;  // in steps from `best`
  s0 = std::clamp(s0, static_cast<double>(first - best) - 1.0,
                  static_cast<double>(last - best) + 1.0);
  const double s_px = (best - num_steps + s0) * step;
  out->point = p + s_px * n;
  out->high = high;
  out->low = low;
  // The 10 % and 90 % crossings nearest the edge, interpolated between samples.
  const double level_in = high - 0.1 * contrast, level_out = low + 0.1 * contrast;
  int k_in = best;
  while (k_in >= 0 && f[k_in] < level_in) --k_in;
  int k_out = best + 1;
  while (k_out < num && f[k_out] > level_out) ++k_out;
  if (k_in >= 0 && k_out < num) {
    const double s_in = k_in + (f[k_in] - level_in) / std::max(f[k_in] - f[k_in + 1], 1e-9);
    const double s_out = k_out - (level_out - f[k_out]) / std::max(f[k_out - 1] - f[k_out], 1e-9);
    out->width = std::max(0.0, s_out - s_in) * step;
  }
  return EdgeOutcome::kOk;
}

// The grey-level histogram of an 8-bit image, with its darkest and brightest occupied levels:
// one pass serves the contrast check and both Otsu levels.
struct Histogram {
  std::array<double, 256> count{};
  int min_dn = 0;
  int max_dn = 0;
};

Histogram HistogramOf(const cv::Mat& image) {
  // Four tables for neighbouring pixels: a run of equal pixels (a flat background) would
  // otherwise make every increment wait for the one before it. Eight pixels a step halve the
  // loop's own instructions.
  std::array<std::array<uint32_t, 256>, 4> tables{};
  for (int y = 0; y < image.rows; ++y) {
    const uchar* row = image.ptr<uchar>(y);
    int x = 0;
    for (; x + 8 <= image.cols; x += 8) {
      ++tables[0][row[x]];
      ++tables[1][row[x + 1]];
      ++tables[2][row[x + 2]];
      ++tables[3][row[x + 3]];
      ++tables[0][row[x + 4]];
      ++tables[1][row[x + 5]];
      ++tables[2][row[x + 6]];
      ++tables[3][row[x + 7]];
    }
    for (; x < image.cols; ++x) ++tables[0][row[x]];
  }
  std::array<uint32_t, 256> counts{};
  for (int v = 0; v < 256; ++v)
    counts[v] = tables[0][v] + tables[1][v] + tables[2][v] + tables[3][v];
  Histogram h;
  for (int v = 0; v < 256; ++v) h.count[v] = counts[v];
  h.min_dn = 0;
  while (h.min_dn < 255 && counts[h.min_dn] == 0) ++h.min_dn;
  h.max_dn = 255;
  while (h.max_dn > 0 && counts[h.max_dn] == 0) --h.max_dn;
  return h;
}

// Otsu's threshold over the histogram bins (first, 255]: the level t that best splits them into
// (first, t] and (t, 255] by between-class variance. first = -1 is Otsu's threshold of the whole
// image (pixels above t are the bright class); a first Otsu level splits the bright class again
// (a bright disk against bright clutter).
int OtsuAbove(const Histogram& h, int first) {
  const std::array<double, 256>& hist = h.count;
  double total = 0.0, sum = 0.0;
  for (int v = first + 1; v < 256; ++v) {
    total += hist[v];
    sum += v * hist[v];
  }
  double w0 = 0.0, sum0 = 0.0, best = -1.0;
  int level = std::max(first, 0);
  for (int v = first + 1; v < 255; ++v) {
    w0 += hist[v];
    sum0 += v * hist[v];
    const double w1 = total - w0;
    if (w0 <= 0.0 || w1 <= 0.0) continue;
    const double m0 = sum0 / w0, m1 = (sum - sum0) / w1;
    const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (between > best) {
      best = between;
      level = v;
    }
  }
  return level;
}

// `image` opened (eroded, then dilated) with a square of side `side_px`; 1 = `image` itself.
// Pixels beyond the image are ignored, also when it is a view into a larger one, so a view is
// opened as its copy would be.
cv::Mat Opened(const cv::Mat& image, int side_px) {
  if (side_px <= 1) return image;
  const cv::Mat square = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(side_px, side_px));
  cv::Mat opened;
  cv::morphologyEx(image, opened, cv::MORPH_OPEN, square, cv::Point(-1, -1), 1,
                   cv::BORDER_CONSTANT | cv::BORDER_ISOLATED);
  return opened;
}

// The binary image of `opened` above `level` (cv::threshold's THRESH_BINARY). An opening with a
// flat square commutes with a threshold: for `opened` the grey image's opening, this is the
// opened binary image of the grey image above `level`. One grey opening serves both Otsu
// levels, where opening each level's binary image read the region once per level.
cv::Mat BinaryAbove(const cv::Mat& opened, int level) {
  cv::Mat binary;
  cv::threshold(opened, binary, level, 255, cv::THRESH_BINARY);
  return binary;
}

// The outer boundary of every blob of `binary`, at every level of nesting when `nested` (else
// the outermost only), plus `offset`, in cv::findContours' order.
std::vector<std::vector<cv::Point>> BlobBoundaries(const cv::Mat& binary, bool nested,
                                                   cv::Point offset) {
  std::vector<std::vector<cv::Point>> found;
  if (!nested) {
    cv::findContours(binary, found, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, offset);
    return found;
  }
  // Two levels: blobs' outer boundaries (parent -1, at any depth of nesting) and holes.
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(binary, found, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE, offset);
  std::vector<std::vector<cv::Point>> outer;
  for (size_t k = 0; k < found.size(); ++k) {
    if (hierarchy[k][3] < 0) outer.push_back(std::move(found[k]));
  }
  return outer;
}

double TotalArea(const std::vector<cv::Rect>& boxes) {
  double area_px = 0.0;
  for (const cv::Rect& box : boxes) area_px += box.area();
  return area_px;
}

// The second Otsu level's blob boundaries (nested), traced only where they can be candidates.
// A blob of the second level lies inside one of the first (brighter pixels still; an opening
// keeps the inclusion), and a blob at most w px wide has a minor axis (from its moments) of at
// most 2 w - 1 px: only the boxes of the first level's blobs at least (min_diameter_px + 1) / 2
// px wide and high can hold a candidate. The boxes are grown by a margin, overlapping ones
// merged, and each is traced alone; a blob that comes within `exact_px` of a side cut out of the
// region is dropped (it may be cut by that side, which a contour sees one pixel away, or lie
// within an opening's reach of it; the blob lies in another first-level blob, whose box holds it
// whole if it can be a candidate). What is left
// are the blobs that tracing the whole region gives, bar ones too narrow to be candidates, in
// its order (start points in reverse raster order). A clean frame is traced in a few
// target-sized boxes. In a cluttered one, whose tool body is one first-level blob, those boxes
// cover most of the region; the second level is then traced in the boxes around its own blobs
// (BlobBoxesAbove, blob_boxes.h: every blob of the region, whole), where it is sparse, else as a
// whole.
std::vector<std::vector<cv::Point>> UpperLevelBoundaries(
    const cv::Mat& opened, int upper, const std::vector<std::vector<cv::Point>>& primary,
    const TargetDetectorOptions& options) {
  const cv::Rect whole(0, 0, opened.cols, opened.rows);
  const int exact_px = std::max(options.opening_px, 0) + 1;
  const int margin_px = exact_px + 1;
  std::vector<cv::Rect> boxes;
  for (const std::vector<cv::Point>& contour : primary) {
    const cv::Rect box = cv::boundingRect(contour);
    if (std::min(box.width, box.height) < 0.5 * (options.min_diameter_px + 1.0)) continue;
    boxes.push_back(cv::Rect(box.x - margin_px, box.y - margin_px, box.width + 2 * margin_px,
                             box.height + 2 * margin_px) &
                    whole);
  }
  std::vector<cv::Rect> kept = MergedBoxes(boxes);
  // Boxes over most of the region (clutter) cost more than the region traced once.
  if (TotalArea(kept) > kMaxUpperBoxFraction * whole.area()) {
    kept = BlobBoxesAbove(opened, upper, margin_px);
    if (TotalArea(kept) > kMaxUpperBoxFraction * whole.area()) kept.assign(1, whole);
  }
  std::vector<std::vector<cv::Point>> out;
  for (const cv::Rect& box : kept) {
    const int exact_left = box.x == 0 ? 0 : box.x + exact_px;
    const int exact_top = box.y == 0 ? 0 : box.y + exact_px;
    const int exact_right = box.br().x == whole.width ? whole.width : box.br().x - exact_px;
    const int exact_bottom = box.br().y == whole.height ? whole.height : box.br().y - exact_px;
    for (std::vector<cv::Point>& contour :
         BlobBoundaries(BinaryAbove(opened(box), upper), true, box.tl())) {
      const cv::Rect r = cv::boundingRect(contour);
      if (r.x < exact_left || r.y < exact_top || r.br().x > exact_right ||
          r.br().y > exact_bottom) {
        continue;
      }
      out.push_back(std::move(contour));
    }
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return std::make_pair(a[0].y, a[0].x) > std::make_pair(b[0].y, b[0].x);
  });
  return out;
}

struct Candidate {
  Ellipse coarse;  // working-image coordinates
  double area_px = 0.0;
  double contrast_dn = std::numeric_limits<double>::quiet_NaN();
  double saturated_fraction = std::numeric_limits<double>::quiet_NaN();
  Status rejection;  // OK when accepted
  CandidateVerdict verdict = CandidateVerdict::kAccepted;
};

// The ellipse of a blob from its boundary contour: the ellipse with the region's area, centroid
// and second moments (Green's theorem over the polygon, linear in its length: a filled ellipse
// of semi-axes a, b has variances a^2 / 4 and b^2 / 4 along its axes). An algebraic fit to the
// contour points (cv::fitEllipse) costs an SVD of every contour, a third of a cluttered frame's
// detection; this seeds the same sub-pixel refinement. The contour runs through the blob's
// boundary pixel centres, half a pixel inside the edge, so half a pixel is added to each axis.
// A contour enclosing no area (a line of pixels) gives its points' extent as the major axis.
Ellipse CoarseEllipse(const ContourShape& m) {
  Ellipse e;
  const double area = std::abs(m.m00);
  if (area < 1.0) {
    const cv::Rect& box = m.box;
    e.center = Eigen::Vector2d(box.x + 0.5 * (box.width - 1), box.y + 0.5 * (box.height - 1));
    e.semi_major = 0.5 * std::hypot(box.width - 1, box.height - 1) + 0.5;
    e.semi_minor = 0.5;
    e.angle_rad = std::atan2(box.height - 1, box.width - 1);
    return e;
  }
  e.center = Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00);
  const double xx = m.mu20 / m.m00, yy = m.mu02 / m.m00, xy = m.mu11 / m.m00;
  const double mean = 0.5 * (xx + yy);
  const double spread = std::hypot(0.5 * (xx - yy), xy);
  e.semi_major = 2.0 * std::sqrt(std::max(mean + spread, 0.0)) + 0.5;
  e.semi_minor = 2.0 * std::sqrt(std::max(mean - spread, 0.0)) + 0.5;
  e.angle_rad = std::remainder(0.5 * std::atan2(2.0 * xy, xx - yy), M_PI);
  return e;
}

// An ellipse grown (or shrunk) by a margin, and which pixel centres it contains:
// (u/a)^2 + (v/b)^2 <= 1 in its axes, the semi-axes never below half a pixel, so that a small
// blob keeps an inner region.
class GrownEllipse {
 public:
  GrownEllipse(const Ellipse& e, double margin_px)
      : center_(e.center),
        c_(std::cos(e.angle_rad)),
        s_(std::sin(e.angle_rad)),
        a_(std::max(e.semi_major + margin_px, 0.5)),
        b_(std::max(e.semi_minor + margin_px, 0.5)) {}

  bool Contains(int x, int y) const {
    const double dx = x - center_.x(), dy = y - center_.y();
    const double u = c_ * dx + s_ * dy, v = -s_ * dx + c_ * dy;
    return (u / a_) * (u / a_) + (v / b_) * (v / b_) <= 1.0;
  }

  // The pixels of row y inside, as [first, last] within [x0, x1] (first > last: none). The
  // chord from the row's quadratic, its ends settled by Contains() itself, so that the pixels
  // are exactly those Contains() accepts (a chord is one interval).
  std::pair<int, int> Span(int y, int x0, int x1) const {
    const double dy = y - center_.y();
    const double ia2 = 1.0 / (a_ * a_), ib2 = 1.0 / (b_ * b_);
    const double qa = c_ * c_ * ia2 + s_ * s_ * ib2;
    const double qb = 2.0 * c_ * s_ * dy * (ia2 - ib2);
    const double qc = dy * dy * (s_ * s_ * ia2 + c_ * c_ * ib2) - 1.0;
    const double disc = qb * qb - 4.0 * qa * qc;
    const double mid = center_.x() - qb / (2.0 * qa);
    const double half = disc > 0.0 ? std::sqrt(disc) / (2.0 * qa) : 0.0;
    int first = std::clamp(static_cast<int>(std::ceil(mid - half)), x0, x1 + 1);
    int last = std::clamp(static_cast<int>(std::floor(mid + half)), x0 - 1, x1);
    if (disc <= 0.0) last = first - 1;
    while (first > x0 && Contains(first - 1, y)) --first;
    while (first <= last && !Contains(first, y)) ++first;
    while (last < x1 && Contains(last + 1, y)) ++last;
    while (last >= first && !Contains(last, y)) --last;
    return {first, last};
  }

 private:
  Eigen::Vector2d center_;
  double c_, s_, a_, b_;
};

// The inner region (the ellipse shrunk by 2 px) and the ring 2-5 px outside it, row by row:
// each is one chord (the ring two) per row of the ellipse's box, so the cost is in the pixels
// summed, not in a test of every pixel of the box.
void MeasureRegions(const cv::Mat& img, const Ellipse& e, double* contrast, double* saturated) {
  *contrast = 0.0;
  *saturated = 0.0;
  const double reach = e.semi_major + 6.0;
  const int x0 = std::max(0, static_cast<int>(std::floor(e.center.x() - reach)));
  const int y0 = std::max(0, static_cast<int>(std::floor(e.center.y() - reach)));
  const int x1 = std::min(img.cols - 1, static_cast<int>(std::ceil(e.center.x() + reach)));
  const int y1 = std::min(img.rows - 1, static_cast<int>(std::ceil(e.center.y() + reach)));
  const GrownEllipse inner(e, -2.0), ring_in(e, 2.0), ring_out(e, 5.0);
  // Sums of grey levels, exact in integers: a row's chord sums to at most 255 * cols.
  const auto sum = [](const uint8_t* row, int first, int last) {
    uint32_t total = 0;
    for (int x = first; x <= last; ++x) total += row[x];
    return static_cast<int64_t>(total);
  };
  const auto count_max = [](const uint8_t* row, int first, int last) {
    uint32_t count = 0;
    for (int x = first; x <= last; ++x) count += row[x] == 255;
    return static_cast<int64_t>(count);
  };
  int64_t sum_inner = 0, sum_ring = 0, num_inner = 0, num_ring = 0, num_max = 0;
  for (int y = y0; y <= y1; ++y) {
    const uint8_t* row = img.ptr<uint8_t>(y);
    const auto [in_first, in_last] = inner.Span(y, x0, x1);
    num_max += count_max(row, in_first, in_last);
    sum_inner += sum(row, in_first, in_last);
    num_inner += std::max(0, in_last - in_first + 1);
    // The ring's chord is the outer chord without the chord 2 px out, which lies inside it:
    // the two pieces either side of the hole, or the whole outer chord where the row misses it.
    const auto [out_first, out_last] = ring_out.Span(y, x0, x1);
    const auto [hole_first, hole_last] = ring_in.Span(y, x0, x1);
    if (hole_first <= hole_last) {
      sum_ring += sum(row, out_first, hole_first - 1) + sum(row, hole_last + 1, out_last);
    } else {
      sum_ring += sum(row, out_first, out_last);
    }
    num_ring += std::max(0, out_last - out_first + 1) - std::max(0, hole_last - hole_first + 1);
  }
  if (num_inner == 0 || num_ring == 0) return;
  *contrast = static_cast<double>(sum_inner) / static_cast<double>(num_inner) -
              static_cast<double>(sum_ring) / static_cast<double>(num_ring);
  *saturated = static_cast<double>(num_max) / static_cast<double>(num_inner);
}

// Blob area over the area of its contour's convex hull.
double Convexity(const std::vector<cv::Point>& contour, const ContourShape& shape) {
  return shape.area_px2 / std::max(ConvexHullArea(contour, shape.box), 1.0);
}

// RMS Sampson distance of the contour points (plus `shift`, into the coarse ellipse's
// coordinates) to the coarse ellipse shrunk by half a pixel: the contour runs through the
// boundary pixels' centres.
double CoarseResidual(const std::vector<cv::Point>& contour, const Ellipse& coarse,
                      const Eigen::Vector2d& shift) {
  Ellipse fitted = coarse;
  fitted.semi_major -= 0.5;
  fitted.semi_minor -= 0.5;
  const EllipseParams params = ParamsFromEllipse(fitted);
  double sum_r2 = 0.0;
  for (const cv::Point& p : contour) {
    const Eigen::Vector2d q = Eigen::Vector2d(p.x, p.y) + shift;
    if ((q - fitted.center).norm() > 1e-9) sum_r2 += std::pow(SampsonDistance(params, q), 2);
  }
  return std::sqrt(sum_r2 / contour.size());
}

// The foot points and outward normals of edge profiles `spacing` px apart along the ellipse:
// EllipsePoint and EllipseNormal with the axis rotation and each parameter's sine and cosine
// computed once.
std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> ProfilesAlong(const Ellipse& e,
                                                                       double spacing) {
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> out;
  const double cos_angle = std::cos(e.angle_rad), sin_angle = std::sin(e.angle_rad);
  Eigen::Matrix2d rotation;
  rotation << cos_angle, -sin_angle, sin_angle, cos_angle;
  const double a = e.semi_major, b = e.semi_minor;
  double t = 0.0;
  while (t < 2.0 * M_PI) {
    const double cos_t = std::cos(t), sin_t = std::sin(t);
    out.emplace_back(e.center + rotation * Eigen::Vector2d(a * cos_t, b * sin_t),
                     (rotation * Eigen::Vector2d(b * cos_t, a * sin_t)).normalized());
    const double speed = std::hypot(a * sin_t, b * cos_t);
    t += spacing / std::max(speed, 1e-6);
  }
  return out;
}

// Sub-pixel refinement of one candidate. `work` is the bright-target image, `offset` where its
// (0, 0) is in the full image.
StatusOr<CircularTarget> RefineCandidate(const cv::Mat& work, const Eigen::Vector2d& offset,
                                         const Candidate& candidate, const Camera* camera,
                                         const TargetDetectorOptions& options) {
  Ellipse current = candidate.coarse;
  CircularTarget target;
  for (int pass = 0; pass < 2; ++pass) {
    const double half = options.profile_half_length_px > 0.0
                            ? options.profile_half_length_px
                            : std::min(kAutoProfileHalfLengthPx, 0.45 * current.semi_minor);
    const auto profiles = ProfilesAlong(current, options.edge_spacing_px);
    std::vector<EdgePoint> edges;
    int off_image = 0;
    for (const auto& [p, n] : profiles) {
      EdgePoint edge;
      const EdgeOutcome outcome = EdgeAlongNormal(work, p, n, half, options.profile_step_px,
                                                  0.5 * options.min_contrast_dn, &edge);
      if (outcome == EdgeOutcome::kOk) edges.push_back(edge);
      if (outcome == EdgeOutcome::kOffImage) ++off_image;
    }
    const Eigen::Vector2d where = current.center + offset;
    if (off_image > kMaxOffImageFraction * profiles.size()) {
      return OutOfRange("candidate at " + FormatPx(where) + " touches the image border");
    }
    if (static_cast<int>(edges.size()) < kMinEdgePoints) {
      return FailedCheck("candidate at " + FormatPx(where) + ": only " +
                         std::to_string(edges.size()) + " edge points of " +
                         std::to_string(profiles.size()) + " profiles");
    }
    const bool final_pass = pass == 1;
    const bool undistort = final_pass && camera != nullptr;
    std::vector<Eigen::Vector2d> points;
    points.reserve(edges.size());
    for (const EdgePoint& e : edges) {
      const Eigen::Vector2d uv = e.point + offset;
      if (!undistort) {
        points.push_back(uv);
        continue;
      }
      const StatusOr<Eigen::Vector2d> xn = camera->Undistort(uv, options.undistort);
      if (!xn.ok()) continue;  // far outside the lens's valid field; the rest still fit
      points.emplace_back(camera->fx * xn->x() + camera->cx, camera->fy * xn->y() + camera->cy);
    }
    const StatusOr<Ellipse> direct = FitEllipseDirect(points);
    if (!direct.ok()) {
      return FailedCheck("candidate at " + FormatPx(where) + ": " + direct.status().message());
    }
    // The first pass only places the second pass's profiles (3.5 px long): a loose minimum
    // does, and saves a quarter of the refinement (the final centres move by < 1e-5 px).
    EllipseFitOptions fit_options = options.fit;
    if (!final_pass) {
      fit_options.relative_tolerance =
          std::max(fit_options.relative_tolerance, kFirstPassRelativeTolerance);
    }
    const StatusOr<EllipseFit> fit = FitEllipseGeometric(points, *direct, fit_options);
    if (!fit.ok()) {
      return FailedCheck("candidate at " + FormatPx(where) + ": " + fit.status().message());
    }
    if (!final_pass) {
      current = fit->ellipse;
      current.center -= offset;
      continue;
    }
    target.undistorted = undistort;
    target.ellipse = fit->ellipse;
    target.conic = NormalizeConic(ConicFromEllipse(fit->ellipse));
    target.center_covariance_px2 = fit->covariance.topLeftCorner<2, 2>();
    target.center_px =
        undistort
            ? PixelFromNormalized(
                  *camera, Eigen::Vector2d((fit->ellipse.center.x() - camera->cx) / camera->fx,
                                           (fit->ellipse.center.y() - camera->cy) / camera->fy))
            : fit->ellipse.center;
    std::vector<double> high, low, contrast, width;
    for (const EdgePoint& e : edges) {
      high.push_back(e.high);
      low.push_back(e.low);
      contrast.push_back(e.high - e.low);
      if (std::isfinite(e.width)) width.push_back(e.width);
    }
    const bool dark = options.polarity == TargetPolarity::kDark;
    TargetQuality& q = target.quality;
    q.edge_rms_px = fit->rms;
    q.contrast_dn = Median(contrast);
    q.foreground_dn = dark ? 255.0 - Median(high) : Median(high);
    q.background_dn = dark ? 255.0 - Median(low) : Median(low);
    q.num_edge_points = fit->num_inliers;
    q.num_outliers = static_cast<int>(points.size()) - fit->num_inliers;
    q.saturated_fraction = candidate.saturated_fraction;
    q.edge_width_px = width.empty() ? std::numeric_limits<double>::quiet_NaN() : Median(width);
  }
  return target;
}

}  // namespace

void TargetDetectorOptions::Check() const {
  TCPCAL_CHECK_MSG(adaptive_block_px >= 3 && adaptive_block_px % 2 == 1,
                   "adaptive_block_px=" << adaptive_block_px);
  TCPCAL_CHECK_MSG(std::isfinite(adaptive_offset_dn), "adaptive_offset_dn");
  TCPCAL_CHECK_MSG(opening_px >= 1 && opening_px <= 15, "opening_px=" << opening_px);
  TCPCAL_CHECK_MSG(min_diameter_px > 0.0, "min_diameter_px=" << min_diameter_px);
  TCPCAL_CHECK_MSG(max_diameter_px == 0.0 || max_diameter_px >= min_diameter_px,
                   "max_diameter_px=" << max_diameter_px);
  TCPCAL_CHECK_MSG(threshold_levels == 1 || threshold_levels == 2,
                   "threshold_levels=" << threshold_levels);
  TCPCAL_CHECK_MSG(min_blob_area_px >= 1, "min_blob_area_px=" << min_blob_area_px);
  TCPCAL_CHECK_MSG(min_contrast_dn > 0.0 && min_contrast_dn < 255.0,
                   "min_contrast_dn=" << min_contrast_dn);
  TCPCAL_CHECK_MSG(min_convexity > 0.0 && min_convexity <= 1.0, "min_convexity=" << min_convexity);
  TCPCAL_CHECK_MSG(max_coarse_residual_px > 0.0,
                   "max_coarse_residual_px=" << max_coarse_residual_px);
  TCPCAL_CHECK_MSG(max_saturated_fraction >= 0.0 && max_saturated_fraction <= 1.0,
                   "max_saturated_fraction=" << max_saturated_fraction);
  TCPCAL_CHECK_MSG(expected_diameter_px >= 0.0, "expected_diameter_px=" << expected_diameter_px);
  TCPCAL_CHECK_MSG(edge_spacing_px >= 0.1, "edge_spacing_px=" << edge_spacing_px);
  TCPCAL_CHECK_MSG(profile_half_length_px >= 0.0 && profile_half_length_px <= 30.0,
                   "profile_half_length_px=" << profile_half_length_px);
  TCPCAL_CHECK_MSG(profile_step_px >= 0.05 && profile_step_px <= 1.0,
                   "profile_step_px=" << profile_step_px);
  fit.Check();
  undistort.Check();
}

std::string CandidateLabel(const Eigen::Vector2d& center_px, double major_px) {
  return "candidate at " + FormatPx(center_px) + " (" + std::to_string(std::lround(major_px)) +
         " px across)";
}

const char* CandidateVerdictName(CandidateVerdict verdict) {
  switch (verdict) {
    case CandidateVerdict::kAccepted:
      return "accepted";
    case CandidateVerdict::kTouchesBorder:
      return "touches_border";
    case CandidateVerdict::kTooSmall:
      return "too_small";
    case CandidateVerdict::kTooLarge:
      return "too_large";
    case CandidateVerdict::kNotConvex:
      return "not_convex";
    case CandidateVerdict::kNotElliptical:
      return "not_elliptical";
    case CandidateVerdict::kLowContrast:
      return "low_contrast";
    case CandidateVerdict::kSaturated:
      return "saturated";
    case CandidateVerdict::kNoEdge:
      return "no_edge";
    case CandidateVerdict::kScreened:
      return "screened";
  }
  return "?";
}

// What the first stage found, kept for the second.
struct TargetCandidateSearch::State {
  const Camera* camera = nullptr;
  TargetDetectorOptions options;
  cv::Mat work;  // the region plus the profiles' margin, bright-target polarity
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  // where work(0, 0) is in the image
  bool region_is_image = true;
  std::vector<Candidate> candidates;  // largest blob first
  std::vector<TargetCandidate> records;
  Status status;
};

TargetCandidateSearch::TargetCandidateSearch(const cv::Mat& image, const Camera* camera,
                                             const TargetDetectorOptions& options)
    : state_(std::make_unique<State>()) {
  TCPCAL_CHECK_MSG(!image.empty() && image.type() == CV_8UC1,
                   "DetectCircularTargets needs a CV_8UC1 image, got type " << image.type());
  options.Check();
  State& st = *state_;
  st.camera = camera;
  st.options = options;
  const cv::Rect full(0, 0, image.cols, image.rows);
  const cv::Rect region = options.roi ? (*options.roi & full) : full;
  if (region.empty()) {
    st.status = InvalidArgument("the ROI lies outside the image");
    return;
  }

  // Working image: the region plus a margin for the edge profiles, bright-target polarity.
  const int margin = static_cast<int>(
      std::ceil(std::max(options.profile_half_length_px, kAutoProfileHalfLengthPx) + 2.0));
  const cv::Rect expanded = cv::Rect(region.x - margin, region.y - margin,
                                     region.width + 2 * margin, region.height + 2 * margin) &
                            full;
  cv::Mat work;
  if (options.polarity == TargetPolarity::kDark) {
    cv::bitwise_not(image(expanded), work);
  } else {
    work = image(expanded);
  }
  const Eigen::Vector2d offset(expanded.x, expanded.y);
  const cv::Rect region_in_work(region.x - expanded.x, region.y - expanded.y, region.width,
                                region.height);
  const cv::Mat search = work(region_in_work);

  const Histogram histogram = HistogramOf(search);
  const double min_dn = histogram.min_dn, max_dn = histogram.max_dn;
  if (max_dn - min_dn < options.min_contrast_dn) {
    std::ostringstream os;
    os << "no target: the " << (region == full ? "image" : "ROI") << " is uniform (" << min_dn
       << ".." << max_dn << " DN, less than min_contrast_dn " << options.min_contrast_dn << ")";
    st.status = NotFound(os.str());
    return;
  }
  // Blobs of the primary binary image (Otsu's or the adaptive threshold) and, for Otsu with
  // threshold_levels 2, of Otsu's split of the bright class (a disk straight on clutter as
  // bright as the first level merges with it there, not at the second).
  std::vector<std::vector<cv::Point>> contours;
  const int level = OtsuAbove(histogram, -1);
  cv::Mat opened;
  if (options.threshold == ThresholdMethod::kOtsu) {
    opened = Opened(search, options.opening_px);
    contours = BlobBoundaries(BinaryAbove(opened, level), options.nested_blobs, cv::Point(0, 0));
  } else {
    cv::Mat binary;
    cv::adaptiveThreshold(search, binary, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY,
                          options.adaptive_block_px, -options.adaptive_offset_dn);
    contours =
        BlobBoundaries(Opened(binary, options.opening_px), options.nested_blobs, cv::Point(0, 0));
  }
  const size_t num_primary_contours = contours.size();
  if (options.threshold == ThresholdMethod::kOtsu && options.threshold_levels > 1) {
    const int upper = OtsuAbove(histogram, level);
    if (upper > level + options.min_contrast_dn && upper < max_dn) {
      std::vector<std::vector<cv::Point>> upper_contours =
          options.nested_blobs ? UpperLevelBoundaries(opened, upper, contours, options)
                               : BlobBoundaries(BinaryAbove(opened, upper), false, cv::Point(0, 0));
      for (auto& contour : upper_contours) contours.push_back(std::move(contour));
    }
  }

  const bool region_is_image = region == full;
  std::vector<Candidate> candidates;
  size_t num_primary = 0;
  for (size_t k = 0; k < contours.size(); ++k) {
    const std::vector<cv::Point>& contour = contours[k];
    if (contour.size() < 5) continue;
    const ContourShape shape = ShapeOfContour(contour);
    const double area = shape.area_px2 + 0.5 * shape.perimeter_px + 1.0;
    if (area < options.min_blob_area_px) continue;
    Candidate c;
    c.area_px = area;
    c.coarse = CoarseEllipse(shape);
    c.coarse.center += Eigen::Vector2d(region_in_work.x, region_in_work.y);
    const double a = c.coarse.semi_major, b = c.coarse.semi_minor;
    const bool primary = k < num_primary_contours;
    if (!primary) {
      // The same blob as a primary candidate (similar centre and size) is that candidate.
      bool duplicate = false;
      for (size_t m = 0; m < num_primary && !duplicate; ++m) {
        const Ellipse& e = candidates[m].coarse;
        duplicate = (e.center - c.coarse.center).norm() < std::max(2.0, 0.1 * a) &&
                    std::abs(e.semi_major / a - 1.0) < 0.25;
      }
      if (duplicate) continue;
    }
    // The line naming a rejected candidate.
    const auto at = [&] { return CandidateLabel(c.coarse.center + offset, 2 * a); };
    const cv::Rect& box = shape.box;
    if (box.x <= 0 || box.y <= 0 || box.x + box.width >= region.width ||
        box.y + box.height >= region.height) {
      c.rejection = OutOfRange(at() + " touches the " +
                               std::string(region_is_image ? "image" : "ROI") + " border");
      c.verdict = CandidateVerdict::kTouchesBorder;
    } else if (2 * b < options.min_diameter_px) {
      c.rejection = FailedCheck(at() + " is too small: " + Sig3(2 * b) + " px across < " +
                                Sig3(options.min_diameter_px) + " px");
      c.verdict = CandidateVerdict::kTooSmall;
    } else if (options.max_diameter_px > 0.0 && 2 * a > options.max_diameter_px) {
      c.rejection = FailedCheck(at() + " is larger than max_diameter_px");
      c.verdict = CandidateVerdict::kTooLarge;
    } else {
      // The shape tests in the order of their verdicts, each measured only when the ones before
      // it pass: most candidates of a cluttered frame are not convex.
      const double convexity = Convexity(contour, shape);
      const bool convex = !(convexity < options.min_convexity);
      const double coarse_rms =
          convex ? CoarseResidual(contour, c.coarse,
                                  Eigen::Vector2d(region_in_work.x, region_in_work.y))
                 : std::numeric_limits<double>::quiet_NaN();
      const bool elliptical = convex && !(coarse_rms > options.max_coarse_residual_px);
      if (elliptical) MeasureRegions(work, c.coarse, &c.contrast_dn, &c.saturated_fraction);
      if (!convex) {
        c.rejection = FailedCheck(at() + " is not convex (area/hull " + Sig3(convexity) + " < " +
                                  Sig3(options.min_convexity) + ")");
        c.verdict = CandidateVerdict::kNotConvex;
      } else if (!elliptical) {
        c.rejection =
            FailedCheck(at() + " is not elliptical (contour residual " + Sig3(coarse_rms) +
                        " px > " + Sig3(options.max_coarse_residual_px) + " px)");
        c.verdict = CandidateVerdict::kNotElliptical;
      } else if (c.contrast_dn < options.min_contrast_dn) {
        c.rejection = FailedCheck(at() + " has too little contrast (" + Sig3(c.contrast_dn) +
                                  " DN < " + Sig3(options.min_contrast_dn) + " DN)");
        c.verdict = CandidateVerdict::kLowContrast;
      } else if (c.saturated_fraction > options.max_saturated_fraction) {
        c.rejection = FailedCheck(
            at() + " is saturated (" + Sig3(100.0 * c.saturated_fraction) + " % of its pixels at " +
            (options.polarity == TargetPolarity::kDark ? "0" : "255") + " DN)");
        c.verdict = CandidateVerdict::kSaturated;
      }
    }
    candidates.push_back(c);
    if (primary) num_primary = candidates.size();
  }
  // Stable: equal areas keep the contour order, so the order does not depend on the sort.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& x, const Candidate& y) { return x.area_px > y.area_px; });

  st.work = work;
  st.offset = offset;
  st.region_is_image = region_is_image;
  for (const Candidate& c : candidates) {
    TargetCandidate record;
    record.center_px = c.coarse.center + offset;
    record.major_px = 2.0 * c.coarse.semi_major;
    record.minor_px = 2.0 * c.coarse.semi_minor;
    record.angle_rad = c.coarse.angle_rad;
    record.contrast_dn = c.contrast_dn;
    record.saturated_fraction = c.saturated_fraction;
    record.verdict = c.verdict;
    record.reason = c.rejection.message();
    st.records.push_back(std::move(record));
  }
  st.candidates = std::move(candidates);
}

TargetCandidateSearch::~TargetCandidateSearch() = default;

const std::vector<TargetCandidate>& TargetCandidateSearch::candidates() const {
  return state_->records;
}

const Status& TargetCandidateSearch::status() const { return state_->status; }

TargetSearch TargetCandidateSearch::Refine(const std::vector<std::string>& screened) const {
  const State& st = *state_;
  TCPCAL_CHECK(screened.empty() || screened.size() == st.records.size());
  TargetSearch out;
  if (!st.status.ok()) {
    out.status = st.status;
    return out;
  }
  const TargetDetectorOptions& options = st.options;
  Status first_rejection;
  std::string first_screened;
  for (size_t k = 0; k < st.candidates.size(); ++k) {
    Candidate c = st.candidates[k];
    TargetCandidate record = st.records[k];
    if (c.rejection.ok() && !screened.empty() && !screened[k].empty()) {
      record.verdict = CandidateVerdict::kScreened;
      record.reason = screened[k];
      if (first_screened.empty()) first_screened = screened[k];
      out.candidates.push_back(std::move(record));
      continue;
    }
    if (c.rejection.ok()) {
      StatusOr<CircularTarget> t = RefineCandidate(st.work, st.offset, c, st.camera, options);
      if (t.ok()) {
        record.target = static_cast<int>(out.targets.size());
        out.targets.push_back(std::move(*t));
        out.candidates.push_back(std::move(record));
        continue;
      }
      c.rejection = t.status();
      c.verdict = t.status().code() == StatusCode::kOutOfRange ? CandidateVerdict::kTouchesBorder
                                                               : CandidateVerdict::kNoEdge;
      record.verdict = c.verdict;
      record.reason = c.rejection.message();
    }
    out.candidates.push_back(std::move(record));
    if (first_rejection.ok()) first_rejection = c.rejection;
  }
  if (!out.targets.empty()) return out;
  if (!first_screened.empty()) {
    // Every target-like candidate was screened out by the caller: its reason is the answer.
    out.status = NotFound("no target: " + first_screened);
    return out;
  }
  if (!first_rejection.ok()) {
    out.status =
        Status(first_rejection.code(),
               "no target accepted: " + first_rejection.message() +
                   (st.candidates.size() > 1 ? " (and " + std::to_string(st.candidates.size() - 1) +
                                                   " smaller candidates rejected)"
                                             : ""));
    return out;
  }
  out.status = NotFound(std::string("no target: no ") +
                        (options.polarity == TargetPolarity::kDark ? "dark" : "bright") +
                        " blob in the " + (st.region_is_image ? "image" : "ROI"));
  return out;
}

TargetSearch SearchCircularTargets(const cv::Mat& image, const Camera* camera,
                                   const TargetDetectorOptions& options) {
  return TargetCandidateSearch(image, camera, options).Refine();
}

StatusOr<std::vector<CircularTarget>> DetectCircularTargets(const cv::Mat& image,
                                                            const Camera* camera,
                                                            const TargetDetectorOptions& options) {
  TargetSearch search = SearchCircularTargets(image, camera, options);
  if (!search.status.ok()) return search.status;
  return std::move(search.targets);
}
StatusOr<CircularTarget> DetectCircularTarget(const cv::Mat& image, const Camera* camera,
                                              const TargetDetectorOptions& options) {
  StatusOr<std::vector<CircularTarget>> all = DetectCircularTargets(image, camera, options);
  if (!all.ok()) return all.status();
  std::vector<CircularTarget>& targets = *all;
  if (targets.size() == 1) return std::move(targets[0]);
  const bool has_expectation = options.expected_center_px || options.expected_diameter_px > 0.0;
  if (!has_expectation) {
    std::ostringstream os;
    os << targets.size() << " targets where one was expected:";
    for (const CircularTarget& t : targets) {
      os << " " << FormatPx(t.center_px) << " " << std::lround(2 * t.ellipse.semi_major) << " px;";
    }
    os << " give an ROI or an expected position/size";
    return FailedCheck(os.str());
  }
  // Distance to the expectation in units of the expected (else the found) size.
  auto score = [&](const CircularTarget& t) {
    const double d = 2.0 * t.ellipse.semi_major;
    const double scale = options.expected_diameter_px > 0.0 ? options.expected_diameter_px : d;
    double s = 0.0;
    if (options.expected_center_px) s += (t.center_px - *options.expected_center_px).norm() / scale;
    if (options.expected_diameter_px > 0.0) s += std::abs(d - options.expected_diameter_px) / scale;
    return s;
  };
  const auto best = std::min_element(
      targets.begin(), targets.end(),
      [&](const CircularTarget& x, const CircularTarget& y) { return score(x) < score(y); });
  return std::move(*best);
}

}  // namespace tcpcal
