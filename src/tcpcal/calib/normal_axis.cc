#include "tcpcal/calib/normal_axis.h"

#include <cmath>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/units.h"

namespace tcpcal {

StatusOr<NormalAxisEstimate> EstimateAxisFromNormals(const std::vector<NormalSample>& samples,
                                                     const Rigid3& sensor_from_base,
                                                     const Eigen::Matrix3d& dtheta_covariance) {
  if (samples.size() < 3)
    return Degenerate("the disk-normal axis needs at least 3 poses, got " +
                      std::to_string(samples.size()));
  const Eigen::Matrix3d r0t = sensor_from_base.RotationMatrix().transpose();
  std::vector<Eigen::Vector3d> in_flange;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d mean_jacobian = Eigen::Matrix3d::Zero();
  for (const NormalSample& s : samples) {
    if (!(std::abs(s.normal_in_sensor.norm() - 1.0) < 1e-6))
      return InvalidArgument("pose " + s.id + ": the disk normal is not a unit vector");
    const Eigen::Vector3d in_base = r0t * s.normal_in_sensor;
    const Eigen::Matrix3d rt = s.base_from_flange.RotationMatrix().transpose();
    in_flange.push_back(rt * in_base);
    sum += in_flange.back();
    mean_jacobian += rt * Hat(in_base);
  }
  const double n = static_cast<double>(samples.size());
  NormalAxisEstimate out;
  out.poses = static_cast<int>(samples.size());
  out.axis_in_flange = sum.normalized();
  mean_jacobian /= n;
  // Scatter across the mean direction.
  const Eigen::Matrix3d across =
      Eigen::Matrix3d::Identity() - out.axis_in_flange * out.axis_in_flange.transpose();
  double sum_sq = 0.0;
  for (const Eigen::Vector3d& a : in_flange) sum_sq += (across * a).squaredNorm();
  out.scatter_rms_deg = std::sqrt(sum_sq / n) * kRadToDeg;
  // Standard error of the mean direction (2 dof: sum_sq / (n - 1) per pose, / n for the mean),
  // plus the cell's rotation error through the mean Jacobian.
  const double scatter_var = sum_sq / (n - 1.0) / n;
  const double cell_var =
      (across * mean_jacobian * dtheta_covariance * mean_jacobian.transpose() * across.transpose())
          .trace();
  out.sigma_deg = std::sqrt(scatter_var + std::max(cell_var, 0.0)) * kRadToDeg;
  out.angle_to_flange_z_deg = std::atan2(out.axis_in_flange.cross(Eigen::Vector3d::UnitZ()).norm(),
                                         out.axis_in_flange.z()) *
                              kRadToDeg;
  return out;
}

}  // namespace tcpcal
