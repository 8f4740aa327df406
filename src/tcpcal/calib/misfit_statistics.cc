#include "tcpcal/calib/misfit_statistics.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "tcpcal/calib/measurement_jacobian.h"
#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/gaussian_statistics.h"

namespace tcpcal {
namespace {

// Eigenvalues of K^T P K below this fraction of the largest are directions the parameters
// absorb (exactly zero but for round-off).
constexpr double kRankTolerance = 1e-8;

// The chordal mean of the poses' rotations (quaternions aligned to the first one's sign).
Eigen::Quaterniond MeanRotation(const std::vector<PointSample>& points) {
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  const Eigen::Quaterniond& first = points.front().base_from_flange.rotation;
  for (const PointSample& p : points) {
    const Eigen::Quaterniond& q = p.base_from_flange.rotation;
    sum += (q.dot(first) < 0.0 ? -1.0 : 1.0) * q.coeffs();
  }
  Eigen::Quaterniond mean;
  mean.coeffs() = sum.normalized();
  return mean;
}

}  // namespace

void MisfitTestOptions::Check() const { TCPCAL_CHECK(significance > 0.0 && significance < 0.5); }

RotationTrendScore ScoreRotationTrend(const std::vector<PointSample>& points, const CellAndTcp& at,
                                      bool sensor_from_base_fixed, const NoiseModel& noise) {
  RotationTrendScore score;
  if (points.empty()) return score;
  const int first_param = sensor_from_base_fixed ? kTcpIndex : 0;
  const int num_params = 9 - first_param;
  const Eigen::Quaterniond mean = MeanRotation(points);
  const Eigen::Matrix3d r0 = at.sensor_from_base.rotation.toRotationMatrix();
  std::vector<Eigen::Matrix3d> whitening;
  std::vector<const PointSample*> used;
  for (const PointSample& p : points) {
    const std::optional<Eigen::Matrix3d> w =
        WhiteningMatrix<3>(PointSampleCovariance(p, at.sensor_from_base, at.tcp_in_flange, noise));
    if (!w) continue;
    whitening.push_back(*w);
    used.push_back(&p);
  }
  const int n = static_cast<int>(used.size());
  Eigen::MatrixXd j(3 * n, num_params), k(3 * n, 9);
  Eigen::VectorXd r(3 * n);
  for (int i = 0; i < n; ++i) {
    const PointSample& p = *used[i];
    MeasurementJacobians<3> m;
    PointMeasurementJacobians(p.base_from_flange, at, &m);
    const Eigen::Vector3d w =
        RotationVectorFromQuaternion(p.base_from_flange.rotation * mean.conjugate());
    Eigen::Matrix<double, 3, 9> d_trend;  // d(p_in_sensor) / d vec(M), M column-major
    for (int c = 0; c < 3; ++c) d_trend.block<3, 3>(0, 3 * c) = r0 * w(c);
    j.middleRows<3>(3 * i) = whitening[i] * m.d_params.rightCols(num_params);
    k.middleRows<3>(3 * i) = whitening[i] * d_trend;
    r.segment<3>(3 * i) = whitening[i] * (p.p_in_sensor - m.prediction);
  }
  // P K and P r without forming P.
  const Eigen::LDLT<Eigen::MatrixXd> jtj(j.transpose() * j);
  const Eigen::MatrixXd pk = k - j * jtj.solve(j.transpose() * k);
  const Eigen::VectorXd pr = r - j * jtj.solve(j.transpose() * r);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(pk.transpose() * pk);
  const Eigen::VectorXd g = pk.transpose() * pr;
  const double largest = eig.eigenvalues().maxCoeff();
  if (!(largest > 0.0)) return score;
  for (int c = 0; c < 9; ++c) {
    const double lambda = eig.eigenvalues()(c);
    if (lambda <= kRankTolerance * largest) continue;
    ++score.dof;
    score.chi2 += std::pow(eig.eigenvectors().col(c).dot(g), 2) / lambda;
  }
  // A design with no residual dof left besides the alternative's tests nothing.
  if (score.dof >= 3 * n - num_params) return RotationTrendScore{};
  score.p_value = 1.0 - ChiSquareCdf(score.chi2, score.dof);
  return score;
}

MisfitTest TestMisfit(double chi2, int dof, const std::vector<PointSample>& points,
                      const CellAndTcp& at, bool sensor_from_base_fixed, const NoiseModel& noise,
                      const MisfitTestOptions& options) {
  options.Check();
  MisfitTest t;
  t.chi2 = chi2;
  t.dof = dof;
  t.significance = options.significance;
  if (dof <= 0 || !std::isfinite(chi2)) return t;
  const double cdf = ChiSquareCdf(chi2, dof);
  t.p_value = 1.0 - cdf;
  t.rotation_trend = ScoreRotationTrend(points, at, sensor_from_base_fixed, noise);
  const double half = 0.5 * options.significance;
  t.failed = t.p_value < half || (t.rotation_trend.dof > 0 && t.rotation_trend.p_value < half);
  t.too_small = !t.failed && cdf < half;
  return t;
}

}  // namespace tcpcal
