// Physically honest 8-bit grey images of markers (and, through board.h, calibration boards):
// exact area coverage through the full lens model, then defocus, noise and quantisation.
//
// Image formation, in order:
//  1. Irradiance. Each pixel's value is the mean over its square [u-0.5, u+0.5] x [v-0.5, v+0.5]
//     (OpenCV convention: integer coordinates are pixel centres) of the scene's DN along the ray
//     through each point. Pixels whose square may meet an edge of the scene (the projected outline
//     of a disk, the silhouette of a sphere, a chessboard line) are super-sampled on a regular
//     n x n grid (RenderOptions::supersample); every sub-sample is turned into a ray by
//     Camera::RayFromPixel (the full Brown-Conrady model, inverted) and intersected with the
//     disk's plane, the sphere or the board's plane; the nearest hit wins (occlusion). Pixels
//     whose square meets no edge are uniform and take the value of the ray through their centre.
//     Edge pixels are found conservatively: each edge is projected forward (Camera::Project) to a
//     polyline with chords <= kMaxChordPx, and a pixel is an edge pixel when its centre lies
//     within kEdgeMarginPx of it (the half-diagonal sqrt(2)/2 of a pixel plus the chord's
//     sagitta), so no pixel crossed by an edge is missed.
//  2. Defocus: Gaussian blur of sigma blur_sigma_px, only around the rendered regions (the rest
//     of the image is uniform background, which a normalised blur leaves unchanged). The image is
//     rendered with a border of the kernel radius so that the blur is exact at the image edges.
//  3. Noise over the whole image: shot noise (Poisson electrons, value * electrons_per_dn), then
//     Gaussian read noise, then rounding to the nearest integer and clipping to 0..255.
// Everything random is drawn from the caller's generator in a fixed order: same seed, same image.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <random>
#include <vector>

#include "tcpcal/camera/camera.h"
#include "tcpcal/tool/tool_target.h"

namespace tcpcal {

// A target and where its tool is in a camera: p_in_camera = camera_from_tool * p_in_tool.
struct TargetInCamera {
  ToolTarget target;
  Rigid3 camera_from_tool;
};

// Longest chord, in pixels, of the polylines that approximate projected edges. Its sagitta on a
// curve of radius R px is chord^2 / (8 R): 0.0008 px for R = 10 px.
inline constexpr double kMaxChordPx = 0.25;
// A pixel whose centre is within this of an edge polyline is super-sampled: the half-diagonal of
// a pixel (0.7071) plus an allowance for the sagitta of the chords and rounding.
inline constexpr double kEdgeMarginPx = 0.7071067811865476 + 0.05;

struct RenderOptions {
  double background_dn = 12.0;   // DN where no target is (and a board's ink); 0..255
  double foreground_dn = 230.0;  // DN of a marker (and a board's paper); < background = dark target
  int supersample = 8;           // sub-samples per axis in edge pixels, >= 8
  double blur_sigma_px = 0.0;    // Gaussian defocus sigma, px; 0 = none
  double read_noise_dn = 0.0;    // Gaussian read noise sigma, DN; 0 = none
  bool shot_noise = false;       // Poisson photon noise on the signal
  // Conversion gain for shot noise, electrons per DN: variance in DN^2 is value / electrons_per_dn.
  // 40 e-/DN makes 255 DN about 10,000 e-, the full well of a 1.3 Mpx machine-vision sensor.
  double electrons_per_dn = 40.0;
  void Check() const;
};

// What a ray from the camera centre hits first: its distance along the unit ray (mm) and the DN
// seen there.
struct RayHit {
  double depth_mm = 0.0;
  double dn = 0.0;
};

// One object of a scene as RenderScene samples it. `edges_px` are polylines in pixel coordinates
// (closed ones repeat their first point) that contain every place where the object's shading may
// jump: its outline and inner edges (a chessboard's lines). The object covers no pixel outside
// the bounding box of its edges. `intersect` returns the nearest hit of a unit ray in the camera
// frame, or nullopt when the ray misses.
struct ScenePrimitive {
  std::vector<std::vector<Eigen::Vector2d>> edges_px;
  std::function<std::optional<RayHit>(const Eigen::Vector3d& ray_in_camera)> intersect;
};

// Projects a 3D curve p(s), s in [0, 1], given in the camera frame, to a polyline with chords
// <= kMaxChordPx (adaptive bisection from 64 uniform pieces). nullopt when any sample is not in
// front of the camera or lies beyond the fold of the distortion polynomial (where Project is not
// the physical image): the caller decides whether that means "not visible" or a bug.
std::optional<std::vector<Eigen::Vector2d>> ProjectCurve(
    const Camera& camera, const std::function<Eigen::Vector3d(double s)>& p_in_camera_at);

// The primitive of one marker: a disk's rim or a sphere's silhouette (the circle where the
// tangent cone from the camera centre touches it) as the edge. nullopt when the marker is not
// visible: a disk seen from behind or edge-on, or a marker wholly behind the camera. CHECKs the
// marker is not partly behind the camera (a caller bug: the simulator keeps markers in view) and
// that the camera is not inside a sphere.
std::optional<ScenePrimitive> MakeMarkerPrimitive(const Camera& camera, const TargetInCamera& view,
                                                  const RenderOptions& options);

// Step 1 alone, for renderers that composite layers (cluttered_scene.h), on a canvas that is the
// image grown by `pad` pixels on every side (canvas pixel (x, y) is image pixel (x - pad,
// y - pad)). Every canvas pixel a primitive may cover gets the mean DN over its square, where
// sub-samples that hit nothing count `miss_dn`; `coverage` (CV_64FC1 of the canvas's size, or
// null), gets the fraction of those sub-samples that hit something. Other pixels of both are
// left as they are. `canvas` is CV_64FC1. Returns the canvas rectangles the primitives may
// cover. CHECKs as RenderScene.
std::vector<cv::Rect> RasterizePrimitives(const Camera& camera,
                                          const std::vector<ScenePrimitive>& primitives,
                                          int supersample, int pad, double miss_dn, cv::Mat* canvas,
                                          cv::Mat* coverage);

// Step 3 alone: the image (camera.width x camera.height, CV_8UC1) of a CV_64FC1 canvas of DN
// grown by `pad` on every side, with options' shot and read noise drawn from rng row by row,
// rounded (ties to even) and clipped to 0..255.
cv::Mat QuantizeWithNoise(const Camera& camera, const cv::Mat& canvas, int pad,
                          const RenderOptions& options, std::mt19937_64& rng);

// Renders primitives over a uniform background_dn (steps 1-3 above). CV_8UC1 of the camera's
// size. CHECKs the camera has an image size and that RayFromPixel converges over the rendered
// regions (a lens whose polynomial folds inside the image cannot be rendered).
cv::Mat RenderScene(const Camera& camera, const std::vector<ScenePrimitive>& primitives,
                    const RenderOptions& options, std::mt19937_64& rng);

// The image of markers: MakeMarkerPrimitive on each view, then RenderScene.
cv::Mat RenderMarkers(const Camera& camera, const std::vector<TargetInCamera>& views,
                      const RenderOptions& options, std::mt19937_64& rng);

}  // namespace tcpcal
