#include "tcpcal/sim/cluttered_scene.h"

#include <gtest/gtest.h>

#include <limits>
#include <map>

#include "tcpcal/sim/simulation.h"
#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

// A Gaussian-blurred step rises from 10 % to 90 % over 2 * 1.2816 sigma.
constexpr double kEdgeWidthPerSigma = 2.5631;

SimulationOptions Cluttered(int translations, int orientations) {
  SimulationOptions options;
  options.trajectory.num_translations = translations;
  options.trajectory.num_orientations = orientations;
  options.scene.kind = SceneKind::kCluttered;
  return options;
}

std::map<SceneItemKind, int> CountByKind(const SceneView& view) {
  std::map<SceneItemKind, int> counts;
  for (const SceneItem& item : view.items) ++counts[item.kind];
  return counts;
}

uint8_t MaxAround(const cv::Mat& image, const Eigen::Vector2d& uv, int radius) {
  uint8_t best = 0;
  const int u0 = static_cast<int>(std::lround(uv.x())), v0 = static_cast<int>(std::lround(uv.y()));
  for (int v = std::max(0, v0 - radius); v <= std::min(image.rows - 1, v0 + radius); ++v) {
    for (int u = std::max(0, u0 - radius); u <= std::min(image.cols - 1, u0 + radius); ++u) {
      best = std::max(best, image.at<uint8_t>(v, u));
    }
  }
  return best;
}

// Three poses (two translations, a tilt) with a rim glint in every pose and a cable in about
// half, rendered once for the tests below (a cluttered pose costs about a second).
SimulationOptions SharedOptions() {
  SimulationOptions options = Cluttered(2, 1);
  options.seed = 3;  // draws a cable in t01 and t02, not in o01
  options.scene.rim_glint_fraction = 1.0;
  options.scene.occlusion_fraction = 0.5;
  return options;
}

const SimulatedDataset& SharedDataset() {
  static const SimulatedDataset* const dataset = [] {
    StatusOr<SimulatedDataset> d = Simulate(SharedOptions());
    TCPCAL_CHECK_MSG(d.ok(), d.status().ToString());
    return new SimulatedDataset(std::move(*d));
  }();
  return *dataset;
}

TEST(ClutteredScene, EveryImageHoldsTheDeclaredDistractorsAndGlints) {
  const SimulatedDataset& shared = SharedDataset();
  const SimulatedDataset* dataset = &shared;
  const SceneOptions& scene = shared.options.scene;
  for (const SimulatedPose& pose : dataset->poses) {
    SCOPED_TRACE(pose.id);
    // With a rim glint in every pose, exactly one camera sees it.
    EXPECT_NE(pose.scene_left.rim_glint, pose.scene_right.rim_glint);
    for (const SceneView* view : {&pose.scene_left, &pose.scene_right}) {
      std::map<SceneItemKind, int> counts = CountByKind(*view);
      EXPECT_EQ(counts[SceneItemKind::kScrew], 4);
      EXPECT_EQ(counts[SceneItemKind::kToolFeature], scene.tool_features);
      EXPECT_EQ(counts[SceneItemKind::kFlangeBolt], scene.flange_bolts);
      EXPECT_EQ(counts[SceneItemKind::kBackgroundFeature], scene.background_features);
      EXPECT_EQ(counts[SceneItemKind::kGlint], scene.glints);
      EXPECT_EQ(counts[SceneItemKind::kRimGlint], view->rim_glint ? 1 : 0);
      int distractors_in_image = 0;
      for (const SceneItem& item : view->items) {
        distractors_in_image += IsDistractor(item.kind) && item.in_image;
      }
      EXPECT_GE(distractors_in_image, 4);
    }
  }
}

TEST(ClutteredScene, GlintsSaturate) {
  const SimulatedDataset* dataset = &SharedDataset();
  int saturated = 0;
  for (const SimulatedPose& pose : dataset->poses) {
    for (const auto& [view, image] : {std::pair{&pose.scene_left, &pose.left_image},
                                      std::pair{&pose.scene_right, &pose.right_image}}) {
      for (const SceneItem& item : view->items) {
        const bool saturating = (item.kind == SceneItemKind::kGlint && item.dn >= 400.0) ||
                                item.kind == SceneItemKind::kRimGlint;
        if (!saturating || !item.in_image) continue;
        // A spot of peak >= 400 DN over any background reaches 255 at its centre pixel.
        EXPECT_EQ(MaxAround(*image, item.uv_px, 1), 255) << item.uv_px.transpose();
        ++saturated;
      }
    }
  }
  // The first glint of every image is drawn >= 400 DN (6 images), and 3 rim glints.
  EXPECT_GE(saturated, 8);
}

TEST(ClutteredScene, ScrewHeadsAreBrightOnTheDarkPlateCorners) {
  SimulationOptions options = Cluttered(1, 1);
  options.render.read_noise_dn = 0.0;
  options.scene.glints = 0;
  options.scene.rim_glint_fraction = 0.0;
  options.scene.tool_features = 0;  // nothing in front of or near the plate but its screws
  const StatusOr<SimulatedDataset> dataset = Simulate(options);
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  const Cell& cell = dataset->cell;
  const double h = 0.5 * options.scene.plate_side_mm;
  const double a = h - options.scene.screw_inset_mm;
  for (const SimulatedPose& pose : dataset->poses) {
    SCOPED_TRACE(pose.id);
    const Rigid3 left_from_tool = cell.SensorFromTool(pose.gt_base_from_flange);
    for (int c = 0; c < 2; ++c) {
      const Camera& camera = c == 0 ? cell.rig.left : cell.rig.right;
      const Rigid3 camera_from_tool =
          c == 0 ? left_from_tool : cell.rig.right_from_left * left_from_tool;
      const cv::Mat& image = c == 0 ? pose.left_image : pose.right_image;
      const SceneView& view = c == 0 ? pose.scene_left : pose.scene_right;
      const auto pixel = [&](double x, double y) {
        const Eigen::Vector2d uv = *camera.Project(camera_from_tool * Eigen::Vector3d(x, y, 0));
        return static_cast<int>(image.at<uint8_t>(static_cast<int>(std::lround(uv.y())),
                                                  static_cast<int>(std::lround(uv.x()))));
      };
      std::vector<Eigen::Vector2d> screws;
      for (const SceneItem& item : view.items) {
        if (item.kind == SceneItemKind::kScrew) screws.push_back(item.uv_px);
      }
      ASSERT_EQ(screws.size(), 4u);
      for (const auto& [sx, sy] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
        // The screw's listed centre is the projection of its plate corner point...
        const Eigen::Vector2d corner =
            *camera.Project(camera_from_tool * Eigen::Vector3d(sx * a, sy * a, 0.0));
        double nearest = INFINITY;
        for (const Eigen::Vector2d& uv : screws) nearest = std::min(nearest, (uv - corner).norm());
        // ... up to the head's 0.8 mm height seen at <= 45 deg: < 0.8 mm * 15 px/mm.
        EXPECT_LT(nearest, 12.0);
        // The head's metal between its socket and its edge is bright; the plate between the
        // screw and the disk is dark.
        const double r_head = 0.5 * options.scene.screw_diameter_mm;
        EXPECT_GT(pixel(sx * (a + 0.7 * r_head), sy * a), 110) << sx << "," << sy;
        EXPECT_LT(pixel(sx * 0.5 * (a + 3.0), sy * 0.5 * (a + 3.0)), 45) << sx << "," << sy;
        // Outside the plate (2 mm beyond its corner): not the plate's level any more.
        EXPECT_GT(pixel(sx * (h + 2.0), sy * (h + 2.0)), 40) << sx << "," << sy;
      }
    }
  }
}

TEST(ClutteredScene, CableOccludesPartOfTheDiskInTheDeclaredPoses) {
  int with_cable = 0;
  for (const SimulatedPose& pose : SharedDataset().poses) {
    SCOPED_TRACE(pose.id);
    with_cable += pose.scene_cable;
    for (const SceneView* view : {&pose.scene_left, &pose.scene_right}) {
      if (pose.scene_cable) {
        EXPECT_GT(view->occluded_fraction, 0.0);
        EXPECT_LT(view->occluded_fraction, 1.0);
      } else {
        EXPECT_EQ(view->occluded_fraction, 0.0);
      }
    }
  }
  EXPECT_EQ(with_cable, 2);
}

TEST(ClutteredScene, SameOptionsSameBytesOtherSeedOtherScene) {
  // The first pose alone: the same draws as the first pose of the shared dataset, so the same
  // bytes; another seed, another scene.
  SimulationOptions options = SharedOptions();
  options.trajectory.num_translations = 1;
  options.trajectory.num_orientations = 0;
  const StatusOr<SimulatedDataset> a = Simulate(options);
  options.seed = 2;
  const StatusOr<SimulatedDataset> c = Simulate(options);
  ASSERT_TRUE(a.ok() && c.ok());
  const SimulatedPose& b = SharedDataset().poses.front();
  const auto same = [](const cv::Mat& x, const cv::Mat& y) {
    return x.size() == y.size() && cv::countNonZero(x != y) == 0;
  };
  EXPECT_TRUE(same(a->poses[0].left_image, b.left_image));
  EXPECT_TRUE(same(a->poses[0].right_image, b.right_image));
  EXPECT_FALSE(same(a->poses[0].left_image, c->poses[0].left_image));
  EXPECT_FALSE(same(a->poses[0].right_image, c->poses[0].right_image));
  ASSERT_EQ(a->poses[0].scene_left.items.size(), b.scene_left.items.size());
  for (size_t i = 0; i < b.scene_left.items.size(); ++i) {
    EXPECT_EQ(a->poses[0].scene_left.items[i].uv_px, b.scene_left.items[i].uv_px);
  }
  // The scene's streams leave the robot's and the ground truth alone.
  SimulationOptions clean = SharedOptions();
  clean.scene.kind = SceneKind::kClean;
  clean.render_images = false;
  const StatusOr<SimulatedDataset> d = Simulate(clean);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(b.gt_uv_left, d->poses[0].gt_uv_left);
  EXPECT_EQ(b.gt_base_from_flange.translation, d->poses[0].gt_base_from_flange.translation);
}

// The 10-90 % width, px, of the rising step in row v of the image, between columns u0 and u1.
double EdgeWidthPx(const cv::Mat& image, int v, int u0, int u1) {
  const uint8_t* row = image.ptr<uint8_t>(v);
  const double lo = row[u0], hi = row[u1];
  const auto crossing = [&](double level) {
    for (int u = u0; u < u1; ++u) {
      if (row[u] < level && row[u + 1] >= level) {
        return u + (level - row[u]) / static_cast<double>(row[u + 1] - row[u]);
      }
    }
    return std::numeric_limits<double>::quiet_NaN();
  };
  return crossing(lo + 0.9 * (hi - lo)) - crossing(lo + 0.1 * (hi - lo));
}

TEST(ClutteredScene, BackgroundEdgeWidensWithItsDistanceFromTheFocusPlane) {
  const StatusOr<Cell> cell = MakeCell(CellOptions());
  ASSERT_TRUE(cell.ok());
  RenderOptions render;  // no noise, no blur of its own
  SceneOptions scene;
  scene.kind = SceneKind::kCluttered;
  // A picture of vertical stripes 375 px wide, about as many pixels as the texture has texels.
  scene.background_image = cv::Mat(3000, 3000, CV_8UC1, cv::Scalar(50));
  for (int u = 375; u < 3000; u += 750) scene.background_image.colRange(u, u + 375).setTo(200);
  scene.background_features = 0;
  scene.plate_side_mm = 0.0;
  scene.tool_features = 0;
  scene.tool_body_diameter_mm = 0.0;
  scene.flange_diameter_mm = 0.0;
  scene.flange_bolts = 0;
  scene.glints = 0;
  scene.rim_glint_fraction = 0.0;
  scene.illumination_gradient = 0.0;
  scene.vignetting_exponent = 0.0;
  const Rigid3 left_from_tool = cell->SensorFromTool(cell->start_base_from_flange);
  const Rigid3 right_from_tool = cell->rig.right_from_left * left_from_tool;
  std::vector<double> widths;
  for (const double distance_mm : {120.0, 600.0}) {
    SCOPED_TRACE(distance_mm);
    scene.background_distance_mm = distance_mm;
    ClutteredScene cluttered(*cell, scene, render, 1);
    std::mt19937_64 rng(1);
    const ClutteredPose pose = cluttered.Render(left_from_tool, right_from_tool, rng);
    // Row 960 is far below the disk; the first rising edge well inside the image.
    const int v = 960;
    const uint8_t* row = pose.left_image.ptr<uint8_t>(v);
    int u_mid = -1;
    for (int u = 150; u < pose.left_image.cols - 150 && u_mid < 0; ++u) {
      if (row[u - 1] < 125 && row[u] >= 125) u_mid = u;
    }
    ASSERT_GT(u_mid, 0);
    const double width = EdgeWidthPx(pose.left_image, v, u_mid - 100, u_mid + 100);
    // The depth of the background plane along the ray of that pixel.
    const Eigen::Vector3d ray = *cell->rig.left.RayFromPixel(Eigen::Vector2d(u_mid, v));
    const Eigen::Vector3d b =
        (Eigen::Vector3d::UnitZ() +
         cell->rig.right_from_left.rotation.inverse() * Eigen::Vector3d::UnitZ())
            .normalized();
    const Eigen::Vector3d tcp = left_from_tool.translation;
    const double depth_mm = (b.dot(tcp) + distance_mm) / b.dot(ray) * ray.z();
    const double sigma = cluttered.DefocusSigmaPx(0, depth_mm);
    // Thin lens by hand: c = (f / N) f |z - zf| / (z (zf - f)) mm, fx / f px per mm, sigma c / 4.
    const double f = scene.focal_length_mm, zf = cluttered.FocusDepthMm(0);
    EXPECT_NEAR(zf, tcp.z(), 1e-9);
    EXPECT_NEAR(sigma,
                0.25 * cell->rig.left.fx / f * (f / scene.f_number) * f * (depth_mm - zf) /
                    (depth_mm * (zf - f)),
                1e-9);
    // The measured width within 8 % (the levels 10 % apart, bilinear sampling, the step's
    // slight slant in the image).
    EXPECT_NEAR(width, kEdgeWidthPerSigma * sigma, 0.08 * kEdgeWidthPerSigma * sigma);
    widths.push_back(width);
  }
  ASSERT_EQ(widths.size(), 2u);
  EXPECT_LT(1.5 * widths[0], widths[1]);
}

}  // namespace
}  // namespace tcpcal
