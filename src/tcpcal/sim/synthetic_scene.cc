#include "tcpcal/sim/synthetic_scene.h"

#include <cmath>
#include <numbers>
#include <random>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {}  // namespace

void PaperDesignOptions::Check() const {
  TCPCAL_CHECK(translation_step_mm > 0.0 && std::isfinite(translation_step_mm));
  TCPCAL_CHECK(std::isfinite(tilt_deg) && std::abs(tilt_deg) < 90.0);
  TCPCAL_CHECK(num_translations >= 0 && num_translations <= 6);
  TCPCAL_CHECK(num_tilts >= 0);
}

void SyntheticSceneOptions::Check() const {
  // Zero sigmas are allowed here: noise-free scenes.
  TCPCAL_CHECK(noise.sigma_px >= 0.0 && noise.point_sigma_mm >= 0.0);
  TCPCAL_CHECK(noise.robot_sigma_mm >= 0.0 && noise.robot_sigma_deg >= 0.0);
  TCPCAL_CHECK(gt_tcp_in_flange.allFinite() && tcp_in_sensor_at_first_pose.allFinite());
}

TcpDesign PaperDesign(const PaperDesignOptions& options) {
  options.Check();
  TcpDesign design;
  const Rigid3& ref = options.reference_base_from_flange;
  for (int k = 0; k < options.num_translations; ++k) {
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    step(k / 2) = (k % 2 == 0 ? 1.0 : -1.0) * options.translation_step_mm;
    design.base_from_flange.push_back(Rigid3(ref.rotation, ref.translation + step));
    design.kinds.push_back(PoseKind::kTranslation);
  }
  // Pivot about the nominal TCP: the new flange keeps R_new * tcp + T_new = R_ref * tcp + T_ref.
  const Eigen::Vector3d pivot_in_base = ref * options.nominal_tcp_in_flange;
  for (int k = 0; k < options.num_tilts; ++k) {
    const double azimuth = 2.0 * std::numbers::pi * k / options.num_tilts;
    const Eigen::Vector3d axis(std::cos(azimuth), std::sin(azimuth), 0.0);
    const Eigen::Quaterniond q =
        (ref.rotation * QuaternionFromRotationVector(axis * options.tilt_deg * kDegToRad))
            .normalized();
    design.base_from_flange.push_back(Rigid3(q, pivot_in_base - q * options.nominal_tcp_in_flange));
    design.kinds.push_back(PoseKind::kOrientation);
  }
  return design;
}

Rigid3 SyntheticSensorFromBase(const TcpDesign& design, const SyntheticSceneOptions& options) {
  TCPCAL_CHECK(!design.base_from_flange.empty());
  // Flange Z (the tool axis) along -sensor Z: a half turn about X, then the generic tilt.
  const Eigen::Quaterniond sensor_from_flange_q =
      (QuaternionFromRotationVector(options.sensor_tilt_rvec) *
       QuaternionFromRotationVector(Eigen::Vector3d(std::numbers::pi, 0.0, 0.0)))
          .normalized();
  const Rigid3& first = design.base_from_flange.front();
  const Eigen::Quaterniond q = (sensor_from_flange_q * first.rotation.conjugate()).normalized();
  const Eigen::Vector3d tcp_in_base = first * options.gt_tcp_in_flange;
  return Rigid3(q, options.tcp_in_sensor_at_first_pose - q * tcp_in_base);
}

SyntheticScene SimulateTcpScene(const TcpDesign& design, const SyntheticSceneOptions& options,
                                const StereoRig* rig) {
  options.Check();
  TCPCAL_CHECK(design.base_from_flange.size() == design.kinds.size());
  SyntheticScene scene;
  scene.gt_tcp_in_flange = options.gt_tcp_in_flange;
  scene.gt_sensor_from_base = SyntheticSensorFromBase(design, options);
  scene.gt_base_from_flange = design.base_from_flange;

  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto gauss3 = [&]() { return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)); };
  const NoiseModel& noise = options.noise;

  for (size_t i = 0; i < design.base_from_flange.size(); ++i) {
    const Rigid3& gt_pose = design.base_from_flange[i];
    const Eigen::Vector3d p = scene.gt_sensor_from_base * (gt_pose * options.gt_tcp_in_flange);
    scene.gt_p_in_sensor.push_back(p);

    // R_true = Exp(d_rot) R_reported, T_true = T_reported + d_t (NoiseModel's convention).
    const Eigen::Vector3d d_rot = gauss3() * noise.robot_sigma_deg * kDegToRad;
    const Eigen::Vector3d d_t = gauss3() * noise.robot_sigma_mm;
    const Eigen::Quaterniond q_inv = QuaternionFromRotationVector(-d_rot);
    const Rigid3 reported((q_inv * gt_pose.rotation).normalized(), gt_pose.translation - d_t);
    const std::string id = std::to_string(i + 1);

    PointSample point;
    point.id = id;
    point.base_from_flange = reported;
    point.kind = design.kinds[i];
    point.p_in_sensor = p + gauss3() * noise.point_sigma_mm;
    scene.points.push_back(point);

    if (rig != nullptr) {
      const auto uv_left = rig->left.Project(p);
      const auto uv_right = rig->right.Project(rig->right_from_left * p);
      TCPCAL_CHECK_MSG(uv_left && uv_right, "pose " << id << ": TCP behind a camera");
      PixelSample pixel;
      pixel.id = id;
      pixel.base_from_flange = reported;
      pixel.kind = design.kinds[i];
      pixel.uv_left = *uv_left + Eigen::Vector2d(normal(rng), normal(rng)) * noise.sigma_px;
      pixel.uv_right = *uv_right + Eigen::Vector2d(normal(rng), normal(rng)) * noise.sigma_px;
      scene.pixels.push_back(pixel);
    }
  }
  return scene;
}

}  // namespace tcpcal
