// Test and benchmark helper (header only, uses sim/renderer.h, so only tests and bench/ may
// include it): one camera's image of the tool's targets in a cluttered cell, the detector's
// hard case, rendered through the full lens model with the renderer's exact edge coverage:
//  - the first target printed on a dark square plate (in its plane, 0.1 mm behind it) with a
//    bright screw head (a dark socket in it) at each corner;
//  - a textured, smooth background (random blobs at two scales plus a few round parts of random
//    size and level) far behind, so that the plate is a dark hole inside brighter clutter;
//  - a lighting gradient across the image (gain 1 +- gradient), then blur and noise as usual,
//    then specular glints (saturating Gaussian spots on screw rims) added to the image.
// The real cluttered simulator is sim/'s `--scene cluttered`; this is the small, self-contained
// version the vision tests need to prove candidates are found at every level and identified.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "tcpcal/camera/camera.h"
#include "tcpcal/sim/renderer.h"
#include "tcpcal/tool/tool_target.h"

namespace tcpcal::testing {

struct ClutteredView {
  double target_dn = 190.0;  // every declared target (x 1.3 of the gradient stays < 255)
  double plate_side_mm = 18.0;
  double plate_dn = 22.0;
  double screw_diameter_mm = 2.5;
  double screw_inset_mm = 2.0;
  double screw_dn = 185.0;
  double socket_dn = 40.0;               // the hex socket, 0.4 of the head
  double background_mean_dn = 110.0;     // texture mean
  double background_contrast_dn = 45.0;  // texture swing
  int round_parts = 6;                   // bright or dark disks in the background
  double gradient = 0.3;                 // lighting gain 1 +- gradient across the image
  int glints = 2;                        // saturating spots on screw rims
  RenderOptions render = [] {
    RenderOptions r;
    r.blur_sigma_px = 0.7;
    r.read_noise_dn = 2.0;
    return r;
  }();
};

namespace cluttered_internal {

// A primitive whose DN is multiplied by gain(ray).
inline ScenePrimitive WithGain(ScenePrimitive p,
                               const std::function<double(const Eigen::Vector3d&)>& gain) {
  auto inner = p.intersect;
  p.intersect = [inner, gain](const Eigen::Vector3d& ray) -> std::optional<RayHit> {
    std::optional<RayHit> hit = inner(ray);
    if (hit) hit->dn *= gain(ray);
    return hit;
  };
  return p;
}

inline std::optional<ScenePrimitive> Disk(const Camera& camera, const Rigid3& camera_from_tool,
                                          const Eigen::Vector3d& p_in_tool,
                                          const Eigen::Vector3d& normal_in_tool, double diameter_mm,
                                          double dn) {
  TargetInCamera view;
  view.target.diameter_mm = diameter_mm;
  view.target.p_in_tool = p_in_tool;
  view.target.normal_in_tool = normal_in_tool;
  view.camera_from_tool = camera_from_tool;
  RenderOptions options;
  options.foreground_dn = dn;
  return MakeMarkerPrimitive(camera, view, options);
}

}  // namespace cluttered_internal

// The image of `targets` (targets[0] on the plate) with the tool at camera_from_tool. Every
// random draw comes from `seed`.
inline cv::Mat RenderClutteredView(const Camera& camera, const Rigid3& camera_from_tool,
                                   const std::vector<ToolTarget>& targets,
                                   const ClutteredView& scene, uint64_t seed) {
  using cluttered_internal::Disk;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int w = camera.width, h = camera.height;

  // Background texture in pixel coordinates: two scales of smooth noise and round parts.
  cv::Mat texture(h, w, CV_32F, cv::Scalar(0));
  for (const int cell : {96, 24}) {
    cv::Mat coarse(h / cell + 3, w / cell + 3, CV_32F);
    for (int y = 0; y < coarse.rows; ++y) {
      for (int x = 0; x < coarse.cols; ++x) coarse.at<float>(y, x) = uniform(rng) * 2.0 - 1.0;
    }
    cv::Mat fine;
    cv::resize(coarse, fine, cv::Size(coarse.cols * cell, coarse.rows * cell), 0, 0,
               cv::INTER_CUBIC);
    texture += fine(cv::Rect(cell, cell, w, h)) * (cell == 96 ? 0.8 : 0.35);
  }
  texture = texture * scene.background_contrast_dn + scene.background_mean_dn;
  for (int k = 0; k < scene.round_parts; ++k) {
    const cv::Point c(static_cast<int>(uniform(rng) * w), static_cast<int>(uniform(rng) * h));
    const int r = 10 + static_cast<int>(uniform(rng) * 60);
    cv::circle(texture, c, r, cv::Scalar(30 + 200 * uniform(rng)), cv::FILLED, cv::LINE_AA);
  }
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 2.0);

  const double angle = 2.0 * M_PI * uniform(rng);
  const Eigen::Vector2d ramp_dir(std::cos(angle), std::sin(angle));
  const double ramp_scale = 2.0 / std::hypot(w, h);
  const double gradient = scene.gradient;
  const Camera cam = camera;
  const auto pixel_of = [cam](const Eigen::Vector3d& ray) {
    return Eigen::Vector2d(cam.fx * ray.x() / ray.z() + cam.cx,
                           cam.fy * ray.y() / ray.z() + cam.cy);
  };
  const auto gain = [=](const Eigen::Vector3d& ray) {
    const Eigen::Vector2d uv = pixel_of(ray) - Eigen::Vector2d(0.5 * w, 0.5 * h);
    return 1.0 + gradient * std::clamp(ramp_scale * uv.dot(ramp_dir), -1.0, 1.0);
  };

  std::vector<ScenePrimitive> primitives;
  const auto add = [&](std::optional<ScenePrimitive> p) {
    if (p) primitives.push_back(cluttered_internal::WithGain(std::move(*p), gain));
  };

  // Background: everything, far away.
  ScenePrimitive background;
  background.edges_px = {
      {{-1.0, -1.0}, {w + 0.0, -1.0}, {w + 0.0, h + 0.0}, {-1.0, h + 0.0}, {-1.0, -1.0}}};
  const cv::Mat tex = texture;
  background.intersect = [tex, pixel_of](const Eigen::Vector3d& ray) -> std::optional<RayHit> {
    const Eigen::Vector2d uv = pixel_of(ray);
    const int x = std::clamp(static_cast<int>(std::lround(uv.x())), 0, tex.cols - 1);
    const int y = std::clamp(static_cast<int>(std::lround(uv.y())), 0, tex.rows - 1);
    return RayHit{1e6, static_cast<double>(tex.at<float>(y, x))};
  };
  add(std::move(background));

  // The plate and its screws around the first target.
  const ToolTarget& tcp = targets.front();
  const Eigen::Vector3d nz = tcp.normal_in_tool.normalized();
  const Eigen::Vector3d ex = nz.unitOrthogonal();
  const Eigen::Vector3d ey = nz.cross(ex);
  const double half = 0.5 * scene.plate_side_mm;
  const Eigen::Vector3d plate_c = tcp.p_in_tool - 0.1 * nz;
  std::vector<Eigen::Vector3d> screws_in_tool;
  if (scene.plate_side_mm > 0.0) {
    const Eigen::Vector3d c = camera_from_tool * plate_c;
    const Eigen::Vector3d n = camera_from_tool.rotation * nz;
    const Eigen::Vector3d ax = camera_from_tool.rotation * ex;
    const Eigen::Vector3d ay = camera_from_tool.rotation * ey;
    ScenePrimitive plate;
    std::vector<Eigen::Vector2d> outline;
    bool visible = n.dot(-c) > 0.0;
    const double corners[5][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}, {-1, -1}};
    for (int k = 0; k < 4 && visible; ++k) {
      const Eigen::Vector3d a = c + half * (corners[k][0] * ax + corners[k][1] * ay);
      const Eigen::Vector3d b = c + half * (corners[k + 1][0] * ax + corners[k + 1][1] * ay);
      auto side =
          ProjectCurve(camera, [a, b](double s) { return Eigen::Vector3d(a + s * (b - a)); });
      if (!side) visible = false;
      if (side) outline.insert(outline.end(), side->begin(), side->end());
    }
    if (visible) {
      plate.edges_px = {outline};
      const double dn = scene.plate_dn;
      plate.intersect = [c, n, ax, ay, half,
                         dn](const Eigen::Vector3d& ray) -> std::optional<RayHit> {
        const double denom = n.dot(ray);
        if (!(denom < 0.0)) return std::nullopt;
        const double depth = n.dot(c) / denom;
        const Eigen::Vector3d d = depth * ray - c;
        if (std::abs(d.dot(ax)) > half || std::abs(d.dot(ay)) > half) return std::nullopt;
        return RayHit{depth, dn};
      };
      add(std::move(plate));
      const double s = half - scene.screw_inset_mm;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d p =
            tcp.p_in_tool + s * (corners[k][0] * ex + corners[k][1] * ey) - 0.05 * nz;
        screws_in_tool.push_back(p);
        add(Disk(camera, camera_from_tool, p, nz, scene.screw_diameter_mm, scene.screw_dn));
        add(Disk(camera, camera_from_tool, p + 0.02 * nz, nz, 0.4 * scene.screw_diameter_mm,
                 scene.socket_dn));
      }
    }
  }
  for (const ToolTarget& t : targets) {
    add(Disk(camera, camera_from_tool, t.p_in_tool, t.normal_in_tool, t.diameter_mm,
             scene.target_dn));
  }

  std::mt19937_64 noise_rng(seed ^ 0x9e3779b97f4a7c15ULL);
  cv::Mat image = RenderScene(camera, primitives, scene.render, noise_rng);

  // Glints on screw rims: saturating spots.
  for (int k = 0; k < scene.glints && !screws_in_tool.empty(); ++k) {
    const Eigen::Vector3d s = screws_in_tool[k % screws_in_tool.size()];
    const double a = 2.0 * M_PI * uniform(rng);
    const Eigen::Vector3d p =
        s + 0.5 * scene.screw_diameter_mm * (std::cos(a) * ex + std::sin(a) * ey);
    const std::optional<Eigen::Vector2d> uv = camera.Project(camera_from_tool * p);
    if (!uv) continue;
    const double sigma = 0.6 + 0.9 * uniform(rng);
    for (int y = std::max(0, static_cast<int>(uv->y()) - 6);
         y < std::min(h, static_cast<int>(uv->y()) + 7); ++y) {
      for (int x = std::max(0, static_cast<int>(uv->x()) - 6);
           x < std::min(w, static_cast<int>(uv->x()) + 7); ++x) {
        const double r2 = std::pow(x - uv->x(), 2) + std::pow(y - uv->y(), 2);
        const double v = image.at<uchar>(y, x) + 450.0 * std::exp(-0.5 * r2 / (sigma * sigma));
        image.at<uchar>(y, x) = static_cast<uchar>(std::min(255.0, v));
      }
    }
  }
  return image;
}

}  // namespace tcpcal::testing
