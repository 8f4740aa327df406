#include "tcpcal/calib/tcp_sample.h"

#include <cmath>

#include "tcpcal/util/check.h"

namespace tcpcal {

void NoiseModel::Check() const {
  TCPCAL_CHECK_MSG(std::isfinite(sigma_px) && sigma_px > 0.0, "sigma_px=" << sigma_px);
  TCPCAL_CHECK_MSG(std::isfinite(point_sigma_mm) && point_sigma_mm > 0.0,
                   "point_sigma_mm=" << point_sigma_mm);
  TCPCAL_CHECK_MSG(std::isfinite(robot_sigma_mm) && robot_sigma_mm >= 0.0,
                   "robot_sigma_mm=" << robot_sigma_mm);
  TCPCAL_CHECK_MSG(std::isfinite(robot_sigma_deg) && robot_sigma_deg >= 0.0,
                   "robot_sigma_deg=" << robot_sigma_deg);
}

std::vector<Rigid3> BaseFromFlanges(const std::vector<PointSample>& samples) {
  std::vector<Rigid3> out;
  out.reserve(samples.size());
  for (const PointSample& s : samples) out.push_back(s.base_from_flange);
  return out;
}

std::vector<Rigid3> BaseFromFlanges(const std::vector<PixelSample>& samples) {
  std::vector<Rigid3> out;
  out.reserve(samples.size());
  for (const PixelSample& s : samples) out.push_back(s.base_from_flange);
  return out;
}

}  // namespace tcpcal
