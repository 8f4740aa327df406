#include "tcpcal/sim/renderer.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

// Uniform pieces ProjectCurve starts from before bisecting: enough that no feature of a smooth
// closed curve (a circle's image) hides between two samples.
constexpr int kInitialCurvePieces = 64;
// Bisection depth limit: 64 * 2^24 pieces resolve any curve shorter than 4e9 * kMaxChordPx.
constexpr int kMaxBisectionDepth = 24;
// A Gaussian kernel truncated at this many sigmas keeps all but 6e-5 of its weight.
constexpr double kBlurKernelSigmas = 4.0;

// Camera::Project, refusing points beyond the fold of the distortion polynomial (where the
// Jacobian of Distort changes sign and the forward model is no longer the physical image).
std::optional<Eigen::Vector2d> ProjectPhysical(const Camera& camera, const Eigen::Vector3d& p) {
  if (!(p.z() > 0.0)) return std::nullopt;
  const Eigen::Vector2d xn = p.head<2>() / p.z();
  Eigen::Matrix2d dxd_dxn;
  const Eigen::Vector2d xd = camera.Distort(xn, &dxd_dxn);
  if (!(dxd_dxn.determinant() > 0.0)) return std::nullopt;
  return Eigen::Vector2d(camera.fx * xd.x() + camera.cx, camera.fy * xd.y() + camera.cy);
}

// Appends the polyline of p(s) over (s0, s1] to `out`, bisecting until chords are short.
bool BisectCurve(const Camera& camera, const std::function<Eigen::Vector3d(double)>& p_at,
                 double s0, const Eigen::Vector2d& uv0, double s1, const Eigen::Vector2d& uv1,
                 int depth, std::vector<Eigen::Vector2d>* out) {
  if ((uv1 - uv0).norm() > kMaxChordPx && depth < kMaxBisectionDepth) {
    const double sm = 0.5 * (s0 + s1);
    const std::optional<Eigen::Vector2d> uvm = ProjectPhysical(camera, p_at(sm));
    if (!uvm.has_value()) return false;
    return BisectCurve(camera, p_at, s0, uv0, sm, *uvm, depth + 1, out) &&
           BisectCurve(camera, p_at, sm, *uvm, s1, uv1, depth + 1, out);
  }
  out->push_back(uv1);
  return true;
}

// Two unit vectors completing n (unit) to a right-handed orthonormal basis.
void PerpendicularBasis(const Eigen::Vector3d& n, Eigen::Vector3d* e1, Eigen::Vector3d* e2) {
  *e1 = n.unitOrthogonal();
  *e2 = n.cross(*e1);
}

// A circle in the camera frame: centre, unit normal, radius (mm).
struct Circle3 {
  Eigen::Vector3d center;
  Eigen::Vector3d normal;
  double radius_mm;
};

// The projected outline of a circle; nullopt when it is wholly behind the camera. CHECKs it does
// not straddle the camera plane. `what` names the object in the message.
std::optional<std::vector<Eigen::Vector2d>> ProjectCircle(const Camera& camera,
                                                          const Circle3& circle, const char* what) {
  Eigen::Vector3d e1, e2;
  PerpendicularBasis(circle.normal, &e1, &e2);
  const double z_spread = circle.radius_mm * std::hypot(e1.z(), e2.z());
  if (circle.center.z() + z_spread <= 0.0) return std::nullopt;
  TCPCAL_CHECK_MSG(circle.center.z() - z_spread > 0.0,
                   what << " straddles the camera plane (centre z " << circle.center.z()
                        << " mm, rim down to z " << circle.center.z() - z_spread
                        << " mm): keep targets in front of the camera");
  return ProjectCurve(camera, [&](double s) {
    const double angle = 2.0 * M_PI * s;
    return Eigen::Vector3d(circle.center +
                           circle.radius_mm * (std::cos(angle) * e1 + std::sin(angle) * e2));
  });
}

// Pixel rectangle (canvas coordinates, end exclusive) that contains every pixel whose centre is
// within kEdgeMarginPx of the polylines, clipped to the canvas.
cv::Rect EdgeBounds(const std::vector<std::vector<Eigen::Vector2d>>& edges_px, int pad,
                    const cv::Size& canvas) {
  double u_min = std::numeric_limits<double>::infinity(), v_min = u_min;
  double u_max = -u_min, v_max = -u_min;
  for (const auto& line : edges_px) {
    for (const Eigen::Vector2d& uv : line) {
      u_min = std::min(u_min, uv.x());
      u_max = std::max(u_max, uv.x());
      v_min = std::min(v_min, uv.y());
      v_max = std::max(v_max, uv.y());
    }
  }
  if (!(u_min <= u_max && v_min <= v_max)) return {};
  // Keep the doubles in range before converting: far off-canvas edges clip to nothing.
  const auto clamp_to = [](double x, int lo, int hi) {
    return static_cast<int>(std::clamp(x, static_cast<double>(lo), static_cast<double>(hi)));
  };
  const int x0 = clamp_to(std::floor(u_min - kEdgeMarginPx) + pad, 0, canvas.width);
  const int x1 = clamp_to(std::ceil(u_max + kEdgeMarginPx) + pad + 1, 0, canvas.width);
  const int y0 = clamp_to(std::floor(v_min - kEdgeMarginPx) + pad, 0, canvas.height);
  const int y1 = clamp_to(std::ceil(v_max + kEdgeMarginPx) + pad + 1, 0, canvas.height);
  if (x1 <= x0 || y1 <= y0) return {};
  return cv::Rect(x0, y0, x1 - x0, y1 - y0);
}

// Marks (value 2) every pixel of `mask` inside `roi` whose centre is within kEdgeMarginPx of a
// segment of the polylines.
void MarkEdgePixels(const std::vector<std::vector<Eigen::Vector2d>>& edges_px, int pad,
                    const cv::Rect& roi, cv::Mat* mask) {
  const double margin2 = kEdgeMarginPx * kEdgeMarginPx;
  for (const auto& line : edges_px) {
    for (size_t i = 0; i + 1 < line.size(); ++i) {
      // Canvas coordinates of the segment.
      const Eigen::Vector2d a = line[i] + Eigen::Vector2d(pad, pad);
      const Eigen::Vector2d b = line[i + 1] + Eigen::Vector2d(pad, pad);
      const Eigen::Vector2d ab = b - a;
      const double ab2 = ab.squaredNorm();
      const int x0 =
          std::max(roi.x, static_cast<int>(std::floor(std::min(a.x(), b.x()) - kEdgeMarginPx)));
      const int x1 = std::min(roi.x + roi.width - 1,
                              static_cast<int>(std::ceil(std::max(a.x(), b.x()) + kEdgeMarginPx)));
      const int y0 =
          std::max(roi.y, static_cast<int>(std::floor(std::min(a.y(), b.y()) - kEdgeMarginPx)));
      const int y1 = std::min(roi.y + roi.height - 1,
                              static_cast<int>(std::ceil(std::max(a.y(), b.y()) + kEdgeMarginPx)));
      for (int y = y0; y <= y1; ++y) {
        uint8_t* row = mask->ptr<uint8_t>(y);
        for (int x = x0; x <= x1; ++x) {
          const Eigen::Vector2d ap = Eigen::Vector2d(x, y) - a;
          const double t = ab2 > 0.0 ? std::clamp(ap.dot(ab) / ab2, 0.0, 1.0) : 0.0;
          if ((ap - t * ab).squaredNorm() <= margin2) row[x] = 2;
        }
      }
    }
  }
}

struct PrimitiveOnCanvas {
  const ScenePrimitive* primitive;
  cv::Rect roi;  // canvas pixels it may cover
};

// Rectangles grown by `grow` (clipped to the canvas), merged until no two overlap.
std::vector<cv::Rect> MergedGrownRects(const std::vector<cv::Rect>& rois, int grow,
                                       const cv::Size& canvas) {
  const cv::Rect canvas_rect(0, 0, canvas.width, canvas.height);
  std::vector<cv::Rect> rects;
  for (const cv::Rect& roi : rois) {
    rects.push_back(
        cv::Rect(roi.x - grow, roi.y - grow, roi.width + 2 * grow, roi.height + 2 * grow) &
        canvas_rect);
  }
  bool merged = true;
  while (merged) {
    merged = false;
    for (size_t i = 0; i < rects.size() && !merged; ++i) {
      for (size_t j = i + 1; j < rects.size() && !merged; ++j) {
        if ((rects[i] & rects[j]).area() > 0) {
          rects[i] = rects[i] | rects[j];
          rects.erase(rects.begin() + static_cast<std::ptrdiff_t>(j));
          merged = true;
        }
      }
    }
  }
  return rects;
}

// A uniform double in [0, 1) from the top 53 bits of one draw. (libstdc++'s
// generate_canonical, behind std::uniform_real_distribution and std::normal_distribution,
// evaluates long-double logarithms on every call, which tripled the cost of the noise.)
double Uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Standard normal deviates by Marsaglia's polar method, the second of each pair kept for the
// next call (as std::normal_distribution does), on Uniform01.
class StandardNormal {
 public:
  double operator()(std::mt19937_64& rng) {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double x, y, r2;
    do {
      x = 2.0 * Uniform01(rng) - 1.0;
      y = 2.0 * Uniform01(rng) - 1.0;
      r2 = x * x + y * y;
    } while (r2 >= 1.0 || r2 == 0.0);
    const double scale = std::sqrt(-2.0 * std::log(r2) / r2);
    spare_ = y * scale;
    has_spare_ = true;
    return x * scale;
  }

 private:
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// An exact Poisson sampler for one mean by inversion of its tabulated CDF: one uniform and a
// guide-table lookup per draw (a bucket of the uniform gives the first candidate, a short linear
// search finishes). The table spans the mean +- 12 sigma (the mass beyond is < 1e-30), so the
// draws follow the Poisson law to double precision; it only makes the uniform background's
// 1.3 million draws cheap.
class PoissonTable {
 public:
  explicit PoissonTable(double mean) {
    const double spread = 12.0 * std::sqrt(mean) + 10.0;
    first_ = static_cast<long>(std::max(0.0, std::floor(mean - spread)));
    const long last = static_cast<long>(std::ceil(mean + spread));
    double total = 0.0;
    for (long k = first_; k <= last; ++k) {
      total += std::exp(static_cast<double>(k) * std::log(mean) - mean -
                        std::lgamma(static_cast<double>(k) + 1.0));
      cdf_.push_back(total);
    }
    for (double& c : cdf_) c /= total;
    cdf_.back() = 1.0;  // the search below needs a sentinel above every uniform in [0, 1)
    guide_.resize(kGuideBuckets);
    size_t i = 0;
    for (int b = 0; b < kGuideBuckets; ++b) {
      while (cdf_[i] <= static_cast<double>(b) / kGuideBuckets) ++i;
      guide_[b] = i;
    }
  }
  // The smallest k with CDF(k) > u, u uniform in [0, 1).
  long Draw(std::mt19937_64& rng) {
    const double u = Uniform01(rng);
    size_t i = guide_[std::min(static_cast<int>(u * kGuideBuckets), kGuideBuckets - 1)];
    while (cdf_[i] <= u) ++i;
    return first_ + static_cast<long>(i);
  }

 private:
  static constexpr int kGuideBuckets = 4096;
  long first_ = 0;
  std::vector<double> cdf_;
  std::vector<size_t> guide_;  // guide_[b] = first i with cdf_[i] > b / kGuideBuckets
};

}  // namespace

void RenderOptions::Check() const {
  TCPCAL_CHECK_MSG(std::isfinite(background_dn) && background_dn >= 0.0 && background_dn <= 255.0,
                   "background_dn=" << background_dn);
  TCPCAL_CHECK_MSG(std::isfinite(foreground_dn) && foreground_dn >= 0.0 && foreground_dn <= 255.0,
                   "foreground_dn=" << foreground_dn);
  TCPCAL_CHECK_MSG(supersample >= 8 && supersample <= 256, "supersample=" << supersample);
  TCPCAL_CHECK_MSG(std::isfinite(blur_sigma_px) && blur_sigma_px >= 0.0 && blur_sigma_px <= 100.0,
                   "blur_sigma_px=" << blur_sigma_px);
  TCPCAL_CHECK_MSG(std::isfinite(read_noise_dn) && read_noise_dn >= 0.0,
                   "read_noise_dn=" << read_noise_dn);
  TCPCAL_CHECK_MSG(std::isfinite(electrons_per_dn) && electrons_per_dn > 0.0,
                   "electrons_per_dn=" << electrons_per_dn);
}

std::optional<std::vector<Eigen::Vector2d>> ProjectCurve(
    const Camera& camera, const std::function<Eigen::Vector3d(double s)>& p_in_camera_at) {
  std::vector<Eigen::Vector2d> polyline;
  std::optional<Eigen::Vector2d> uv_prev = ProjectPhysical(camera, p_in_camera_at(0.0));
  if (!uv_prev.has_value()) return std::nullopt;
  polyline.push_back(*uv_prev);
  for (int i = 1; i <= kInitialCurvePieces; ++i) {
    const double s0 = static_cast<double>(i - 1) / kInitialCurvePieces;
    const double s1 = static_cast<double>(i) / kInitialCurvePieces;
    const std::optional<Eigen::Vector2d> uv = ProjectPhysical(camera, p_in_camera_at(s1));
    if (!uv.has_value()) return std::nullopt;
    if (!BisectCurve(camera, p_in_camera_at, s0, *uv_prev, s1, *uv, 0, &polyline)) {
      return std::nullopt;
    }
    uv_prev = uv;
  }
  return polyline;
}

std::optional<ScenePrimitive> MakeMarkerPrimitive(const Camera& camera, const TargetInCamera& view,
                                                  const RenderOptions& options) {
  view.target.Check();
  const Eigen::Vector3d center = view.camera_from_tool * view.target.p_in_tool;
  const double radius_mm = 0.5 * view.target.diameter_mm;
  const double fg = options.foreground_dn;
  ScenePrimitive primitive;

  if (view.target.type == TargetType::kDisk) {
    const Eigen::Vector3d normal =
        (view.camera_from_tool.rotation * view.target.normal_in_tool).normalized();
    // The front side faces the camera centre (the origin) when normal . (0 - center) > 0.
    if (!(normal.dot(-center) > 0.0)) return std::nullopt;
    std::optional<std::vector<Eigen::Vector2d>> rim =
        ProjectCircle(camera, {center, normal, radius_mm}, "a disk marker");
    if (!rim.has_value()) return std::nullopt;
    primitive.edges_px.push_back(std::move(*rim));
    const double radius2 = radius_mm * radius_mm;
    primitive.intersect = [center, normal, radius2,
                           fg](const Eigen::Vector3d& ray) -> std::optional<RayHit> {
      const double denom = normal.dot(ray);
      if (!(denom < 0.0)) return std::nullopt;  // parallel to the plane or hitting the back
      const double depth = normal.dot(center) / denom;
      if (!(depth > 0.0)) return std::nullopt;
      if ((depth * ray - center).squaredNorm() > radius2) return std::nullopt;
      return RayHit{depth, fg};
    };
    return primitive;
  }

  // Sphere. Its silhouette is where the tangent cone from the camera centre touches it: a circle
  // about the axis through the centre, at distance (d^2 - R^2) / d from the camera, of radius
  // R sqrt(d^2 - R^2) / d.
  const double d = center.norm();
  TCPCAL_CHECK_MSG(d > radius_mm, "the camera centre is inside a sphere marker (distance "
                                      << d << " mm, radius " << radius_mm << " mm)");
  if (center.z() + radius_mm <= 0.0) return std::nullopt;
  const Eigen::Vector3d axis = center / d;
  const double tangent_depth = (d * d - radius_mm * radius_mm) / d;
  const Circle3 silhouette{tangent_depth * axis, axis,
                           radius_mm * std::sqrt(d * d - radius_mm * radius_mm) / d};
  std::optional<std::vector<Eigen::Vector2d>> outline =
      ProjectCircle(camera, silhouette, "the silhouette of a sphere marker");
  if (!outline.has_value()) return std::nullopt;
  primitive.edges_px.push_back(std::move(*outline));
  const double c2_minus_r2 = d * d - radius_mm * radius_mm;
  primitive.intersect = [center, c2_minus_r2,
                         fg](const Eigen::Vector3d& ray) -> std::optional<RayHit> {
    // |t ray - c|^2 = R^2  <=>  t^2 - 2 t (ray . c) + |c|^2 - R^2 = 0 (ray unit).
    const double b = ray.dot(center);
    const double discriminant = b * b - c2_minus_r2;
    if (discriminant < 0.0) return std::nullopt;
    const double depth = b - std::sqrt(discriminant);  // the near side
    if (!(depth > 0.0)) return std::nullopt;
    return RayHit{depth, fg};
  };
  return primitive;
}

std::vector<cv::Rect> RasterizePrimitives(const Camera& camera,
                                          const std::vector<ScenePrimitive>& primitives,
                                          int supersample, int pad, double miss_dn, cv::Mat* canvas,
                                          cv::Mat* coverage) {
  TCPCAL_CHECK_MSG(camera.HasImageSize(), "rendering needs the camera's image size");
  TCPCAL_CHECK(supersample >= 1 && pad >= 0);
  const cv::Size canvas_size(camera.width + 2 * pad, camera.height + 2 * pad);
  TCPCAL_CHECK(canvas->type() == CV_64FC1 && canvas->size() == canvas_size);
  TCPCAL_CHECK(coverage == nullptr ||
               (coverage->type() == CV_64FC1 && coverage->size() == canvas_size));

  // 0: background only; 1: a primitive's box, uniform pixel; 2: edge pixel.
  cv::Mat mask = cv::Mat::zeros(canvas_size, CV_8UC1);
  std::vector<PrimitiveOnCanvas> items;
  for (const ScenePrimitive& primitive : primitives) {
    TCPCAL_CHECK(static_cast<bool>(primitive.intersect));
    const cv::Rect roi = EdgeBounds(primitive.edges_px, pad, canvas_size);
    if (roi.area() == 0) continue;
    items.push_back({&primitive, roi});
    cv::Mat box = mask(roi);
    box.setTo(1, box == 0);
    MarkEdgePixels(primitive.edges_px, pad, roi, &mask);
  }

  // The DN seen through one point of the canvas (pixel coordinates + pad); `hits` counts the
  // rays that met a primitive.
  std::vector<const ScenePrimitive*> candidates;
  int hits = 0;
  const auto shade = [&](double u_canvas, double v_canvas) {
    const Eigen::Vector2d uv(u_canvas - pad, v_canvas - pad);
    const StatusOr<Eigen::Vector3d> ray = camera.RayFromPixel(uv);
    TCPCAL_CHECK_MSG(ray.ok(), "cannot render through this lens: " << ray.status().ToString());
    double depth = std::numeric_limits<double>::infinity();
    double dn = miss_dn;
    for (const ScenePrimitive* primitive : candidates) {
      const std::optional<RayHit> hit = primitive->intersect(*ray);
      if (hit.has_value() && hit->depth_mm < depth) {
        depth = hit->depth_mm;
        dn = hit->dn;
      }
    }
    if (depth < std::numeric_limits<double>::infinity()) ++hits;
    return dn;
  };

  const int n = supersample;
  cv::Rect all;
  for (const PrimitiveOnCanvas& item : items) all = all.area() == 0 ? item.roi : (all | item.roi);
  for (int y = all.y; y < all.y + all.height; ++y) {
    const uint8_t* mask_row = mask.ptr<uint8_t>(y);
    double* row = canvas->ptr<double>(y);
    double* coverage_row = coverage != nullptr ? coverage->ptr<double>(y) : nullptr;
    for (int x = all.x; x < all.x + all.width; ++x) {
      if (mask_row[x] == 0) continue;
      candidates.clear();
      for (const PrimitiveOnCanvas& item : items) {
        if (item.roi.contains(cv::Point(x, y))) candidates.push_back(item.primitive);
      }
      hits = 0;
      if (mask_row[x] == 1) {
        row[x] = shade(x, y);
        if (coverage_row != nullptr) coverage_row[x] = hits;
        continue;
      }
      // Sub-samples at the centres of an n x n grid over the pixel's square.
      double sum = 0.0;
      for (int j = 0; j < n; ++j) {
        const double dv = (j + 0.5) / n - 0.5;
        for (int i = 0; i < n; ++i) sum += shade(x + (i + 0.5) / n - 0.5, y + dv);
      }
      row[x] = sum / (n * n);
      if (coverage_row != nullptr) coverage_row[x] = static_cast<double>(hits) / (n * n);
    }
  }
  std::vector<cv::Rect> rois;
  for (const PrimitiveOnCanvas& item : items) rois.push_back(item.roi);
  return rois;
}

cv::Mat QuantizeWithNoise(const Camera& camera, const cv::Mat& canvas, int pad,
                          const RenderOptions& options, std::mt19937_64& rng) {
  TCPCAL_CHECK(canvas.type() == CV_64FC1 &&
               canvas.size() == cv::Size(camera.width + 2 * pad, camera.height + 2 * pad));
  // Noise everywhere, drawn row by row in a fixed order, then quantisation.
  cv::Mat image(camera.height, camera.width, CV_8UC1);
  StandardNormal normal;
  std::poisson_distribution<long> poisson;
  double poisson_for_dn = std::numeric_limits<double>::quiet_NaN();
  std::optional<PoissonTable> background_poisson;
  if (options.shot_noise && options.background_dn > 0.0) {
    background_poisson.emplace(options.background_dn * options.electrons_per_dn);
  }
  for (int v = 0; v < camera.height; ++v) {
    const double* in = canvas.ptr<double>(v + pad) + pad;
    uint8_t* out = image.ptr<uint8_t>(v);
    for (int u = 0; u < camera.width; ++u) {
      double dn = in[u];
      if (options.shot_noise && dn > 0.0) {
        long electrons = 0;
        if (dn == options.background_dn) {
          electrons = background_poisson->Draw(rng);
        } else {
          // Rebuild the distribution only when the mean changes (runs of equal values inside
          // a target); every pixel still gets its own draw.
          if (dn != poisson_for_dn) {
            poisson.param(
                std::poisson_distribution<long>::param_type(dn * options.electrons_per_dn));
            poisson_for_dn = dn;
          }
          electrons = poisson(rng);
        }
        dn = static_cast<double>(electrons) / options.electrons_per_dn;
      }
      if (options.read_noise_dn > 0.0) dn += options.read_noise_dn * normal(rng);
      // Ties to even: with shot noise alone the values lie on a lattice of 1 / electrons_per_dn
      // that can hit x.5 exactly, and rounding those up would bias the mean.
      out[u] = static_cast<uint8_t>(std::clamp(std::nearbyint(dn), 0.0, 255.0));
    }
  }
  return image;
}

cv::Mat RenderScene(const Camera& camera, const std::vector<ScenePrimitive>& primitives,
                    const RenderOptions& options, std::mt19937_64& rng) {
  options.Check();
  TCPCAL_CHECK_MSG(camera.HasImageSize(), "rendering needs the camera's image size");
  const int kernel_radius =
      options.blur_sigma_px > 0.0
          ? static_cast<int>(std::ceil(kBlurKernelSigmas * options.blur_sigma_px))
          : 0;
  // The canvas is the image with a border of the kernel radius (plus one pixel) so that the
  // blur sees the scene, not a guess, beyond the image edge.
  const int pad = kernel_radius > 0 ? kernel_radius + 1 : 0;
  const cv::Size canvas_size(camera.width + 2 * pad, camera.height + 2 * pad);
  cv::Mat canvas(canvas_size, CV_64FC1, cv::Scalar(options.background_dn));
  const std::vector<cv::Rect> rois = RasterizePrimitives(
      camera, primitives, options.supersample, pad, options.background_dn, &canvas, nullptr);

  if (kernel_radius > 0) {
    // Outside the grown boxes the canvas is uniform background, which a normalised blur keeps.
    // Each box is blurred in isolation with its (background) border replicated, which is exact
    // because the content lies at least a kernel radius inside it.
    const cv::Size ksize(2 * kernel_radius + 1, 2 * kernel_radius + 1);
    for (const cv::Rect& rect : MergedGrownRects(rois, kernel_radius + 1, canvas_size)) {
      cv::Mat blurred;
      cv::GaussianBlur(canvas(rect), blurred, ksize, options.blur_sigma_px, options.blur_sigma_px,
                       cv::BORDER_REPLICATE | cv::BORDER_ISOLATED);
      blurred.copyTo(canvas(rect));
    }
  }
  return QuantizeWithNoise(camera, canvas, pad, options, rng);
}

cv::Mat RenderMarkers(const Camera& camera, const std::vector<TargetInCamera>& views,
                      const RenderOptions& options, std::mt19937_64& rng) {
  options.Check();
  std::vector<ScenePrimitive> primitives;
  for (const TargetInCamera& view : views) {
    std::optional<ScenePrimitive> primitive = MakeMarkerPrimitive(camera, view, options);
    if (primitive.has_value()) primitives.push_back(std::move(*primitive));
  }
  return RenderScene(camera, primitives, options, rng);
}

}  // namespace tcpcal
