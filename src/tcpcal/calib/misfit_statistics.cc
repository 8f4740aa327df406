#include "tcpcal/calib/misfit_statistics.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "tcpcal/calib/measurement_jacobian.h"
#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/calib/tip_wander.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/gaussian_statistics.h"
#include "tcpcal/util/number_format.h"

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

// "trend with the pose's rotation chi2 S for K dof, p = P".
std::string DescribeTrend(const RotationTrendScore& trend) {
  return "trend with the pose's rotation chi2 " + FormatSignificant(trend.chi2, 3) + " for " +
         std::to_string(trend.dof) + " dof, p = " + FormatSignificant(trend.p_value, 2);
}

// "chi2 C for N dof, p = P; their trend with ..." (the trend when there is one).
std::string DescribeMisfit(const MisfitTest& test) {
  std::string s = "chi2 " + FormatSignificant(test.chi2, 4) + " for " + std::to_string(test.dof) +
                  " dof, p = " + FormatSignificant(test.p_value, 2);
  if (test.rotation_trend.dof > 0) s += "; their " + DescribeTrend(test.rotation_trend);
  return s;
}

// The likely causes of a failed test, by the misfit's shape: when its share in the rotation
// trend is beyond what a misfit without structure reaches (kTrendShareProbability), a kinematic
// error first; else the rig file joins the causes, since its errors do not turn with the pose.
std::string MisfitCauses(const RotationTrendScore& trend) {
  if (trend.dof > 0 && trend.ShareProbability() <= kTrendShareProbability)
    return "the robot's kinematic model is off (its error is systematic: the residuals grow with "
           "the pose's rotation), or the noise model (pixel noise, robot repeatability) is set "
           "too low";
  return "the robot's kinematic model is off, the noise model (pixel noise, robot "
         "repeatability) is set too low, or the rig file does not match the cameras (" +
         (trend.dof > 0 ? FormatSignificant(100.0 * trend.Share(), 2) +
                              " % of the 3-D misfit grows with the pose's rotation, as a misfit "
                              "without structure puts there with probability " +
                              FormatSignificant(trend.ShareProbability(), 2)
                        : std::string("no rotation to tell them by")) +
         ")";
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
  score.residual_chi2 = pr.squaredNorm();
  score.residual_dof = 3 * n - num_params;
  return score;
}

double RotationTrendScore::ShareProbability() const {
  if (dof <= 0 || dof >= residual_dof || !(residual_chi2 > 0.0)) return 1.0;
  return ChiSquareShareProbability(std::clamp(Share(), 0.0, 1.0), dof, residual_dof);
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

std::vector<PointSample> PointsOfUsedPoses(const std::vector<PointSample>& points,
                                           const std::vector<std::string>& ids,
                                           const std::vector<bool>& used) {
  std::vector<PointSample> out;
  for (const PointSample& p : points) {
    const auto it = std::find(ids.begin(), ids.end(), p.id);
    if (it != ids.end() && used[it - ids.begin()]) out.push_back(p);
  }
  return out;
}

std::string DescribeSystematicTrend(const std::vector<PointSample>& points,
                                    const std::vector<std::string>& ids,
                                    const std::vector<bool>& used,
                                    const std::function<double(int pose)>& pose_chi2,
                                    const CellAndTcp& at, bool sensor_from_base_fixed,
                                    const NoiseModel& noise, const MisfitTestOptions& options) {
  const double level = 0.5 * options.significance;
  const RotationTrendScore trend =
      ScoreRotationTrend(PointsOfUsedPoses(points, ids, used), at, sensor_from_base_fixed, noise);
  if (trend.dof == 0 || trend.p_value >= level) return "";
  std::vector<double> chi2(used.size(), 0.0);
  for (size_t i = 0; i < used.size(); ++i)
    if (used[i]) chi2[i] = pose_chi2(static_cast<int>(i));
  std::vector<bool> rest = used;
  for (int left_out = 0; left_out < kTrendPosesLeftOut; ++left_out) {
    int worst = -1;
    for (size_t i = 0; i < rest.size(); ++i)
      if (rest[i] && (worst < 0 || !(chi2[i] <= chi2[worst]))) worst = static_cast<int>(i);
    if (worst >= 0) rest[worst] = false;
    const RotationTrendScore without =
        ScoreRotationTrend(PointsOfUsedPoses(points, ids, rest), at, sensor_from_base_fixed, noise);
    if (without.dof == 0 || without.p_value >= level) return "";
  }
  return "the residuals grow with the pose's rotation (chi2 " + FormatSignificant(trend.chi2, 3) +
         " for " + std::to_string(trend.dof) + " dof, p = " + FormatSignificant(trend.p_value, 2) +
         "), a systematic error (the robot's kinematic model) that a finer per-pose test would "
         "mistake for bad tilts";
}

std::vector<std::string> RejectedButNotGross(const OutlierRejection& rejection,
                                             const OutlierRejectionOptions& options,
                                             std::vector<bool>* tested) {
  std::vector<std::string> ids;
  if (!rejection.not_tested.empty()) return ids;
  for (const OutlierVerdict& v : rejection.verdicts) {
    if (!v.rejected || !(v.fit.chi2 <= v.threshold * options.inflated_threshold_factor)) continue;
    (*tested)[v.index] = true;
    ids.push_back(v.id);
  }
  return ids;
}

MisfitOutcome OutcomeOfMisfitTest(const MisfitTest& test,
                                  const std::optional<RotationTrendScore>& with_rejected,
                                  const std::vector<std::string>& rejected_ids, bool inflate) {
  MisfitOutcome outcome;
  if (test.dof <= 0) return outcome;
  const double ratio = test.chi2 / test.dof;
  const double factor = std::sqrt(ratio);
  const bool rejected_fail = !test.failed && with_rejected && with_rejected->dof > 0 &&
                             with_rejected->p_value < 0.5 * test.significance;
  if (rejected_fail) {
    // The poses used fit; only the rejected tilts carry the trend. One bad pose does that as
    // well as a kinematic error that concentrates in the largest tilts, so the warning names
    // both and does not say the residuals exceed the noise model.
    outcome.misfit_factor = std::max(factor, 1.0);
    std::string ids;
    for (const std::string& id : rejected_ids) ids += (ids.empty() ? "" : ", ") + id;
    outcome.warning = "the poses rejected as outliers (" + ids + ") follow a " +
                      DescribeTrend(*with_rejected) + " (test at " +
                      FormatSignificant(100.0 * test.significance) +
                      " %), while the poses used fit the noise model (factor " +
                      FormatSignificant(factor) + ": " + DescribeMisfit(test) +
                      "): the robot's kinematic model is off where the tool tilts most, which "
                      "makes those tilts look like outliers, or those poses are bad (a wrong pose "
                      "row, a disturbed image); measure the tip with tcpcal verify";
    if (inflate && ratio > 1.0) {
      outcome.covariance_scale = ratio;
      outcome.warning += "; the reported sigmas are inflated by the factor";
    }
  } else if (test.failed) {
    outcome.misfit_factor = std::max(factor, 1.0);
    outcome.warning = std::string(kResidualsExceedNoiseModel) + " by a factor " +
                      FormatSignificant(factor) + " (" + DescribeMisfit(test) + "; test at " +
                      FormatSignificant(100.0 * test.significance) +
                      " %): " + MisfitCauses(test.rotation_trend);
    if (inflate) {
      outcome.covariance_scale = std::max(ratio, 1.0);
      outcome.warning +=
          "; the reported sigmas are inflated by that factor, to the scatter the residuals show";
    } else {
      outcome.warning +=
          "; the reported sigmas assume the noise model and are likely too small by that factor";
    }
  } else if (test.too_small) {
    outcome.warning = "the residuals are smaller than the noise model predicts (sqrt(chi2/dof) = " +
                      FormatSignificant(factor) +
                      "): the reported sigmas are likely pessimistic by about that factor";
  }
  return outcome;
}

MisfitOutcome TestFinalFit(double chi2, int dof, const std::vector<PointSample>& points,
                           const std::vector<std::string>& ids, const std::vector<bool>& used,
                           const OutlierRejection& rejection,
                           const OutlierRejectionOptions& rejection_options, const CellAndTcp& at,
                           bool sensor_from_base_fixed, const NoiseModel& noise,
                           const MisfitTestOptions& options, bool inflate) {
  if (dof <= 0) return {};
  const std::vector<PointSample> used_points = PointsOfUsedPoses(points, ids, used);
  const MisfitTest test =
      TestMisfit(chi2, dof, used_points, at, sensor_from_base_fixed, noise, options);
  std::vector<bool> tested = used;
  const std::vector<std::string> not_gross =
      RejectedButNotGross(rejection, rejection_options, &tested);
  std::optional<RotationTrendScore> with_rejected;
  if (!not_gross.empty())
    with_rejected = ScoreRotationTrend(PointsOfUsedPoses(points, ids, tested), at,
                                       sensor_from_base_fixed, noise);
  MisfitOutcome outcome = OutcomeOfMisfitTest(test, with_rejected, not_gross, inflate);
  if (outcome.misfit_factor > 0.0) {
    outcome.rotation_trend_share = test.rotation_trend.Share();
    outcome.rotation_trend_share_probability = test.rotation_trend.ShareProbability();
  }
  if (outcome.misfit_factor > 0.0 && !used_points.empty()) {
    outcome.predicted_wander_mm =
        PredictTipWanderMm(used_points, at.sensor_from_base, at.tcp_in_flange);
    outcome.warning += DescribePredictedWander(*outcome.predicted_wander_mm);
  }
  return outcome;
}

std::string DescribePredictedWander(double wander_mm) {
  return "; predicted tip wander " + FormatSignificant(wander_mm, 3) +
         " mm RMS when the controller reorients about this TCP (the fit's 3-D residual; a "
         "verification run measures it)";
}

}  // namespace tcpcal
