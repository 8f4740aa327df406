// One camera: pinhole + Brown-Conrady distortion (k1, k2, p1, p2, k3), identical to OpenCV's
// cv::projectPoints model (docs/conventions.md has the equations). Pixel coordinates follow
// OpenCV: integer coordinates are pixel centres. Points are in the camera frame, in mm.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "tcpcal/util/status.h"

namespace tcpcal {

struct UndistortOptions {
  // Fixed-point iterations of OpenCV's scheme, then Gauss-Newton polish.
  int max_iterations = 50;
  // Converged when the re-distorted point is within this of the input, in pixels.
  double tolerance_px = 1e-10;
  void Check() const;
};

class Camera {
 public:
  // Parameter vector order for Jacobians and solvers: fx fy cx cy k1 k2 p1 p2 k3.
  static constexpr int kNumParams = 9;
  using Params = Eigen::Matrix<double, kNumParams, 1>;

  int width = 0;              // px; 0 = unknown (e.g. a rig file without image size)
  int height = 0;             // px
  double fx = 1.0, fy = 1.0;  // focal lengths, px
  double cx = 0.0, cy = 0.0;  // principal point, px
  // k1, k2, p1, p2, k3 (OpenCV's D vector order).
  Eigen::Matrix<double, 5, 1> dist = Eigen::Matrix<double, 5, 1>::Zero();

  Params GetParams() const;
  void SetParams(const Params& params);
  Eigen::Matrix3d K() const;

  // Distort normalised undistorted coordinates xn = (x/z, y/z) into normalised distorted ones.
  Eigen::Vector2d Distort(const Eigen::Vector2d& xn, Eigen::Matrix2d* dxd_dxn = nullptr) const;

  // d(distorted pixel) / d(undistorted pixel) at an undistorted pixel (the pixel an ideal
  // pinhole camera with this K would see): maps a covariance estimated in undistorted image
  // coordinates (a conic fitted to undistorted edge points) into the image. 2x2.
  Eigen::Matrix2d DistortionJacobianPx(const Eigen::Vector2d& undistorted_px) const;

  // Pixel of a point in the camera frame. nullopt when z <= 0 (behind or on the camera plane).
  // duv_dp: 2x3 derivative w.r.t. the point; duv_dparams: 2x9 w.r.t. GetParams().
  std::optional<Eigen::Vector2d> Project(
      const Eigen::Vector3d& p_in_cam, Eigen::Matrix<double, 2, 3>* duv_dp = nullptr,
      Eigen::Matrix<double, 2, kNumParams>* duv_dparams = nullptr) const;

  // Undistorted normalised coordinates (x/z, y/z) of a pixel: the inverse of Distort + K.
  // kNotConverged when the iteration does not meet options.tolerance_px (far outside the
  // image, where the polynomial folds back).
  StatusOr<Eigen::Vector2d> Undistort(const Eigen::Vector2d& uv,
                                      const UndistortOptions& options = {}) const;

  // Unit ray in the camera frame through a pixel.
  StatusOr<Eigen::Vector3d> RayFromPixel(const Eigen::Vector2d& uv,
                                         const UndistortOptions& options = {}) const;

  bool HasImageSize() const { return width > 0 && height > 0; }
  bool IsInImage(const Eigen::Vector2d& uv, double margin_px = 0.0) const;
};

// The same projection as Camera::Project, templated for Ceres automatic differentiation.
// params: fx fy cx cy k1 k2 p1 p2 k3. Caller ensures p[2] > 0.
template <typename T>
void ProjectPinholeBrown(const T* params, const T* p_in_cam, T* uv) {
  const T a = p_in_cam[0] / p_in_cam[2];
  const T b = p_in_cam[1] / p_in_cam[2];
  const T r2 = a * a + b * b;
  const T radial = T(1) + r2 * (params[4] + r2 * (params[5] + r2 * params[8]));
  const T ad = a * radial + T(2) * params[6] * a * b + params[7] * (r2 + T(2) * a * a);
  const T bd = b * radial + params[6] * (r2 + T(2) * b * b) + T(2) * params[7] * a * b;
  uv[0] = params[0] * ad + params[2];
  uv[1] = params[1] * bd + params[3];
}

}  // namespace tcpcal
