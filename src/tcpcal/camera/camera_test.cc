#include "tcpcal/camera/camera.h"
#include "tcpcal/camera/stereo_rig.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

namespace tcpcal {
namespace {

// The paper's left camera (Liu et al. 2015, section 3.1), BFLY-PGE-13E4M 1280x1024.
Camera PaperLeftCamera() { return StereoRigPreset("paper-2015").value().left; }

// A wide-angle lens with every coefficient non-zero, so that each term of the model (k3
// included) is exercised with a weight that a wrong derivative could not hide.
Camera StrongDistortionCamera() {
  Camera c;
  c.width = 1280;
  c.height = 1024;
  c.fx = 1000.0;
  c.fy = 1010.0;
  c.cx = 630.0;
  c.cy = 500.0;
  c.dist << -0.28, 0.09, 0.0012, -0.0008, -0.015;
  return c;
}

// Pixels on a 100 x 100 grid spanning the whole image, corners and edges included.
std::vector<Eigen::Vector2d> PixelGrid(const Camera& c, int n = 100) {
  std::vector<Eigen::Vector2d> pixels;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      pixels.emplace_back(-0.5 + c.width * i / (n - 1.0), -0.5 + c.height * j / (n - 1.0));
    }
  }
  return pixels;
}

cv::Mat CvK(const Camera& c) {
  cv::Mat k(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) k.at<double>(r, col) = c.K()(r, col);
  return k;
}

cv::Mat CvD(const Camera& c) {
  cv::Mat d(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) d.at<double>(0, i) = c.dist[i];
  return d;
}

// Central differences with step h: truncation error O(h^2 f'''), round-off O(eps f / h).
constexpr double kNumericStep = 1e-6;

TEST(CameraTest, ParamsRoundTripAndK) {
  Camera c = StrongDistortionCamera();
  Camera::Params params = c.GetParams();
  EXPECT_EQ(params[0], c.fx);
  EXPECT_EQ(params[3], c.cy);
  EXPECT_EQ(params[8], c.dist[4]);
  params[4] = -0.5;
  c.SetParams(params);
  EXPECT_EQ(c.dist[0], -0.5);
  EXPECT_EQ(c.GetParams(), params);
  const Eigen::Vector3d p(10.0, -20.0, 300.0);
  const Eigen::Vector3d kp = c.K() * p;
  Camera pinhole = c;
  pinhole.dist.setZero();
  EXPECT_LT((kp.head<2>() / kp.z() - *pinhole.Project(p)).norm(), 1e-12);
}

TEST(CameraTest, ProjectMatchesOpenCvOverTheWholeImage) {
  for (const Camera& c : {PaperLeftCamera(), StrongDistortionCamera()}) {
    std::vector<cv::Point3d> points;
    std::vector<Eigen::Vector3d> eigen_points;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> depth_mm(50.0, 2000.0);
    for (const Eigen::Vector2d& uv : PixelGrid(c)) {
      const StatusOr<Eigen::Vector2d> xn = c.Undistort(uv);
      ASSERT_TRUE(xn.ok()) << xn.status().ToString();
      const Eigen::Vector3d p = depth_mm(rng) * Eigen::Vector3d(xn->x(), xn->y(), 1.0);
      eigen_points.push_back(p);
      points.emplace_back(p.x(), p.y(), p.z());
    }
    ASSERT_EQ(points.size(), 10000u);
    std::vector<cv::Point2d> cv_pixels;
    cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), CvK(c), CvD(c), cv_pixels);
    double max_error_px = 0.0;
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d uv = *c.Project(eigen_points[i]);
      max_error_px =
          std::max(max_error_px, (uv - Eigen::Vector2d(cv_pixels[i].x, cv_pixels[i].y)).norm());
    }
    EXPECT_LE(max_error_px, 1e-6);
  }
}

TEST(CameraTest, UndistortMatchesOpenCvOverTheWholeImage) {
  for (const Camera& c : {PaperLeftCamera(), StrongDistortionCamera()}) {
    const std::vector<Eigen::Vector2d> pixels = PixelGrid(c);
    std::vector<cv::Point2d> cv_in;
    for (const Eigen::Vector2d& uv : pixels) cv_in.emplace_back(uv.x(), uv.y());
    // OpenCV's default is 5 fixed-point iterations: not converged in general (measured: 3e-9 px
    // at the corners of the paper's lens, but ~1 px for the wide-angle one). 500 iterations
    // make it a fair reference (measured: ~5e-13 px after re-projection for both).
    std::vector<cv::Point2d> cv_out;
    cv::undistortPoints(cv_in, cv_out, CvK(c), CvD(c), cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT, 500, 0.0));
    double max_opencv_reprojection_px = 0.0, max_ours_reprojection_px = 0.0,
           max_difference_px = 0.0;
    for (size_t i = 0; i < pixels.size(); ++i) {
      const StatusOr<Eigen::Vector2d> xn = c.Undistort(pixels[i]);
      ASSERT_TRUE(xn.ok()) << xn.status().ToString();
      const Eigen::Vector2d cv_xn(cv_out[i].x, cv_out[i].y);
      // OpenCV's answer is compared after re-projection: that is the pixel-space statement.
      max_opencv_reprojection_px =
          std::max(max_opencv_reprojection_px,
                   (*c.Project(Eigen::Vector3d(cv_xn.x(), cv_xn.y(), 1.0)) - pixels[i]).norm());
      max_ours_reprojection_px =
          std::max(max_ours_reprojection_px,
                   (*c.Project(Eigen::Vector3d(xn->x(), xn->y(), 1.0)) - pixels[i]).norm());
      max_difference_px = std::max(max_difference_px, std::hypot(c.fx * (xn->x() - cv_xn.x()),
                                                                 c.fy * (xn->y() - cv_xn.y())));
    }
    EXPECT_LE(max_opencv_reprojection_px, 1e-6);
    EXPECT_LE(max_ours_reprojection_px, 1e-9);
    EXPECT_LE(max_difference_px, 1e-6);
  }
}

TEST(CameraTest, TemplatedProjectionAgreesWithProject) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Camera& c : {PaperLeftCamera(), StrongDistortionCamera()}) {
    const Camera::Params params = c.GetParams();
    for (int i = 0; i < 1000; ++i) {
      const Eigen::Vector3d p(300.0 * u(rng), 300.0 * u(rng), 500.0 + 400.0 * u(rng));
      Eigen::Vector2d uv;
      ProjectPinholeBrown(params.data(), p.data(), uv.data());
      EXPECT_LT((uv - *c.Project(p)).norm(), 1e-9);
    }
  }
}

TEST(CameraTest, DistortJacobianMatchesNumericalDerivative) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (const Camera& c : {PaperLeftCamera(), StrongDistortionCamera()}) {
    for (int i = 0; i < 1000; ++i) {
      const Eigen::Vector2d xn(u(rng), u(rng));
      Eigen::Matrix2d analytic;
      c.Distort(xn, &analytic);
      Eigen::Matrix2d numeric;
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector2d h = kNumericStep * Eigen::Vector2d::Unit(k);
        numeric.col(k) = (c.Distort(xn + h) - c.Distort(xn - h)) / (2.0 * kNumericStep);
      }
      EXPECT_LT((analytic - numeric).norm(), 1e-8) << "xn=" << xn.transpose();
    }
  }
}

TEST(CameraTest, DistortionJacobianPxMatchesNumericalDerivative) {
  const Camera camera = StrongDistortionCamera();
  // The distorted pixel of an undistorted one: K * Distort(K^-1 * uv).
  const auto distorted_px = [&](const Eigen::Vector2d& uv) {
    const Eigen::Vector2d xn((uv.x() - camera.cx) / camera.fx, (uv.y() - camera.cy) / camera.fy);
    const Eigen::Vector2d xd = camera.Distort(xn);
    return Eigen::Vector2d(camera.fx * xd.x() + camera.cx, camera.fy * xd.y() + camera.cy);
  };
  for (const Eigen::Vector2d& uv :
       {Eigen::Vector2d(640, 512), Eigen::Vector2d(100, 900), Eigen::Vector2d(1200, 80)}) {
    constexpr double kStepPx = 1e-3;
    Eigen::Matrix2d numeric;
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d d = Eigen::Vector2d::Unit(k) * kStepPx;
      numeric.col(k) = (distorted_px(uv + d) - distorted_px(uv - d)) / (2 * kStepPx);
    }
    EXPECT_LT((camera.DistortionJacobianPx(uv) - numeric).cwiseAbs().maxCoeff(), 1e-7)
        << "at " << uv.transpose();
  }
}

TEST(CameraTest, ProjectJacobiansMatchNumericalDerivatives) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Camera& c : {PaperLeftCamera(), StrongDistortionCamera()}) {
    for (int i = 0; i < 500; ++i) {
      const Eigen::Vector3d p(200.0 * u(rng), 160.0 * u(rng), 600.0 + 300.0 * u(rng));
      Eigen::Matrix<double, 2, 3> duv_dp;
      Eigen::Matrix<double, 2, Camera::kNumParams> duv_dparams;
      const Eigen::Vector2d uv = *c.Project(p, &duv_dp, &duv_dparams);
      EXPECT_LT((uv - *c.Project(p)).norm(), 1e-12);  // outputs do not change the value

      // Point: a step of 1e-3 mm at ~600 mm depth is a relative step of ~1e-6.
      Eigen::Matrix<double, 2, 3> numeric_dp;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d h = 1e-3 * Eigen::Vector3d::Unit(k);
        numeric_dp.col(k) = (*c.Project(p + h) - *c.Project(p - h)) / 2e-3;
      }
      EXPECT_LT((duv_dp - numeric_dp).norm(), 1e-6 * duv_dp.norm()) << "p=" << p.transpose();

      Eigen::Matrix<double, 2, Camera::kNumParams> numeric_dparams;
      for (int k = 0; k < Camera::kNumParams; ++k) {
        Camera plus = c, minus = c;
        Camera::Params params = c.GetParams();
        params[k] += kNumericStep;
        plus.SetParams(params);
        params[k] -= 2.0 * kNumericStep;
        minus.SetParams(params);
        numeric_dparams.col(k) = (*plus.Project(p) - *minus.Project(p)) / (2.0 * kNumericStep);
      }
      for (int k = 0; k < Camera::kNumParams; ++k) {
        EXPECT_LT((duv_dparams.col(k) - numeric_dparams.col(k)).norm(),
                  1e-6 * (1.0 + duv_dparams.col(k).norm()))
            << "param " << k << " p=" << p.transpose();
      }
    }
  }
}

TEST(CameraTest, ProjectRejectsPointsBehindTheCamera) {
  const Camera c = PaperLeftCamera();
  EXPECT_FALSE(c.Project(Eigen::Vector3d(0, 0, 0)).has_value());
  EXPECT_FALSE(c.Project(Eigen::Vector3d(1, 2, -100)).has_value());
  EXPECT_TRUE(c.Project(Eigen::Vector3d(1, 2, 1e-3)).has_value());
}

TEST(CameraTest, UndistortRoundTripsAndRaysPointThroughThePixel) {
  const Camera c = StrongDistortionCamera();
  for (const Eigen::Vector2d& uv : PixelGrid(c, 30)) {
    const StatusOr<Eigen::Vector3d> ray = c.RayFromPixel(uv);
    ASSERT_TRUE(ray.ok()) << ray.status().ToString();
    EXPECT_NEAR(ray->norm(), 1.0, 1e-14);
    EXPECT_GT(ray->z(), 0.0);
    EXPECT_LT((*c.Project(250.0 * *ray) - uv).norm(), 1e-9);
  }
}

TEST(CameraTest, UndistortReportsNotConvergedWhereThePolynomialFoldsBack) {
  // r_d = r (1 + k1 r^2 + k2 r^4) with k1 = -0.1, k2 = -0.23 peaks at r_d ~ 0.7: a distorted
  // radius of 1.0 has no preimage at all.
  Camera c = PaperLeftCamera();
  c.dist << -0.098341, -0.230219, 0.0, 0.0, 0.0;
  const Eigen::Vector2d far_out(c.cx + 1.0 * c.fx, c.cy);
  const StatusOr<Eigen::Vector2d> xn = c.Undistort(far_out);
  ASSERT_FALSE(xn.ok());
  EXPECT_EQ(xn.status().code(), StatusCode::kNotConverged);
  EXPECT_NE(xn.status().message().find("did not converge"), std::string::npos);
  // The same camera undistorts its whole image.
  for (const Eigen::Vector2d& uv : PixelGrid(c, 20)) EXPECT_TRUE(c.Undistort(uv).ok());
  // A too-tight iteration budget is reported the same way, not returned as an answer.
  UndistortOptions one_step;
  one_step.max_iterations = 1;
  const StatusOr<Eigen::Vector2d> corner = c.Undistort(Eigen::Vector2d(-0.5, -0.5), one_step);
  ASSERT_FALSE(corner.ok());
  EXPECT_EQ(corner.status().code(), StatusCode::kNotConverged);
}

TEST(CameraTest, IsInImageUsesPixelCentreConvention) {
  const Camera c = PaperLeftCamera();
  EXPECT_TRUE(c.IsInImage(Eigen::Vector2d(0, 0)));
  EXPECT_TRUE(c.IsInImage(Eigen::Vector2d(-0.5, -0.5)));
  EXPECT_TRUE(c.IsInImage(Eigen::Vector2d(1279.5, 1023.5)));
  EXPECT_FALSE(c.IsInImage(Eigen::Vector2d(1279.6, 500)));
  EXPECT_FALSE(c.IsInImage(Eigen::Vector2d(500, -0.6)));
  EXPECT_FALSE(c.IsInImage(Eigen::Vector2d(5, 500), 10.0));
  EXPECT_TRUE(c.IsInImage(Eigen::Vector2d(15, 500), 10.0));
}

TEST(CameraDeathTest, InvalidOptionsAbort) {
  const Camera c = PaperLeftCamera();
  UndistortOptions bad;
  bad.tolerance_px = -1.0;
  EXPECT_DEATH((void)c.Undistort(Eigen::Vector2d(1, 1), bad), "tolerance_px");
  Camera no_size = c;
  no_size.width = 0;
  EXPECT_DEATH((void)no_size.IsInImage(Eigen::Vector2d(1, 1)), "image size");
}

}  // namespace
}  // namespace tcpcal
