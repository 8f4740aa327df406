// The renderer of SceneKind::kCluttered (scene.h): a cell as a real stereo sensor sees it, with
// the list of everything drawn besides the targets, for benchmarks of a detector.
//
// Image formation of one camera, far to near (each layer is the renderer's exact-coverage
// rasterisation, RasterizePrimitives, of its objects; a layer's value and coverage are blurred
// by its defocus and laid over what is behind: out = value + (1 - coverage) * behind):
//   1. the background plane (scene.h), its picture sampled through the full lens model and
//      defocused by each pixel's depth: the sharp image blurred at defocus levels 10 % apart,
//      each pixel interpolated between the two levels around its own circle of confusion;
//      texture coordinates are exact every 8 px and interpolated bilinearly between;
//   2. the fixtures (SceneOptions::background_features), one layer each, at their depths;
//   3. the flange face and its bolt heads, defocused for the flange centre's depth;
//   4. the tool body and the tool features, defocused for the TCP's depth;
//   5. the targets, the plate, its screws and, in some poses, the cable, defocused for the
//      TCP's depth (with the RenderOptions blur, as clean images are);
//   6. the lighting gain (illumination gradient and vignetting), then the glints added, then
//      the renderer's noise and quantisation (QuantizeWithNoise).
// Steps 1, 2 and the gain do not depend on the pose and are computed once per camera. The
// layered blur does not model the defocused background bleeding past a sharp foreground's edge.
//
// Random streams (all std::mt19937_64 from std::seed_seq{low 32 bits of seed, high 32 bits, k}):
// k = 2 lays the scene out (features, background, lighting), k = 3 draws per pose (cable, glints)
// in pose order; the noise uses the caller's generator, as clean renders do. Same options, same
// images.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "tcpcal/sim/cell.h"
#include "tcpcal/sim/renderer.h"
#include "tcpcal/sim/scene.h"

namespace tcpcal {

enum class SceneItemKind {
  kScrew,              // a screw head on the plate
  kToolFeature,        // a round feature on the tool (moves with it)
  kFlangeBolt,         // a bolt head on the flange face (moves with the tool)
  kBackgroundFeature,  // a round fixture in the cell (does not move)
  kGlint,              // a specular spot on a shiny feature's rim
  kRimGlint,           // a specular spot centred on the target disk's rim
};

// "screw", "tool_feature", "flange_bolt", "background_feature", "glint", "rim_glint".
const char* SceneItemKindName(SceneItemKind kind);

// True for the circles that are not targets: screws, tool features, flange bolts and
// background features.
bool IsDistractor(SceneItemKind kind);

// One thing a camera was shown besides the targets.
struct SceneItem {
  SceneItemKind kind = SceneItemKind::kScrew;
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  // projection of its centre (glints: spot)
  // Circles: their radius at their centre's depth, radius_mm * fx / z (the image of a tilted
  // circle is an ellipse this size across, or narrower); glints: the spot's Gaussian sigma.
  double radius_px = 0.0;
  double dn = 0.0;        // circles: level before lighting; glints: peak added, DN
  bool in_image = false;  // uv_px inside the image
};

// What one camera saw besides the targets in one pose.
struct SceneView {
  std::vector<SceneItem> items;
  // Fraction of the first target's area that the cable hides from this camera (0 without a
  // cable), from rays to a 48 x 48 grid over the disk.
  double occluded_fraction = 0.0;
  bool rim_glint = false;  // a kRimGlint item is in `items`
};

struct ClutteredPose {
  cv::Mat left_image;  // CV_8UC1
  cv::Mat right_image;
  SceneView left;
  SceneView right;
  bool cable = false;  // this pose has the cable across the target
};

class ClutteredScene {
 public:
  // Lays the scene out for the cell (its rig, flange_from_tool and markers; the first marker
  // is the target on the plate) and computes each camera's background and lighting. CHECKs
  // options.Check(), render.Check(), that the first marker is a disk when there is a plate, and
  // that the background plane is in front of both cameras.
  ClutteredScene(const Cell& cell, const SceneOptions& options, const RenderOptions& render,
                 std::uint64_t seed);

  // Both images of one pose; call in pose order (the per-pose draws follow each other).
  // noise_rng draws the noise of the left image, then the right.
  ClutteredPose Render(const Rigid3& left_from_tool, const Rigid3& right_from_tool,
                       std::mt19937_64& noise_rng);

  // Camera 0 is the left, 1 the right. The depth (camera z, mm) in focus, and the defocus sigma
  // (px) of a point at depth_mm: the thin-lens circle of confusion / 4 (scene.h), without the
  // RenderOptions blur.
  double FocusDepthMm(int camera) const { return cameras_.at(camera).focus_depth_mm; }
  double DefocusSigmaPx(int camera, double depth_mm) const;

 private:
  struct Disk {  // a flat disk: centre and normal in its frame (tool or sensor), mm
    Eigen::Vector3d center;
    Eigen::Vector3d normal;
    double diameter_mm;
    double dn;
  };
  struct CameraState {
    Camera camera;
    Rigid3 camera_from_sensor;
    double focus_depth_mm = 0.0;
    cv::Mat background;  // CV_64FC1 canvas (image + pad_ on every side): steps 1 and 2
    cv::Mat gain;        // CV_64FC1 canvas: illumination gradient x vignetting
    std::vector<SceneItem> fixed_items;  // background features as this camera sees them
  };

  // Steps 1 and the gain of every camera (file comment).
  void ComputeBackgrounds(std::mt19937_64& layout_rng);
  SceneView RenderView(int c, const Rigid3& camera_from_tool, bool cable, bool rim_glint,
                       std::mt19937_64& noise_rng, cv::Mat* image);

  SceneOptions options_;
  RenderOptions render_;
  std::vector<ToolTarget> markers_;
  int pad_ = 0;
  Eigen::Vector3d start_tcp_in_sensor_ = Eigen::Vector3d::Zero();  // the focus point, mm
  Eigen::Vector3d view_in_sensor_ = Eigen::Vector3d::UnitZ();      // bisector of the optical axes
  std::vector<Disk> tool_features_;                                // tool frame
  std::vector<Disk> flange_disks_;      // tool frame: the face, then the bolts
  std::vector<Disk> background_disks_;  // sensor frame
  std::array<CameraState, 2> cameras_;
  std::mt19937_64 pose_rng_;
  // This pose's draws, shared by both cameras' RenderView.
  struct CableDraw {
    double radius_mm, offset_mm, angle_rad;
  } cable_draw_{};
  int rim_glint_camera_ = 0;
  double rim_glint_angle_rad_ = 0.0;
};

}  // namespace tcpcal
