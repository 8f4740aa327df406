#include "tcpcal/sim/cluttered_scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

// Border, px, around the image on every canvas: the widest per-pose layer blur is this / 4 - 0.5
// px (the flange's defocus at the default lens is about 4 px).
constexpr int kCanvasPad = 40;
// Texture coordinates of the background are exact at nodes this far apart (px), bilinear between.
constexpr int kMapStepPx = 8;
// Consecutive defocus levels of the background differ by this factor.
constexpr double kDefocusLevelRatio = 1.1;
// Below this sigma (px) the background is not blurred at all.
constexpr double kMinBlurSigmaPx = 0.3;
// Rays per side of the grid over the target disk that measures the cable's occlusion.
constexpr int kOcclusionGrid = 48;
// The scene's layers: the plate sits behind the printed disk, screw heads stand in front of it.
constexpr double kPlateBehindDiskMm = 0.1;
constexpr double kScrewHeadHeightMm = 0.8;
constexpr double kSocketFraction = 0.4;  // hex socket across / head across
constexpr double kSocketDn = 30.0;
constexpr double kToolBodyBehindMm = 25.0;
constexpr double kCableInFrontMm = 2.0;
constexpr double kCableLengthMm = 120.0;
constexpr double kFlangeBoltCircleMm = 63.0;  // ISO 9409-1-63
constexpr double kFlangeBoltDiameterMm = 8.0;
constexpr double kFlangeBoltHeightMm = 1.0;

// A uniform double in [a, b) from the top 53 bits of one draw (the same on every platform).
double Uniform(std::mt19937_64& rng, double a, double b) {
  return a + (b - a) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

std::mt19937_64 Stream(std::uint64_t seed, std::uint32_t k) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32), k};
  return std::mt19937_64(seq);
}

// A flat disk facing along `normal` as a primitive: the renderer's own disk marker at level dn.
std::optional<ScenePrimitive> DiskPrimitive(const Camera& camera, const Rigid3& camera_from_frame,
                                            const Eigen::Vector3d& center,
                                            const Eigen::Vector3d& normal, double diameter_mm,
                                            double dn, const RenderOptions& render) {
  TargetInCamera view;
  view.target.type = TargetType::kDisk;
  view.target.diameter_mm = diameter_mm;
  view.target.p_in_tool = center;
  view.target.normal_in_tool = normal;
  view.camera_from_tool = camera_from_frame;
  RenderOptions level = render;
  level.foreground_dn = dn;
  return MakeMarkerPrimitive(camera, view, level);
}

// A region of the plane through `origin` (camera frame) with unit axes ex, ey and normal
// ex x ey (towards the camera), as `inside(x, y)` in plane coordinates (mm), bounded by the
// closed curve `outline(s)` (plane coordinates, s in [0, 1], pieces split at `breaks` so that
// each is smooth). nullopt when the plane faces away or the outline does not project.
std::optional<ScenePrimitive> PlanarPrimitive(
    const Camera& camera, const Eigen::Vector3d& origin, const Eigen::Vector3d& ex,
    const Eigen::Vector3d& ey, const std::vector<std::function<Eigen::Vector2d(double)>>& pieces,
    std::function<bool(double, double)> inside, double dn) {
  const Eigen::Vector3d normal = ex.cross(ey);
  if (!(normal.dot(-origin) > 0.0)) return std::nullopt;
  ScenePrimitive primitive;
  std::vector<Eigen::Vector2d> outline;
  for (const auto& piece : pieces) {
    std::optional<std::vector<Eigen::Vector2d>> projected = ProjectCurve(camera, [&](double s) {
      const Eigen::Vector2d xy = piece(s);
      return Eigen::Vector3d(origin + xy.x() * ex + xy.y() * ey);
    });
    if (!projected.has_value()) return std::nullopt;
    outline.insert(outline.end(), projected->begin(), projected->end());
  }
  outline.push_back(outline.front());
  primitive.edges_px.push_back(std::move(outline));
  primitive.intersect = [origin, ex, ey, normal, inside = std::move(inside),
                         dn](const Eigen::Vector3d& ray) -> std::optional<RayHit> {
    const double denom = normal.dot(ray);
    if (!(denom < 0.0)) return std::nullopt;
    const double depth = normal.dot(origin) / denom;
    if (!(depth > 0.0)) return std::nullopt;
    const Eigen::Vector3d local = depth * ray - origin;
    if (!inside(ex.dot(local), ey.dot(local))) return std::nullopt;
    return RayHit{depth, dn};
  };
  return primitive;
}

std::function<Eigen::Vector2d(double)> Segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return [a, b](double s) { return Eigen::Vector2d(a + s * (b - a)); };
}

std::function<Eigen::Vector2d(double)> Arc(const Eigen::Vector2d& center, double radius,
                                           double from_rad, double to_rad) {
  return [center, radius, from_rad, to_rad](double s) {
    const double a = from_rad + s * (to_rad - from_rad);
    return Eigen::Vector2d(center + radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
  };
}

// Lays `primitives` over `image` (a canvas): rasterised with coverage, value and coverage blurred
// by sigma_px, then out = value + (1 - coverage) * image.
void Composite(const Camera& camera, const std::vector<ScenePrimitive>& primitives, double sigma_px,
               int supersample, int pad, cv::Mat* image) {
  if (primitives.empty()) return;
  cv::Mat value = cv::Mat::zeros(image->size(), CV_64FC1);
  cv::Mat coverage = cv::Mat::zeros(image->size(), CV_64FC1);
  const std::vector<cv::Rect> rois =
      RasterizePrimitives(camera, primitives, supersample, pad, 0.0, &value, &coverage);
  if (rois.empty()) return;
  cv::Rect all = rois.front();
  for (const cv::Rect& roi : rois) all |= roi;
  if (sigma_px >= kMinBlurSigmaPx) {
    const int radius = static_cast<int>(std::ceil(4.0 * sigma_px));
    all = cv::Rect(all.x - radius - 1, all.y - radius - 1, all.width + 2 * radius + 2,
                   all.height + 2 * radius + 2) &
          cv::Rect(0, 0, image->cols, image->rows);
    const cv::Size ksize(2 * radius + 1, 2 * radius + 1);
    // Zero outside the rasterised boxes, so an isolated blur with a replicated (zero) border is
    // exact up to the canvas edge, which lies kCanvasPad beyond the image.
    for (cv::Mat* m : {&value, &coverage}) {
      cv::Mat blurred;
      cv::GaussianBlur((*m)(all), blurred, ksize, sigma_px, sigma_px,
                       cv::BORDER_REPLICATE | cv::BORDER_ISOLATED);
      blurred.copyTo((*m)(all));
    }
  }
  cv::Mat under = (*image)(all);
  cv::Mat out = value(all) + under - coverage(all).mul(under);
  out.copyTo(under);
}

// Bilinear interpolation of a node grid (nodes every kMapStepPx) at canvas pixel (x, y).
double Bilinear(const cv::Mat& nodes, int x, int y) {
  const int i = x / kMapStepPx, j = y / kMapStepPx;
  const double fx = static_cast<double>(x % kMapStepPx) / kMapStepPx;
  const double fy = static_cast<double>(y % kMapStepPx) / kMapStepPx;
  const double a = nodes.at<double>(j, i), b = nodes.at<double>(j, i + 1);
  const double c = nodes.at<double>(j + 1, i), d = nodes.at<double>(j + 1, i + 1);
  return (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
}

// The procedural background (scene.h) on a texture of texel_mm per texel, CV_32FC1.
cv::Mat ProceduralBackground(const cv::Size& size, double texel_mm, const SceneOptions& options,
                             std::mt19937_64& rng) {
  const double mean = options.background_mean_dn, swing = options.background_contrast_dn;
  cv::Mat texture(size, CV_32FC1, cv::Scalar(mean));
  // Smooth blobs at three scales: random levels on a coarse grid, upsampled bicubically.
  for (const auto& [cell_mm, amplitude] : {std::pair{160.0, 0.8}, {45.0, 0.45}, {12.0, 0.2}}) {
    const int nx = std::max(2, static_cast<int>(size.width * texel_mm / cell_mm) + 2);
    const int ny = std::max(2, static_cast<int>(size.height * texel_mm / cell_mm) + 2);
    cv::Mat coarse(ny, nx, CV_32FC1);
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        coarse.at<float>(j, i) = static_cast<float>(Uniform(rng, -1.0, 1.0) * amplitude * swing);
      }
    }
    cv::Mat fine;
    cv::resize(coarse, fine, size, 0, 0, cv::INTER_CUBIC);
    texture += fine;
  }
  const auto px = [&](double mm) { return static_cast<int>(std::lround(mm / texel_mm)); };
  const auto point = [&] {
    return cv::Point(static_cast<int>(Uniform(rng, 0, size.width)),
                     static_cast<int>(Uniform(rng, 0, size.height)));
  };
  const auto level = [&] {
    return cv::Scalar(std::clamp(mean + Uniform(rng, -2, 2) * swing, 0.0, 255.0));
  };
  // Fixtures and parts: rotated rectangles 20-200 mm with their own level.
  for (int k = 0; k < 10; ++k) {
    const cv::RotatedRect box(point(),
                              cv::Size2f(px(Uniform(rng, 20, 200)), px(Uniform(rng, 20, 120))),
                              static_cast<float>(Uniform(rng, 0, 180)));
    cv::Point2f corners[4];
    box.points(corners);
    std::vector<cv::Point> polygon(corners, corners + 4);
    cv::fillConvexPoly(texture, polygon, level());
  }
  // Cables and edges: lines 2-10 mm thick.
  for (int k = 0; k < 12; ++k) {
    cv::line(texture, point(), point(), level(), std::max(1, px(Uniform(rng, 2, 10))));
  }
  // Round parts and holes: disks 5-30 mm in radius, some with a ring.
  for (int k = 0; k < 8; ++k) {
    const cv::Point c = point();
    const int r = std::max(1, px(Uniform(rng, 5, 30)));
    cv::circle(texture, c, r, level(), cv::FILLED);
    if (Uniform(rng, 0, 1) < 0.5) cv::circle(texture, c, r, level(), std::max(1, r / 5));
  }
  // Grain: per-texel noise smoothed over a texel.
  cv::Mat grain(size, CV_32FC1);
  for (int j = 0; j < size.height; ++j) {
    float* row = grain.ptr<float>(j);
    for (int i = 0; i < size.width; ++i)
      row[i] = static_cast<float>(Uniform(rng, -1, 1) * 0.15 * swing);
  }
  cv::GaussianBlur(grain, grain, cv::Size(5, 5), 1.0);
  texture += grain;
  cv::GaussianBlur(texture, texture, cv::Size(3, 3), 0.7);  // anti-aliasing of the drawing
  cv::max(texture, 0.0, texture);
  cv::min(texture, 255.0, texture);
  return texture;
}

// A user picture scaled (aspect kept) and centre-cropped to cover `size`, CV_32FC1.
cv::Mat PictureBackground(const cv::Mat& picture, const cv::Size& size) {
  const double scale = std::max(static_cast<double>(size.width) / picture.cols,
                                static_cast<double>(size.height) / picture.rows);
  cv::Mat scaled;
  const cv::Size scaled_size(
      std::max(size.width, static_cast<int>(std::ceil(picture.cols * scale))),
      std::max(size.height, static_cast<int>(std::ceil(picture.rows * scale))));
  cv::resize(picture, scaled, scaled_size, 0, 0, cv::INTER_AREA);
  cv::Mat texture;
  scaled(cv::Rect((scaled_size.width - size.width) / 2, (scaled_size.height - size.height) / 2,
                  size.width, size.height))
      .convertTo(texture, CV_32FC1);
  return texture;
}

}  // namespace

const char* SceneItemKindName(SceneItemKind kind) {
  switch (kind) {
    case SceneItemKind::kScrew:
      return "screw";
    case SceneItemKind::kToolFeature:
      return "tool_feature";
    case SceneItemKind::kFlangeBolt:
      return "flange_bolt";
    case SceneItemKind::kBackgroundFeature:
      return "background_feature";
    case SceneItemKind::kGlint:
      return "glint";
    case SceneItemKind::kRimGlint:
      return "rim_glint";
  }
  return "?";
}

bool IsDistractor(SceneItemKind kind) {
  return kind == SceneItemKind::kScrew || kind == SceneItemKind::kToolFeature ||
         kind == SceneItemKind::kFlangeBolt || kind == SceneItemKind::kBackgroundFeature;
}

double ClutteredScene::DefocusSigmaPx(int camera, double depth_mm) const {
  const CameraState& state = cameras_.at(camera);
  const double f = options_.focal_length_mm;
  const double zf = state.focus_depth_mm;
  // Thin lens (scene.h): c = (f / N) f |z - zf| / (z (zf - f)) on the sensor, fx / f px per mm.
  const double coc_px =
      state.camera.fx * (f / options_.f_number) * std::abs(depth_mm - zf) / (depth_mm * (zf - f));
  return 0.25 * coc_px;
}

ClutteredScene::ClutteredScene(const Cell& cell, const SceneOptions& options,
                               const RenderOptions& render, std::uint64_t seed)
    : options_(options),
      render_(render),
      markers_(cell.markers),
      pad_(kCanvasPad),
      pose_rng_(Stream(seed, 3)) {
  options.Check();
  render.Check();
  TCPCAL_CHECK(!markers_.empty());
  TCPCAL_CHECK_MSG(options.plate_side_mm == 0.0 || markers_.front().type == TargetType::kDisk,
                   "a plate needs a disk as the first target");
  std::mt19937_64 layout_rng = Stream(seed, 2);

  // The tool's round features, the body and the flange, in the tool frame.
  for (int k = 0; k < options.tool_features; ++k) {
    const double rho = Uniform(layout_rng, 14.0, 30.0);
    const double angle = Uniform(layout_rng, 0.0, 2.0 * M_PI);
    const double z = -Uniform(layout_rng, 5.0, 25.0);
    const double diameter = Uniform(layout_rng, 2.0, 10.0);
    const double dn = Uniform(layout_rng, 45.0, 245.0);
    tool_features_.push_back({Eigen::Vector3d(rho * std::cos(angle), rho * std::sin(angle), z),
                              Eigen::Vector3d::UnitZ(), diameter, dn});
  }
  const Rigid3 tool_from_flange = cell.gt_flange_from_tool.Inverse();
  const Eigen::Vector3d flange_normal = tool_from_flange.rotation * Eigen::Vector3d::UnitZ();
  if (options.flange_diameter_mm > 0.0) {
    flange_disks_.push_back({tool_from_flange.translation, flange_normal,
                             options.flange_diameter_mm, options.flange_dn});
  }
  const double bolt_phase = Uniform(layout_rng, 0.0, 2.0 * M_PI);
  for (int k = 0; k < options.flange_bolts; ++k) {
    const double a = bolt_phase + 2.0 * M_PI * k / options.flange_bolts;
    const Eigen::Vector3d p_in_flange(0.5 * kFlangeBoltCircleMm * std::cos(a),
                                      0.5 * kFlangeBoltCircleMm * std::sin(a), kFlangeBoltHeightMm);
    flange_disks_.push_back({tool_from_flange * p_in_flange, flange_normal, kFlangeBoltDiameterMm,
                             Uniform(layout_rng, 160.0, 220.0)});
  }

  // The cell's fixtures, in the sensor frame, facing the rig.
  const Eigen::Vector3d tcp_in_sensor = cell.TcpInSensor(cell.start_base_from_flange);
  const Eigen::Vector3d z_right_in_sensor =
      cell.rig.right_from_left.rotation.inverse() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d view_in_sensor =
      (Eigen::Vector3d::UnitZ() + z_right_in_sensor).normalized();
  start_tcp_in_sensor_ = tcp_in_sensor;
  view_in_sensor_ = view_in_sensor;
  for (int k = 0; k < options.background_features; ++k) {
    const Eigen::Vector2d uv(Uniform(layout_rng, 0.0, cell.rig.left.width),
                             Uniform(layout_rng, 0.0, cell.rig.left.height));
    const double behind_mm = Uniform(layout_rng, 60.0, 300.0);
    const double diameter = Uniform(layout_rng, 10.0, 40.0);
    const double dn = Uniform(layout_rng, 40.0, 220.0);
    const StatusOr<Eigen::Vector3d> ray = cell.rig.left.RayFromPixel(uv);
    TCPCAL_CHECK(ray.ok());
    const double t = (view_in_sensor.dot(tcp_in_sensor) + behind_mm) / view_in_sensor.dot(*ray);
    background_disks_.push_back({t * *ray, -view_in_sensor, diameter, dn});
  }

  cameras_[0].camera = cell.rig.left;
  cameras_[0].camera_from_sensor = Rigid3();
  cameras_[1].camera = cell.rig.right;
  cameras_[1].camera_from_sensor = cell.rig.right_from_left;
  for (CameraState& state : cameras_) {
    TCPCAL_CHECK_MSG(state.camera.HasImageSize(), "rendering needs the camera's image size");
    state.focus_depth_mm = (state.camera_from_sensor * tcp_in_sensor).z();
    TCPCAL_CHECK_MSG(
        state.focus_depth_mm > 2.0 * options.focal_length_mm,
        "focus depth " << state.focus_depth_mm << " mm is within twice the focal length");
  }
  ComputeBackgrounds(layout_rng);
  // Fixtures, far to near in each camera, and their items.
  for (int c = 0; c < 2; ++c) {
    CameraState& state = cameras_[c];
    std::vector<const Disk*> order;
    for (const Disk& disk : background_disks_) order.push_back(&disk);
    std::stable_sort(order.begin(), order.end(), [&](const Disk* a, const Disk* b) {
      return (state.camera_from_sensor * a->center).z() >
             (state.camera_from_sensor * b->center).z();
    });
    for (const Disk* disk : order) {
      const Eigen::Vector3d center = state.camera_from_sensor * disk->center;
      std::optional<ScenePrimitive> primitive =
          DiskPrimitive(state.camera, state.camera_from_sensor, disk->center, disk->normal,
                        disk->diameter_mm, disk->dn, render_);
      if (primitive.has_value()) {
        const double sigma = std::min(
            std::hypot(render_.blur_sigma_px, DefocusSigmaPx(c, center.z())), (pad_ - 2) / 4.0);
        Composite(state.camera, {std::move(*primitive)}, sigma, render_.supersample, pad_,
                  &state.background);
      }
    }
    for (const Disk& disk : background_disks_) {
      const Eigen::Vector3d center = state.camera_from_sensor * disk.center;
      SceneItem item;
      item.kind = SceneItemKind::kBackgroundFeature;
      item.radius_px = 0.5 * disk.diameter_mm * state.camera.fx / center.z();
      item.dn = disk.dn;
      const std::optional<Eigen::Vector2d> uv = state.camera.Project(center);
      if (uv.has_value()) {
        item.uv_px = *uv;
        item.in_image = state.camera.IsInImage(*uv);
      }
      state.fixed_items.push_back(item);
    }
  }
}

void ClutteredScene::ComputeBackgrounds(std::mt19937_64& layout_rng) {
  // The background plane: through p0, normal along the view direction, axes e1 (as close to the
  // sensor's x as the plane allows) and e2.
  const Eigen::Vector3d& b = view_in_sensor_;
  const Eigen::Vector3d p0 = start_tcp_in_sensor_ + options_.background_distance_mm * b;
  const Eigen::Vector3d e1 = (Eigen::Vector3d::UnitX() - b.x() * b).normalized();
  const Eigen::Vector3d e2 = b.cross(e1);

  // Per camera: the plane's coordinates (s, t, mm), depth and ray z at the nodes of the extended
  // canvas (the canvas plus a border for the background's own blur).
  struct Nodes {
    int border = 0;  // extended canvas = canvas + border on every side
    cv::Size size;   // extended canvas, px
    cv::Mat s, t, depth, cos_axis;
  };
  std::array<Nodes, 2> nodes;
  double s_min = INFINITY, s_max = -INFINITY, t_min = INFINITY, t_max = -INFINITY;
  double texel_mm = INFINITY;
  for (int c = 0; c < 2; ++c) {
    const CameraState& state = cameras_[c];
    const Camera& camera = state.camera;
    const Rigid3 sensor_from_camera = state.camera_from_sensor.Inverse();
    const Eigen::Vector3d n_c = state.camera_from_sensor.rotation * b;
    const double d_c = n_c.dot(state.camera_from_sensor * p0);
    const auto hit = [&](const Eigen::Vector2d& uv, Eigen::Vector3d* q_in_sensor,
                         Eigen::Vector3d* ray_out) {
      const StatusOr<Eigen::Vector3d> ray = camera.RayFromPixel(uv);
      TCPCAL_CHECK_MSG(ray.ok(), "cannot render the background through this lens at ("
                                     << uv.x() << ", " << uv.y()
                                     << "): " << ray.status().ToString());
      const double t = d_c / n_c.dot(*ray);
      TCPCAL_CHECK_MSG(t > 0.0, "the background plane is behind camera " << c);
      *q_in_sensor = sensor_from_camera * Eigen::Vector3d(t * *ray);
      *ray_out = *ray;
      return t * ray->z();
    };
    // The border: the background's widest blur, from its depth at the canvas corners.
    double sigma_max = 0.0;
    for (const double u : {-pad_ - 0.5, camera.width + pad_ - 0.5}) {
      for (const double v : {-pad_ - 0.5, camera.height + pad_ - 0.5}) {
        Eigen::Vector3d q, ray;
        sigma_max = std::max(sigma_max, DefocusSigmaPx(c, hit({u, v}, &q, &ray)));
      }
    }
    Nodes& nd = nodes[c];
    nd.border = static_cast<int>(std::ceil(4.0 * kDefocusLevelRatio *
                                           std::hypot(sigma_max, render_.blur_sigma_px))) +
                2;
    nd.size =
        cv::Size(camera.width + 2 * (pad_ + nd.border), camera.height + 2 * (pad_ + nd.border));
    const int nx = (nd.size.width - 1) / kMapStepPx + 2, ny = (nd.size.height - 1) / kMapStepPx + 2;
    for (cv::Mat* m : {&nd.s, &nd.t, &nd.depth, &nd.cos_axis}) m->create(ny, nx, CV_64FC1);
    const int offset = pad_ + nd.border;
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        Eigen::Vector3d q, ray;
        const double z = hit({static_cast<double>(i * kMapStepPx - offset),
                              static_cast<double>(j * kMapStepPx - offset)},
                             &q, &ray);
        const Eigen::Vector3d local = q - p0;
        nd.s.at<double>(j, i) = e1.dot(local);
        nd.t.at<double>(j, i) = e2.dot(local);
        nd.depth.at<double>(j, i) = z;
        nd.cos_axis.at<double>(j, i) = ray.z();
        s_min = std::min(s_min, e1.dot(local));
        s_max = std::max(s_max, e1.dot(local));
        t_min = std::min(t_min, e2.dot(local));
        t_max = std::max(t_max, e2.dot(local));
      }
    }
    // About one texel per pixel where the optical axis meets the plane.
    texel_mm = std::min(texel_mm, (d_c / n_c.z()) / camera.fx);
  }

  const cv::Size texture_size(static_cast<int>(std::ceil((s_max - s_min) / texel_mm)) + 2,
                              static_cast<int>(std::ceil((t_max - t_min) / texel_mm)) + 2);
  const cv::Mat texture = options_.background_image.empty()
                              ? ProceduralBackground(texture_size, texel_mm, options_, layout_rng)
                              : PictureBackground(options_.background_image, texture_size);

  for (int c = 0; c < 2; ++c) {
    CameraState& state = cameras_[c];
    const Nodes& nd = nodes[c];
    cv::Mat map_x(nd.size, CV_32FC1), map_y(nd.size, CV_32FC1);
    cv::Mat sigma(nd.size, CV_64FC1);
    const double lens_blur2 = render_.blur_sigma_px * render_.blur_sigma_px;
    for (int y = 0; y < nd.size.height; ++y) {
      for (int x = 0; x < nd.size.width; ++x) {
        map_x.at<float>(y, x) = static_cast<float>((Bilinear(nd.s, x, y) - s_min) / texel_mm);
        map_y.at<float>(y, x) = static_cast<float>((Bilinear(nd.t, x, y) - t_min) / texel_mm);
        // sqrt rather than std::hypot, which is several times slower and runs per pixel here.
        const double defocus = DefocusSigmaPx(c, Bilinear(nd.depth, x, y));
        sigma.at<double>(y, x) = std::sqrt(lens_blur2 + defocus * defocus);
      }
    }
    cv::Mat sharp32;
    cv::remap(texture, sharp32, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REFLECT101);
    cv::Mat sharp;
    sharp32.convertTo(sharp, CV_64FC1);

    // Defocus levels 10 % apart over the sigmas this camera needs; each pixel between two.
    double lo, hi;
    cv::minMaxLoc(sigma, &lo, &hi);
    std::vector<double> levels;
    std::vector<cv::Mat> blurred;
    for (double s = std::max(lo, kMinBlurSigmaPx);; s *= kDefocusLevelRatio) {
      levels.push_back(s);
      const int radius = static_cast<int>(std::ceil(4.0 * s));
      cv::Mat b_level;
      cv::GaussianBlur(sharp, b_level, cv::Size(2 * radius + 1, 2 * radius + 1), s, s,
                       cv::BORDER_REPLICATE);
      blurred.push_back(b_level);
      if (s >= hi) break;
    }
    const cv::Rect canvas_rect(nd.border, nd.border, state.camera.width + 2 * pad_,
                               state.camera.height + 2 * pad_);
    state.background.create(canvas_rect.size(), CV_64FC1);
    for (int y = 0; y < canvas_rect.height; ++y) {
      for (int x = 0; x < canvas_rect.width; ++x) {
        const int xe = x + nd.border, ye = y + nd.border;
        const double s = sigma.at<double>(ye, xe);
        double value;
        if (s <= levels.front()) {
          value =
              s < kMinBlurSigmaPx ? sharp.at<double>(ye, xe) : blurred.front().at<double>(ye, xe);
        } else {
          size_t k = 0;
          while (k + 2 < levels.size() && levels[k + 1] < s) ++k;
          const double w = std::clamp((s - levels[k]) / (levels[k + 1] - levels[k]), 0.0, 1.0);
          value = (1 - w) * blurred[k].at<double>(ye, xe) + w * blurred[k + 1].at<double>(ye, xe);
        }
        state.background.at<double>(y, x) = value;
      }
    }

    // Lighting: a ramp along a direction drawn per camera, times cos^exponent of the ray angle.
    const double phi = Uniform(layout_rng, 0.0, 2.0 * M_PI);
    const double half_extent = 0.5 * (std::abs(state.camera.width * std::cos(phi)) +
                                      std::abs(state.camera.height * std::sin(phi)));
    state.gain.create(canvas_rect.size(), CV_64FC1);
    for (int y = 0; y < canvas_rect.height; ++y) {
      for (int x = 0; x < canvas_rect.width; ++x) {
        const double u = x - pad_ - 0.5 * (state.camera.width - 1);
        const double v = y - pad_ - 0.5 * (state.camera.height - 1);
        const double ramp = (u * std::cos(phi) + v * std::sin(phi)) / half_extent;
        const double cos_axis = Bilinear(nd.cos_axis, x + nd.border, y + nd.border);
        state.gain.at<double>(y, x) = (1.0 + options_.illumination_gradient * ramp) *
                                      std::pow(cos_axis, options_.vignetting_exponent);
      }
    }
  }
}

ClutteredPose ClutteredScene::Render(const Rigid3& left_from_tool, const Rigid3& right_from_tool,
                                     std::mt19937_64& noise_rng) {
  // Every draw is made in every pose, used or not, so a fraction changes only what it decides.
  const bool cable = Uniform(pose_rng_, 0.0, 1.0) < options_.occlusion_fraction;
  cable_draw_ = {Uniform(pose_rng_, 40.0, 120.0), Uniform(pose_rng_, 0.0, 1.0),
                 Uniform(pose_rng_, 0.0, 2.0 * M_PI)};
  const bool rim_glint = Uniform(pose_rng_, 0.0, 1.0) < options_.rim_glint_fraction;
  rim_glint_camera_ = Uniform(pose_rng_, 0.0, 1.0) < 0.5 ? 0 : 1;
  rim_glint_angle_rad_ = Uniform(pose_rng_, 0.0, 2.0 * M_PI);
  ClutteredPose pose;
  pose.cable = cable;
  pose.left = RenderView(0, left_from_tool, cable, rim_glint, noise_rng, &pose.left_image);
  pose.right = RenderView(1, right_from_tool, cable, rim_glint, noise_rng, &pose.right_image);
  return pose;
}

SceneView ClutteredScene::RenderView(int c, const Rigid3& camera_from_tool, bool cable,
                                     bool rim_glint, std::mt19937_64& noise_rng, cv::Mat* image) {
  const CameraState& state = cameras_[c];
  const Camera& camera = state.camera;
  cv::Mat canvas = state.background.clone();
  SceneView view;
  view.items = state.fixed_items;
  // The shiny rims glints sit on: centre, unit normal (camera frame) and radius, mm.
  struct Rim {
    Eigen::Vector3d center, normal;
    double radius_mm;
  };
  std::vector<Rim> shiny;
  const auto record = [&](SceneItemKind kind, const Eigen::Vector3d& center_in_tool,
                          const Eigen::Vector3d& normal_in_tool, double diameter_mm, double dn) {
    const Eigen::Vector3d center = camera_from_tool * center_in_tool;
    SceneItem item;
    item.kind = kind;
    item.radius_px = 0.5 * diameter_mm * camera.fx / center.z();
    item.dn = dn;
    const std::optional<Eigen::Vector2d> uv = camera.Project(center);
    if (uv.has_value()) {
      item.uv_px = *uv;
      item.in_image = camera.IsInImage(*uv);
    }
    view.items.push_back(item);
    const Eigen::Vector3d normal = camera_from_tool.rotation * normal_in_tool;
    if (item.in_image && normal.dot(-center) > 0.0) {
      shiny.push_back({center, normal.normalized(), 0.5 * diameter_mm});
    }
  };
  const auto layer_sigma = [&](double depth_mm) {
    return std::min(std::hypot(render_.blur_sigma_px, DefocusSigmaPx(c, depth_mm)),
                    (pad_ - 2) / 4.0);
  };
  const auto add_disk = [&](std::vector<ScenePrimitive>* layer, const Disk& disk) {
    std::optional<ScenePrimitive> primitive = DiskPrimitive(
        camera, camera_from_tool, disk.center, disk.normal, disk.diameter_mm, disk.dn, render_);
    if (primitive.has_value()) layer->push_back(std::move(*primitive));
  };
  const double tcp_depth_mm = camera_from_tool.translation.z();

  // The flange and its bolts.
  std::vector<ScenePrimitive> flange;
  for (const Disk& disk : flange_disks_) add_disk(&flange, disk);
  for (size_t k = options_.flange_diameter_mm > 0.0 ? 1 : 0; k < flange_disks_.size(); ++k) {
    const Disk& bolt = flange_disks_[k];
    record(SceneItemKind::kFlangeBolt, bolt.center, bolt.normal, bolt.diameter_mm, bolt.dn);
  }
  if (!flange_disks_.empty()) {
    Composite(camera, flange, layer_sigma((camera_from_tool * flange_disks_.front().center).z()),
              render_.supersample, pad_, &canvas);
  }

  // The tool body and the tool's features.
  std::vector<ScenePrimitive> tool;
  if (options_.tool_body_diameter_mm > 0.0) {
    add_disk(&tool, {Eigen::Vector3d(0, 0, -kToolBodyBehindMm), Eigen::Vector3d::UnitZ(),
                     options_.tool_body_diameter_mm, options_.tool_body_dn});
  }
  for (const Disk& feature : tool_features_) {
    add_disk(&tool, feature);
    record(SceneItemKind::kToolFeature, feature.center, feature.normal, feature.diameter_mm,
           feature.dn);
  }
  Composite(camera, tool, layer_sigma(tcp_depth_mm), render_.supersample, pad_, &canvas);

  // The targets, the plate and its screws, the cable.
  std::vector<ScenePrimitive> front;
  for (const ToolTarget& marker : markers_) {
    std::optional<ScenePrimitive> primitive =
        MakeMarkerPrimitive(camera, {marker, camera_from_tool}, render_);
    if (primitive.has_value()) front.push_back(std::move(*primitive));
  }
  const ToolTarget& target = markers_.front();
  Eigen::Vector3d ex_in_tool = target.normal_in_tool.normalized().unitOrthogonal();
  Eigen::Vector3d ey_in_tool = target.normal_in_tool.normalized().cross(ex_in_tool);
  if (target.normal_in_tool.normalized().isApprox(Eigen::Vector3d::UnitZ())) {
    ex_in_tool = Eigen::Vector3d::UnitX();  // plate sides along the tool's x and y
    ey_in_tool = Eigen::Vector3d::UnitY();
  }
  const Eigen::Vector3d n_in_tool = ex_in_tool.cross(ey_in_tool);
  const Eigen::Vector3d ex = camera_from_tool.rotation * ex_in_tool;
  const Eigen::Vector3d ey = camera_from_tool.rotation * ey_in_tool;
  const auto on_target_plane = [&](double x, double y, double z) {
    return Eigen::Vector3d(target.p_in_tool + x * ex_in_tool + y * ey_in_tool + z * n_in_tool);
  };
  if (options_.plate_side_mm > 0.0) {
    const double h = 0.5 * options_.plate_side_mm;
    const std::vector<std::function<Eigen::Vector2d(double)>> sides = {
        Segment({-h, -h}, {h, -h}), Segment({h, -h}, {h, h}), Segment({h, h}, {-h, h}),
        Segment({-h, h}, {-h, -h})};
    std::optional<ScenePrimitive> plate = PlanarPrimitive(
        camera, camera_from_tool * on_target_plane(0, 0, -kPlateBehindDiskMm), ex, ey, sides,
        [h](double x, double y) { return std::abs(x) <= h && std::abs(y) <= h; },
        options_.plate_dn);
    if (plate.has_value()) front.push_back(std::move(*plate));
    const double a = h - options_.screw_inset_mm;
    for (const auto& [sx, sy] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
      const Eigen::Vector3d head = on_target_plane(sx * a, sy * a, kScrewHeadHeightMm);
      add_disk(&front, {head, n_in_tool, options_.screw_diameter_mm, options_.screw_dn});
      add_disk(&front, {head + 0.01 * n_in_tool, n_in_tool,
                        kSocketFraction * options_.screw_diameter_mm, kSocketDn});
      record(SceneItemKind::kScrew, head, n_in_tool, options_.screw_diameter_mm, options_.screw_dn);
    }
  }
  std::optional<ScenePrimitive> cable_primitive;
  if (cable) {
    // An annulus sector in the plane kCableInFrontMm in front of the disk: centre line of radius
    // R passing offset * r from the disk's centre; shortened when its ends do not project.
    const double r_disk = 0.5 * target.diameter_mm;
    const double big_r = cable_draw_.radius_mm;
    const double w = 0.5 * options_.cable_width_mm;
    const Eigen::Vector2d u(std::cos(cable_draw_.angle_rad), std::sin(cable_draw_.angle_rad));
    const Eigen::Vector2d o = (big_r + cable_draw_.offset_mm * r_disk) * u;
    const double toward = std::atan2(-u.y(), -u.x());
    for (double length = kCableLengthMm; length > 10.0 && !cable_primitive; length *= 0.5) {
      const double half = 0.5 * length / big_r;
      const std::vector<std::function<Eigen::Vector2d(double)>> outline = {
          Arc(o, big_r + w, toward - half, toward + half),
          Segment(
              o + (big_r + w) * Eigen::Vector2d(std::cos(toward + half), std::sin(toward + half)),
              o + (big_r - w) * Eigen::Vector2d(std::cos(toward + half), std::sin(toward + half))),
          Arc(o, big_r - w, toward + half, toward - half),
          Segment(
              o + (big_r - w) * Eigen::Vector2d(std::cos(toward - half), std::sin(toward - half)),
              o + (big_r + w) * Eigen::Vector2d(std::cos(toward - half), std::sin(toward - half)))};
      cable_primitive = PlanarPrimitive(
          camera, camera_from_tool * on_target_plane(0, 0, kCableInFrontMm), ex, ey, outline,
          [o, big_r, w, toward, half](double x, double y) {
            const Eigen::Vector2d d = Eigen::Vector2d(x, y) - o;
            const double r = d.norm();
            const double angle = std::remainder(std::atan2(d.y(), d.x()) - toward, 2.0 * M_PI);
            return std::abs(r - big_r) <= w && std::abs(angle) <= half;
          },
          options_.cable_dn);
    }
    if (cable_primitive.has_value()) {
      front.push_back(*cable_primitive);
      // The hidden fraction: rays to a grid over the disk that meet the cable first.
      int on_disk = 0, hidden = 0;
      for (int j = 0; j < kOcclusionGrid; ++j) {
        for (int i = 0; i < kOcclusionGrid; ++i) {
          const double x = ((i + 0.5) / kOcclusionGrid * 2.0 - 1.0) * r_disk;
          const double y = ((j + 0.5) / kOcclusionGrid * 2.0 - 1.0) * r_disk;
          if (x * x + y * y > r_disk * r_disk) continue;
          ++on_disk;
          const Eigen::Vector3d p = camera_from_tool * on_target_plane(x, y, 0.0);
          const std::optional<RayHit> hit = cable_primitive->intersect(p.normalized());
          if (hit.has_value() && hit->depth_mm < p.norm()) ++hidden;
        }
      }
      view.occluded_fraction = static_cast<double>(hidden) / on_disk;
    }
  }
  Composite(camera, front, layer_sigma(tcp_depth_mm), render_.supersample, pad_, &canvas);
  canvas = canvas.mul(state.gain);

  // Glints: Gaussian spots added on shiny rims, then one on the target's rim in some poses.
  const auto add_spot = [&](const Eigen::Vector2d& uv, double sigma, double peak) {
    const int r = static_cast<int>(std::ceil(4.0 * sigma));
    const int x0 = static_cast<int>(std::lround(uv.x())) + pad_;
    const int y0 = static_cast<int>(std::lround(uv.y())) + pad_;
    for (int y = std::max(0, y0 - r); y <= std::min(canvas.rows - 1, y0 + r); ++y) {
      for (int x = std::max(0, x0 - r); x <= std::min(canvas.cols - 1, x0 + r); ++x) {
        const double du = x - pad_ - uv.x(), dv = y - pad_ - uv.y();
        canvas.at<double>(y, x) += peak * std::exp(-(du * du + dv * dv) / (2.0 * sigma * sigma));
      }
    }
  };
  const auto rim_point = [](const Rim& rim, double angle) {
    const Eigen::Vector3d e1 = rim.normal.unitOrthogonal(), e2 = rim.normal.cross(e1);
    return Eigen::Vector3d(rim.center +
                           rim.radius_mm * (std::cos(angle) * e1 + std::sin(angle) * e2));
  };
  for (int g = 0; g < options_.glints && !shiny.empty(); ++g) {
    const size_t which = std::min(shiny.size() - 1,
                                  static_cast<size_t>(Uniform(pose_rng_, 0.0, 1.0) * shiny.size()));
    const double angle = Uniform(pose_rng_, 0.0, 2.0 * M_PI);
    const double sigma = Uniform(pose_rng_, 0.6, 1.5);
    const double peak =
        g == 0 ? Uniform(pose_rng_, 400.0, 700.0) : Uniform(pose_rng_, 150.0, 700.0);
    const std::optional<Eigen::Vector2d> uv = camera.Project(rim_point(shiny[which], angle));
    if (!uv.has_value()) continue;
    add_spot(*uv, sigma, peak);
    view.items.push_back({SceneItemKind::kGlint, *uv, sigma, peak, camera.IsInImage(*uv)});
  }
  if (rim_glint && c == rim_glint_camera_ && target.type == TargetType::kDisk) {
    const Rim rim{camera_from_tool * target.p_in_tool,
                  (camera_from_tool.rotation * target.normal_in_tool).normalized(),
                  0.5 * target.diameter_mm};
    const std::optional<Eigen::Vector2d> uv = camera.Project(rim_point(rim, rim_glint_angle_rad_));
    if (uv.has_value()) {
      constexpr double kRimGlintSigmaPx = 1.2, kRimGlintPeakDn = 600.0;
      add_spot(*uv, kRimGlintSigmaPx, kRimGlintPeakDn);
      view.items.push_back({SceneItemKind::kRimGlint, *uv, kRimGlintSigmaPx, kRimGlintPeakDn,
                            camera.IsInImage(*uv)});
      view.rim_glint = true;
    }
  }
  *image = QuantizeWithNoise(camera, canvas, pad_, render_, noise_rng);
  return view;
}

}  // namespace tcpcal
