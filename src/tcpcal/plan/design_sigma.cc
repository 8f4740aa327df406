#include "tcpcal/plan/design_sigma.h"

#include <cmath>

#include "tcpcal/calib/cramer_rao_bound.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/gaussian_statistics.h"

namespace tcpcal {

void DesignSigmaOptions::Check() const {
  TCPCAL_CHECK_MSG(std::isfinite(sigma_px) && sigma_px > 0.0, "sigma_px=" << sigma_px);
  TCPCAL_CHECK_MSG(std::isfinite(robot_sigma_mm) && robot_sigma_mm >= 0.0,
                   "robot_sigma_mm=" << robot_sigma_mm);
  TCPCAL_CHECK_MSG(std::isfinite(robot_sigma_deg) && robot_sigma_deg >= 0.0,
                   "robot_sigma_deg=" << robot_sigma_deg);
}

StatusOr<DesignSigma> PredictDesignSigma(const StereoRig& rig,
                                         const std::vector<Rigid3>& base_from_flange,
                                         const Rigid3& sensor_from_base,
                                         const Eigen::Vector3d& tcp_in_flange_mm,
                                         const DesignSigmaOptions& options) {
  options.Check();
  NoiseModel noise;
  noise.sigma_px = options.sigma_px;
  noise.robot_sigma_mm = options.robot_sigma_mm;
  noise.robot_sigma_deg = options.robot_sigma_deg;
  const CellAndTcp at{.sensor_from_base = sensor_from_base, .tcp_in_flange = tcp_in_flange_mm};
  StatusOr<Matrix9d> bound =
      CramerRaoBound(rig, base_from_flange, at, noise, options.sensor_from_base_known);
  if (!bound.ok()) return bound.status();
  DesignSigma out;
  out.tcp_covariance_mm2 = bound->block<3, 3>(kTcpIndex, kTcpIndex);
  out.tcp_sigma_mm = out.tcp_covariance_mm2.diagonal().cwiseMax(0.0).cwiseSqrt();
  out.tcp_95_radius_mm = GaussianBallRadius(out.tcp_covariance_mm2, 0.95);
  return out;
}

}  // namespace tcpcal
