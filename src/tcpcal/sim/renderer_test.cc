#include "tcpcal/sim/renderer.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/util/units.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace tcpcal {
namespace {

// The paper's left camera (Liu et al. 2015, section 3.1): BFLY-PGE-13E4M, 12 mm lens.
Camera PaperLeftCamera() { return StereoRigPreset("paper-2015").value().left; }

// The same camera without distortion, principal point off the pixel grid on purpose.
Camera PinholeCamera(int width = 1280, int height = 1024) {
  Camera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = 2370.0;
  camera.fy = 2370.0;
  camera.cx = 0.5 * width + 0.3127;
  camera.cy = 0.5 * height - 0.2361;
  return camera;
}

// A disk (or sphere) whose tool z axis points back at the camera: the disk's front faces it.
TargetInCamera FacingView(const Eigen::Vector3d& center_in_camera, double diameter_mm = 6.0,
                          TargetType type = TargetType::kDisk) {
  TargetInCamera view;
  view.target.type = type;
  view.target.diameter_mm = diameter_mm;
  view.camera_from_tool = Rigid3::FromRotationVector(Eigen::Vector3d(M_PI, 0, 0), center_in_camera);
  return view;
}

struct Moments {
  double area_px2 = 0.0;  // sum of the coverage (I - bg) / (fg - bg)
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();
};

Moments CoverageMoments(const cv::Mat& image, const RenderOptions& options) {
  Moments m;
  const double scale = 1.0 / (options.foreground_dn - options.background_dn);
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      const double w = (image.at<uint8_t>(v, u) - options.background_dn) * scale;
      m.area_px2 += w;
      m.centroid_px += w * Eigen::Vector2d(u, v);
    }
  }
  m.centroid_px /= m.area_px2;
  return m;
}

// Area of the ellipse x^T C x = 0 (C symmetric 3x3, homogeneous pixels):
// pi |det C| / det(C_2x2)^(3/2). Invariant to the scale of C.
double EllipseAreaFromConic(const Eigen::Matrix3d& c) {
  return M_PI * std::abs(c.determinant()) / std::pow(c.topLeftCorner<2, 2>().determinant(), 1.5);
}

Eigen::Vector2d EllipseCenterFromConic(const Eigen::Matrix3d& c) {
  return -c.topLeftCorner<2, 2>().inverse() * c.topRightCorner<2, 1>();
}

// Image conic of a disk (centre, in-plane orthonormal e1, e2, radius) through a distortion-free
// camera: the homography H = K [e1 e2 c] maps disk-plane (x, y, 1) to pixels, so the circle
// diag(1, 1, -r^2) becomes H^-T diag(1, 1, -r^2) H^-1.
Eigen::Matrix3d DiskImageConic(const Camera& camera, const Eigen::Vector3d& center,
                               const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, double r) {
  Eigen::Matrix3d h;
  h << e1, e2, center;
  h = camera.K() * h;
  const Eigen::Matrix3d h_inv = h.inverse();
  return h_inv.transpose() * Eigen::Vector3d(1, 1, -r * r).asDiagonal() * h_inv;
}

TEST(RendererTest, FrontoParallelDiskAreaAndCentroidMatchAnalytic) {
  const Camera camera = PinholeCamera();
  const Eigen::Vector3d center(1.234, -0.777, 165.0);
  const RenderOptions options;
  std::mt19937_64 rng(1);
  const cv::Mat image = RenderMarkers(camera, {FacingView(center)}, options, rng);
  ASSERT_EQ(image.type(), CV_8UC1);
  ASSERT_EQ(image.cols, 1280);
  ASSERT_EQ(image.rows, 1024);

  const Moments m = CoverageMoments(image, options);
  // Fronto-parallel through a pinhole: a circle of radius f r / z about the centre's projection.
  const double radius_px = camera.fx * 3.0 / center.z();
  const double gt_area_px2 = M_PI * radius_px * radius_px;
  EXPECT_NEAR(m.area_px2, gt_area_px2, 1e-3 * gt_area_px2);
  const Eigen::Vector2d gt_center_px = *camera.Project(center);
  EXPECT_LT((m.centroid_px - gt_center_px).norm(), 0.005);
}

TEST(RendererTest, TiltedDiskMatchesProjectedConic) {
  const Camera camera = PinholeCamera();
  TargetInCamera view = FacingView(Eigen::Vector3d(-8.0, 5.0, 170.0));
  // Tilt the disk by 35 degrees about an oblique axis in its plane.
  view.camera_from_tool.rotation = view.camera_from_tool.rotation *
                                   Eigen::Quaterniond(Eigen::AngleAxisd(
                                       35.0 * kDegToRad, Eigen::Vector3d(1, 2, 0).normalized()));
  const RenderOptions options;
  std::mt19937_64 rng(2);
  const cv::Mat image = RenderMarkers(camera, {view}, options, rng);
  const Moments m = CoverageMoments(image, options);

  const Eigen::Matrix3d r = view.camera_from_tool.RotationMatrix();
  const Eigen::Matrix3d conic =
      DiskImageConic(camera, view.camera_from_tool.translation, r.col(0), r.col(1), 3.0);
  const double gt_area_px2 = EllipseAreaFromConic(conic);
  EXPECT_NEAR(m.area_px2, gt_area_px2, 1e-3 * gt_area_px2);
  // The centroid is the ellipse's centre, which is not the projection of the disk's centre
  // (perspective eccentricity, about 0.4 px here): the renderer must show the physics.
  const Eigen::Vector2d ellipse_center = EllipseCenterFromConic(conic);
  const Eigen::Vector2d projected_center = *camera.Project(view.camera_from_tool.translation);
  EXPECT_LT((m.centroid_px - ellipse_center).norm(), 0.005);
  EXPECT_GT((ellipse_center - projected_center).norm(), 0.1);
}

TEST(RendererTest, SphereSilhouetteMatchesTangentCone) {
  const Camera camera = PinholeCamera();
  const Eigen::Vector3d c(20.0, -12.0, 170.0);
  const double radius_mm = 5.0;
  const RenderOptions options;
  std::mt19937_64 rng(3);
  const cv::Mat image =
      RenderMarkers(camera, {FacingView(c, 2.0 * radius_mm, TargetType::kSphere)}, options, rng);
  const Moments m = CoverageMoments(image, options);
  // Rays x inside the tangent cone satisfy (x.c)^2 >= (|c|^2 - R^2)|x|^2: the cone
  // Q = c c^T - (|c|^2 - R^2) I, whose image is the conic K^-T Q K^-1.
  const Eigen::Matrix3d q =
      c * c.transpose() - (c.squaredNorm() - radius_mm * radius_mm) * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d k_inv = camera.K().inverse();
  const Eigen::Matrix3d conic = k_inv.transpose() * q * k_inv;
  const double gt_area_px2 = EllipseAreaFromConic(conic);
  EXPECT_NEAR(m.area_px2, gt_area_px2, 1e-3 * gt_area_px2);
  EXPECT_LT((m.centroid_px - EllipseCenterFromConic(conic)).norm(), 0.005);
}

// The image moments of a disk through the full lens model, by integrating over the disk instead
// of over pixels: area = integral |det J| dA, centroid = integral uv |det J| dA / area, where J is
// the 2x2 Jacobian of disk-plane coordinates -> pixels (Camera::Project's duv_dp times the
// plane's basis). Midpoint rule in radius, trapezoid (spectrally accurate) in angle. It shares
// only the forward projection with the renderer.
Moments DiskMomentsByIntegration(const Camera& camera, const Eigen::Vector3d& center,
                                 const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                                 double radius_mm) {
  constexpr int kRadial = 200, kAngular = 360;
  Moments m;
  Eigen::Matrix<double, 3, 2> basis;
  basis << e1, e2;
  for (int i = 0; i < kRadial; ++i) {
    const double rho = (i + 0.5) / kRadial * radius_mm;
    for (int k = 0; k < kAngular; ++k) {
      const double theta = 2.0 * M_PI * k / kAngular;
      const Eigen::Vector3d p = center + rho * (std::cos(theta) * e1 + std::sin(theta) * e2);
      Eigen::Matrix<double, 2, 3> duv_dp;
      const Eigen::Vector2d uv = *camera.Project(p, &duv_dp);
      const double w = std::abs((duv_dp * basis).determinant()) * rho;
      m.area_px2 += w;
      m.centroid_px += w * uv;
    }
  }
  m.centroid_px /= m.area_px2;
  m.area_px2 *= (radius_mm / kRadial) * (2.0 * M_PI / kAngular);
  return m;
}

TEST(RendererTest, LensDistortionMovesTheCentroidByThePhysicalAmount) {
  const Camera camera = PaperLeftCamera();
  // Towards the image corner, where the distortion's curvature is largest.
  const Eigen::Vector3d center(0.22 * 165.0, 0.17 * 165.0, 165.0);
  const TargetInCamera view = FacingView(center);
  const RenderOptions options;
  std::mt19937_64 rng(4);
  const cv::Mat image = RenderMarkers(camera, {view}, options, rng);
  const Moments m = CoverageMoments(image, options);

  const Moments gt = DiskMomentsByIntegration(camera, center, Eigen::Vector3d::UnitX(),
                                              Eigen::Vector3d::UnitY(), 3.0);
  EXPECT_NEAR(m.area_px2, gt.area_px2, 1e-3 * gt.area_px2);
  EXPECT_LT((m.centroid_px - gt.centroid_px).norm(), 0.002);
  // The shift itself: small (the acceptance says up to about 0.03 px) but clearly not zero.
  const double shift_px = (gt.centroid_px - *camera.Project(center)).norm();
  EXPECT_GT(shift_px, 0.005);
  EXPECT_LT(shift_px, 0.06);

  // Brute force over the same pixels: every pixel of the bounding box super-sampled 16 x 16 with
  // the same ray model, no edge classification. Catches any edge pixel the renderer missed.
  double area = 0.0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  const Eigen::Vector2d c_px = *camera.Project(center);
  constexpr int kFine = 16;
  for (int v = static_cast<int>(c_px.y()) - 50; v <= static_cast<int>(c_px.y()) + 50; ++v) {
    for (int u = static_cast<int>(c_px.x()) - 50; u <= static_cast<int>(c_px.x()) + 50; ++u) {
      int hits = 0;
      for (int j = 0; j < kFine; ++j) {
        for (int i = 0; i < kFine; ++i) {
          const Eigen::Vector3d ray =
              *camera.RayFromPixel({u + (i + 0.5) / kFine - 0.5, v + (j + 0.5) / kFine - 0.5});
          const Eigen::Vector3d p = ray * (center.z() / ray.z());
          if ((p - center).squaredNorm() <= 9.0) ++hits;
        }
      }
      const double w = static_cast<double>(hits) / (kFine * kFine);
      area += w;
      sum += w * Eigen::Vector2d(u, v);
    }
  }
  EXPECT_NEAR(m.area_px2, area, 1e-3 * area);
  EXPECT_LT((m.centroid_px - sum / area).norm(), 0.002);
}

TEST(RendererTest, DarkOnLightTarget) {
  const Camera camera = PinholeCamera(640, 480);
  const Eigen::Vector3d center(0.3, 0.1, 200.0);
  RenderOptions options;
  options.background_dn = 235.0;
  options.foreground_dn = 20.0;
  std::mt19937_64 rng(5);
  const cv::Mat image = RenderMarkers(camera, {FacingView(center)}, options, rng);
  EXPECT_EQ(image.at<uint8_t>(0, 0), 235);
  const Eigen::Vector2d c_px = *camera.Project(center);
  EXPECT_EQ(image.at<uint8_t>(static_cast<int>(c_px.y()), static_cast<int>(c_px.x())), 20);
  const Moments m = CoverageMoments(image, options);
  const double radius_px = camera.fx * 3.0 / center.z();
  EXPECT_NEAR(m.area_px2, M_PI * radius_px * radius_px, 1e-3 * M_PI * radius_px * radius_px);
  EXPECT_LT((m.centroid_px - c_px).norm(), 0.005);
}

TEST(RendererTest, BlurConservesIntensityAndCentroid) {
  const Camera camera = PaperLeftCamera();
  const std::vector<TargetInCamera> views = {FacingView(Eigen::Vector3d(5.0, -3.0, 165.0))};
  RenderOptions options;
  std::mt19937_64 rng(6);
  const cv::Mat sharp = RenderMarkers(camera, views, options, rng);
  options.blur_sigma_px = 1.5;
  const cv::Mat blurred = RenderMarkers(camera, views, options, rng);
  const Moments m_sharp = CoverageMoments(sharp, options);
  const Moments m_blurred = CoverageMoments(blurred, options);
  EXPECT_NEAR(m_blurred.area_px2, m_sharp.area_px2, 5e-4 * m_sharp.area_px2);
  EXPECT_LT((m_blurred.centroid_px - m_sharp.centroid_px).norm(), 0.005);
  // The blur did happen: the edge is spread over about a sigma, so the images differ by about
  // (fg - bg) * sigma * 0.8 (the mean |step - blurred step|) per pixel of the circumference.
  const double circumference_px = 2.0 * std::sqrt(M_PI * m_sharp.area_px2);
  EXPECT_GT(cv::norm(sharp, blurred, cv::NORM_L1), 0.5 * 218.0 * circumference_px);
}

TEST(RendererTest, BlurIsExactAtTheImageBorder) {
  // A disk cut by the left image edge: the canvas border must hold the scene, so the blurred
  // image equals the blur of a wider rendering cropped (up to rounding).
  Camera camera = PinholeCamera(400, 300);
  const Eigen::Vector3d center(-(camera.cx + 10.0) / camera.fx * 165.0, 0.0, 165.0);
  RenderOptions options;
  options.blur_sigma_px = 2.0;
  std::mt19937_64 rng(7);
  const cv::Mat image = RenderMarkers(camera, {FacingView(center)}, options, rng);
  Camera wide = camera;
  wide.width += 100;
  wide.cx += 100.0;
  const cv::Mat wide_image = RenderMarkers(wide, {FacingView(center)}, options, rng);
  cv::Mat diff;
  cv::absdiff(image, wide_image(cv::Rect(100, 0, camera.width, camera.height)), diff);
  double max_diff = 0.0;
  cv::minMaxLoc(diff, nullptr, &max_diff);
  EXPECT_LE(max_diff, 1.0);  // rounding of values that differ by float noise
  EXPECT_GT(cv::sum(image)[0], cv::sum(cv::Mat(image.size(), CV_8UC1, cv::Scalar(12)))[0]);
}

TEST(RendererTest, ReadNoiseSigmaMatchesStatistically) {
  const Camera camera = PinholeCamera(640, 480);
  RenderOptions options;
  options.read_noise_dn = 2.0;
  std::mt19937_64 rng(8);
  const cv::Mat image = RenderMarkers(camera, {}, options, rng);
  cv::Scalar mean, stddev;
  cv::meanStdDev(image, mean, stddev);
  // Rounding adds a uniform error of variance 1/12 (Sheppard). Standard error of the sample
  // sigma over 307,200 pixels: sigma / sqrt(2 N) = 0.0026 DN; allow ~6 of them.
  EXPECT_NEAR(stddev[0], std::sqrt(4.0 + 1.0 / 12.0), 0.015);
  EXPECT_NEAR(mean[0], options.background_dn, 0.02);
}

TEST(RendererTest, ShotNoiseVarianceIsSignalOverGain) {
  const Camera camera = PinholeCamera(640, 480);
  RenderOptions options;
  options.background_dn = 100.0;  // 400 electrons: variance 100 / 4 = 25 DN^2
  options.foreground_dn = 150.0;  // 600 electrons: variance 37.5 DN^2
  options.shot_noise = true;
  options.electrons_per_dn = 4.0;
  std::mt19937_64 rng(9);
  // A disk 356 px across in the middle: background and target levels both get their own draws.
  const Eigen::Vector3d center(0.0, 0.0, 200.0);
  const cv::Mat image = RenderMarkers(camera, {FacingView(center, 30.0)}, options, rng);
  const Eigen::Vector2d c_px = *camera.Project(center);
  cv::Mat inside = cv::Mat::zeros(image.size(), CV_8UC1);
  cv::circle(inside, cv::Point(static_cast<int>(c_px.x()), static_cast<int>(c_px.y())), 150,
             cv::Scalar(255), cv::FILLED);
  cv::Mat outside = cv::Mat::zeros(image.size(), CV_8UC1);
  cv::circle(outside, cv::Point(static_cast<int>(c_px.x()), static_cast<int>(c_px.y())), 200,
             cv::Scalar(255), cv::FILLED);
  cv::bitwise_not(outside, outside);
  cv::Scalar mean, stddev;
  // Standard errors of the sample sigma: 5 / sqrt(2 * 70,000) = 0.013 DN (inside),
  // 5 / sqrt(2 * 180,000) = 0.008 DN (outside); allow ~5 of them. Rounding adds 1/12 DN^2.
  cv::meanStdDev(image, mean, stddev, inside);
  EXPECT_NEAR(stddev[0], std::sqrt(37.5 + 1.0 / 12.0), 0.07);
  EXPECT_NEAR(mean[0], 150.0, 0.1);
  cv::meanStdDev(image, mean, stddev, outside);
  EXPECT_NEAR(stddev[0], std::sqrt(25.0 + 1.0 / 12.0), 0.04);
  EXPECT_NEAR(mean[0], 100.0, 0.06);
}

TEST(RendererTest, SameSeedSameImage) {
  const Camera camera = PaperLeftCamera();
  const std::vector<TargetInCamera> views = {FacingView(Eigen::Vector3d(1.0, 2.0, 165.0))};
  RenderOptions options;
  options.blur_sigma_px = 0.7;
  options.read_noise_dn = 2.0;
  options.shot_noise = true;
  std::mt19937_64 rng_a(42), rng_b(42), rng_c(43);
  const cv::Mat a = RenderMarkers(camera, views, options, rng_a);
  const cv::Mat b = RenderMarkers(camera, views, options, rng_b);
  const cv::Mat c = RenderMarkers(camera, views, options, rng_c);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
}

TEST(RendererTest, DiskSeenFromBehindOrBehindTheCameraIsNotDrawn) {
  const Camera camera = PinholeCamera(640, 480);
  const RenderOptions options;
  std::mt19937_64 rng(10);
  TargetInCamera back = FacingView(Eigen::Vector3d(0, 0, 165.0));
  back.camera_from_tool.rotation = Eigen::Quaterniond::Identity();  // normal away from camera
  const TargetInCamera behind = FacingView(Eigen::Vector3d(0, 0, -165.0), 6.0, TargetType::kSphere);
  const cv::Mat image = RenderMarkers(camera, {back, behind}, options, rng);
  double min_dn = 0.0, max_dn = 0.0;
  cv::minMaxLoc(image, &min_dn, &max_dn);
  EXPECT_EQ(min_dn, options.background_dn);
  EXPECT_EQ(max_dn, options.background_dn);
}

TEST(RendererTest, NearestMarkerOccludes) {
  // All markers share one level, so occlusion shows as the union of the two silhouettes: a
  // sphere in front of a disk, overlapping it in the image.
  const Camera camera = PinholeCamera();
  const RenderOptions options;
  std::mt19937_64 rng(11);
  const Eigen::Vector3d disk_center(0.0, 0.0, 200.0), sphere_center(1.5, 0.0, 150.0);
  const cv::Mat both = RenderMarkers(
      camera, {FacingView(disk_center), FacingView(sphere_center, 3.0, TargetType::kSphere)},
      options, rng);
  const cv::Mat disk = RenderMarkers(camera, {FacingView(disk_center)}, options, rng);
  const cv::Mat sphere =
      RenderMarkers(camera, {FacingView(sphere_center, 3.0, TargetType::kSphere)}, options, rng);
  cv::Mat union_image;
  cv::max(disk, sphere, union_image);
  // max() of two coverages is the union's coverage except in the few pixels both edges cross.
  const double a_both = CoverageMoments(both, options).area_px2;
  const double a_union = CoverageMoments(union_image, options).area_px2;
  EXPECT_NEAR(a_both, a_union, 2e-3 * a_union);
  EXPECT_LT(a_both, CoverageMoments(disk, options).area_px2 +
                        CoverageMoments(sphere, options).area_px2 - 100.0);
}

}  // namespace
}  // namespace tcpcal
