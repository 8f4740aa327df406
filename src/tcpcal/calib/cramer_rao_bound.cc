#include "tcpcal/calib/cramer_rao_bound.h"

#include <Eigen/Cholesky>

#include "tcpcal/calib/measurement_jacobian.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/linear_algebra.h"

namespace tcpcal {
namespace {

template <int N>
Eigen::Matrix<double, 9, 9> Information(const MeasurementJacobians<N>& j,
                                        const Eigen::Matrix<double, N, N>& own,
                                        const NoiseModel& noise) {
  const Eigen::Matrix<double, N, N> sigma =
      own + j.d_robot * RobotPoseCovariance(noise) * j.d_robot.transpose();
  return j.d_params.transpose() * sigma.ldlt().solve(j.d_params);
}

// Inverse of a symmetric positive-definite matrix, or nullopt when it is (numerically) not.
template <int N>
std::optional<Eigen::Matrix<double, N, N>> InverseSpd(const Eigen::Matrix<double, N, N>& m) {
  const SymmetricEigen<N> eig(0.5 * (m + m.transpose()));
  const auto& l = eig.eigenvalues();
  if (!(l(0) > 1e-14 * l(N - 1)) || !(l(N - 1) > 0.0)) return std::nullopt;
  return Eigen::Matrix<double, N, N>(eig.eigenvectors() * l.cwiseInverse().asDiagonal() *
                                     eig.eigenvectors().transpose());
}

}  // namespace

StatusOr<Matrix9d> PixelInformationMatrix(const StereoRig& rig,
                                          const std::vector<Rigid3>& base_from_flange,
                                          const std::vector<Eigen::Matrix4d>& own_covariance_px2,
                                          const CellAndTcp& at, const NoiseModel& noise) {
  TCPCAL_CHECK(own_covariance_px2.empty() || own_covariance_px2.size() == base_from_flange.size());
  const StereoRigParams params(rig);
  Matrix9d info = Matrix9d::Zero();
  for (size_t i = 0; i < base_from_flange.size(); ++i) {
    MeasurementJacobians<4> j;
    if (!PixelMeasurementJacobians(params, base_from_flange[i], at, &j))
      return OutOfRange("pose " + std::to_string(i + 1) + ": the TCP is behind a camera");
    const Eigen::Matrix4d own =
        own_covariance_px2.empty()
            ? Eigen::Matrix4d(Eigen::Matrix4d::Identity() * noise.sigma_px * noise.sigma_px)
            : own_covariance_px2[i];
    info += Information<4>(j, own, noise);
  }
  return info;
}

Matrix9d PointInformationMatrix(const std::vector<Rigid3>& base_from_flange,
                                const std::vector<Eigen::Matrix3d>& own_covariance_mm2,
                                const CellAndTcp& at, const NoiseModel& noise) {
  TCPCAL_CHECK(own_covariance_mm2.empty() || own_covariance_mm2.size() == base_from_flange.size());
  Matrix9d info = Matrix9d::Zero();
  for (size_t i = 0; i < base_from_flange.size(); ++i) {
    MeasurementJacobians<3> j;
    PointMeasurementJacobians(base_from_flange[i], at, &j);
    const Eigen::Matrix3d own = own_covariance_mm2.empty()
                                    ? Eigen::Matrix3d(Eigen::Matrix3d::Identity() *
                                                      noise.point_sigma_mm * noise.point_sigma_mm)
                                    : own_covariance_mm2[i];
    info += Information<3>(j, own, noise);
  }
  return info;
}

StatusOr<Matrix9d> CovarianceFromInformation(const Matrix9d& information,
                                             bool sensor_from_base_known,
                                             const std::optional<Matrix6d>& cell_covariance) {
  if (!information.allFinite()) return Degenerate("the information matrix is not finite");
  Matrix9d cov = Matrix9d::Zero();
  if (!sensor_from_base_known) {
    const auto inv = InverseSpd<9>(information);
    if (!inv) return Degenerate("the information matrix is singular: a parameter is unobservable");
    return *inv;
  }
  const Eigen::Matrix3d f_pp = information.block<3, 3>(kTcpIndex, kTcpIndex);
  const auto f_pp_inv = InverseSpd<3>(f_pp);
  if (!f_pp_inv) return Degenerate("the TCP information matrix is singular");
  cov.block<3, 3>(kTcpIndex, kTcpIndex) = *f_pp_inv;
  if (cell_covariance.has_value()) {
    // Pe(cell) solves dcost/dPe = 0, so dPe/dcell = -F_PP^-1 F_Pc (implicit function theorem).
    const Eigen::Matrix<double, 3, 6> g = -*f_pp_inv * information.block<3, 6>(kTcpIndex, 0);
    cov.block<3, 3>(kTcpIndex, kTcpIndex) += g * *cell_covariance * g.transpose();
    cov.block<6, 6>(0, 0) = *cell_covariance;
    cov.block<3, 6>(kTcpIndex, 0) = g * *cell_covariance;
    cov.block<6, 3>(0, kTcpIndex) = cov.block<3, 6>(kTcpIndex, 0).transpose();
  }
  return cov;
}

StatusOr<Matrix9d> CramerRaoBound(const StereoRig& rig, const std::vector<Rigid3>& base_from_flange,
                                  const CellAndTcp& gt, const NoiseModel& noise,
                                  bool sensor_from_base_known) {
  noise.Check();
  const StatusOr<Matrix9d> info = PixelInformationMatrix(rig, base_from_flange, {}, gt, noise);
  if (!info.ok()) return info.status();
  return CovarianceFromInformation(*info, sensor_from_base_known);
}

StatusOr<Matrix9d> CramerRaoBound(const std::vector<Rigid3>& base_from_flange, const CellAndTcp& gt,
                                  const NoiseModel& noise, bool sensor_from_base_known) {
  noise.Check();
  return CovarianceFromInformation(PointInformationMatrix(base_from_flange, {}, gt, noise),
                                   sensor_from_base_known);
}

}  // namespace tcpcal
