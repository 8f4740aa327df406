#include "tcpcal/calib/tcp_fit.h"

#include <cmath>
#include <limits>

#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"

namespace tcpcal {

Eigen::Matrix<double, 9, 1> ParameterDifference(const CellAndTcp& from, const CellAndTcp& to) {
  Eigen::Matrix<double, 9, 1> d;
  d.segment<3>(kRotationIndex) = RotationVectorFromQuaternion(
      from.sensor_from_base.rotation.conjugate() * to.sensor_from_base.rotation);
  d.segment<3>(kTranslationIndex) =
      to.sensor_from_base.translation - from.sensor_from_base.translation;
  d.segment<3>(kTcpIndex) = to.tcp_in_flange - from.tcp_in_flange;
  return d;
}

void EvaluatePointResiduals(const std::vector<PointSample>& samples, const CellAndTcp& solution,
                            const NoiseModel& noise, const std::vector<bool>& used,
                            int num_free_params, TcpEstimate* estimate) {
  TCPCAL_CHECK(used.size() == samples.size());
  estimate->residual_unit = "mm";
  estimate->residuals.clear();
  estimate->poses_used.clear();
  double sum_sq = 0.0, chi2 = 0.0;
  int count = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const PointSample& s = samples[i];
    const Eigen::Vector3d r =
        s.p_in_sensor - solution.sensor_from_base * (s.base_from_flange * solution.tcp_in_flange);
    const Eigen::Matrix3d cov =
        PointSampleCovariance(s, solution.sensor_from_base, solution.tcp_in_flange, noise);
    PoseResidual pr;
    pr.id = s.id;
    pr.rms = std::sqrt(r.squaredNorm() / 3.0);
    pr.chi2 = r.dot(cov.ldlt().solve(r));
    pr.rejected = !used[i];
    estimate->residuals.push_back(pr);
    if (used[i]) {
      sum_sq += r.squaredNorm();
      chi2 += pr.chi2;
      count += 3;
      estimate->poses_used.push_back(s.id);
    }
  }
  estimate->rms = count > 0 ? std::sqrt(sum_sq / count) : 0.0;
  estimate->chi2 = chi2;
  estimate->dof = count - num_free_params;
}

Status EvaluatePixelResiduals(const StereoRig& rig, const std::vector<PixelSample>& samples,
                              const CellAndTcp& solution, const NoiseModel& noise,
                              const std::vector<bool>& used, int num_free_params,
                              TcpEstimate* estimate) {
  TCPCAL_CHECK(used.size() == samples.size());
  estimate->residual_unit = "px";
  estimate->residuals.clear();
  estimate->poses_used.clear();
  double sum_sq = 0.0, chi2 = 0.0;
  int count = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const PixelSample& s = samples[i];
    const Eigen::Vector3d p =
        solution.sensor_from_base * (s.base_from_flange * solution.tcp_in_flange);
    const auto uv_left = rig.left.Project(p);
    const auto uv_right = rig.right.Project(rig.right_from_left * p);
    const auto cov =
        PixelSampleCovariance(rig, s, solution.sensor_from_base, solution.tcp_in_flange, noise);
    if (!uv_left || !uv_right || !cov) {
      if (used[i]) return OutOfRange("pose " + s.id + ": the estimated TCP is behind a camera");
      // A rejected pose whose robot pose is grossly wrong may put the TCP behind a camera: it
      // has no finite residual, and says so.
      PoseResidual pr;
      pr.id = s.id;
      pr.rms = std::numeric_limits<double>::infinity();
      pr.chi2 = std::numeric_limits<double>::infinity();
      pr.rejected = true;
      estimate->residuals.push_back(pr);
      continue;
    }
    Eigen::Vector4d r;
    r << s.uv_left - *uv_left, s.uv_right - *uv_right;
    PoseResidual pr;
    pr.id = s.id;
    pr.rms = std::sqrt(r.squaredNorm() / 4.0);
    pr.chi2 = r.dot(cov->ldlt().solve(r));
    pr.rejected = !used[i];
    estimate->residuals.push_back(pr);
    if (used[i]) {
      sum_sq += r.squaredNorm();
      chi2 += pr.chi2;
      count += 4;
      estimate->poses_used.push_back(s.id);
    }
  }
  estimate->rms = count > 0 ? std::sqrt(sum_sq / count) : 0.0;
  estimate->chi2 = chi2;
  estimate->dof = count - num_free_params;
  return Status::Ok();
}

StatusOr<Matrix9d> SandwichCovariance(const PointEstimator& estimator,
                                      const std::vector<PointSample>& samples,
                                      const CellAndTcp& solution, const NoiseModel& noise) {
  Matrix9d cov = Matrix9d::Zero();
  std::vector<PointSample> perturbed = samples;
  for (size_t i = 0; i < samples.size(); ++i) {
    const Eigen::Matrix3d sigma_i =
        PointSampleCovariance(samples[i], solution.sensor_from_base, solution.tcp_in_flange, noise);
    Eigen::Matrix<double, 9, 3> g;
    for (int k = 0; k < 3; ++k) {
      // 1 % of the coordinate's sigma: the estimators are smooth at that scale, and the step
      // stays far above their round-off (~1e-12 of the coordinates).
      const double h = 0.01 * std::sqrt(std::max(sigma_i(k, k), 1e-12));
      perturbed[i].p_in_sensor(k) = samples[i].p_in_sensor(k) + h;
      const StatusOr<CellAndTcp> plus = estimator(perturbed);
      perturbed[i].p_in_sensor(k) = samples[i].p_in_sensor(k) - h;
      const StatusOr<CellAndTcp> minus = estimator(perturbed);
      perturbed[i].p_in_sensor(k) = samples[i].p_in_sensor(k);
      if (!plus.ok()) return plus.status();
      if (!minus.ok()) return minus.status();
      g.col(k) = (ParameterDifference(solution, *plus) - ParameterDifference(solution, *minus)) /
                 (2.0 * h);
    }
    cov += g * sigma_i * g.transpose();
  }
  return cov;
}

}  // namespace tcpcal
