#include "tcpcal/calib/maximum_likelihood.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "tcpcal/calib/ceres_solve.h"
#include "tcpcal/calib/measurement_jacobian.h"
#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/calib/misfit_statistics.h"
#include "tcpcal/calib/outlier_rejection.h"
#include "tcpcal/calib/tcp_fit.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/gaussian_statistics.h"
#include "tcpcal/util/linear_algebra.h"
#include "tcpcal/util/number_format.h"

namespace tcpcal {
namespace {

struct PixelTraits {
  static constexpr int kDim = 4;
  using Sample = PixelSample;
  StereoRigParams params;

  static Eigen::Vector4d Measured(const PixelSample& s) {
    Eigen::Vector4d z;
    z << s.uv_left, s.uv_right;
    return z;
  }
  static Eigen::Matrix4d Own(const PixelSample& s, const NoiseModel& noise) {
    return s.covariance_px2.value_or(Eigen::Matrix4d::Identity() * noise.sigma_px * noise.sigma_px);
  }
  template <typename T>
  bool Predict(const Rigid3& pose, const T* q, const T* t, const T* tcp, T* out) const {
    T p[3];
    PredictTcpInSensor(pose, q, t, tcp, static_cast<const T*>(nullptr), p);
    return ProjectStereo(params, p, out);
  }
  bool Jacobians(const Rigid3& pose, const CellAndTcp& at, MeasurementJacobians<4>* j) const {
    return PixelMeasurementJacobians(params, pose, at, j);
  }
};

struct PointTraits {
  static constexpr int kDim = 3;
  using Sample = PointSample;

  static Eigen::Vector3d Measured(const PointSample& s) { return s.p_in_sensor; }
  static Eigen::Matrix3d Own(const PointSample& s, const NoiseModel& noise) {
    return s.covariance_mm2.value_or(Eigen::Matrix3d::Identity() * noise.point_sigma_mm *
                                     noise.point_sigma_mm);
  }
  template <typename T>
  bool Predict(const Rigid3& pose, const T* q, const T* t, const T* tcp, T* out) const {
    PredictTcpInSensor(pose, q, t, tcp, static_cast<const T*>(nullptr), out);
    return true;
  }
  bool Jacobians(const Rigid3& pose, const CellAndTcp& at, MeasurementJacobians<3>* j) const {
    PointMeasurementJacobians(pose, at, j);
    return true;
  }
};

template <class Traits>
struct WhitenedCost {
  static constexpr int K = Traits::kDim;
  Traits traits;
  Rigid3 pose;
  Eigen::Matrix<double, K, 1> measured;
  Eigen::Matrix<double, K, K> whitening;  // lower triangular

  template <typename T>
  bool operator()(const T* q, const T* t, const T* tcp, T* residual) const {
    T predicted[K];
    if (!traits.Predict(pose, q, t, tcp, predicted)) return false;
    for (int r = 0; r < K; ++r) {
      residual[r] = T(0);
      for (int c = 0; c <= r; ++c) residual[r] += whitening(r, c) * (measured(c) - predicted[c]);
    }
    return true;
  }
};

template <class Traits>
ceres::CostFunction* NewCost(const Traits& traits, const typename Traits::Sample& s,
                             const Eigen::Matrix<double, Traits::kDim, Traits::kDim>& w) {
  return new ceres::AutoDiffCostFunction<WhitenedCost<Traits>, Traits::kDim, 4, 3, 3>(
      new WhitenedCost<Traits>{traits, s.base_from_flange, Traits::Measured(s), w});
}

template <class Traits>
class MlSolver {
 public:
  using Sample = typename Traits::Sample;
  static constexpr int K = Traits::kDim;
  using MatrixK = Eigen::Matrix<double, K, K>;

  MlSolver(const Traits& traits, const std::vector<Sample>& samples, const NoiseModel& noise,
           const MaximumLikelihoodOptions& options)
      : traits_(traits), samples_(samples), noise_(noise), options_(options) {}

  bool known_cell() const { return options_.known_sensor_from_base.has_value(); }

  // Sigma_i and the Jacobians at `at`; false when the point is behind a camera.
  bool Covariance(int i, const CellAndTcp& at, MatrixK* sigma, MeasurementJacobians<K>* j) const {
    if (!traits_.Jacobians(samples_[i].base_from_flange, at, j)) return false;
    *sigma = Traits::Own(samples_[i], noise_) +
             j->d_robot * RobotPoseCovariance(noise_) * j->d_robot.transpose();
    return true;
  }

  // Pose i's whitened squared residual and RMS residual at `at` (infinity and NaN behind a
  // camera).
  PoseChiSquare Fit(int i, const CellAndTcp& at) const {
    MatrixK sigma;
    MeasurementJacobians<K> j;
    if (!Covariance(i, at, &sigma, &j))
      return {std::numeric_limits<double>::infinity(), K, std::numeric_limits<double>::quiet_NaN()};
    const Eigen::Matrix<double, K, 1> r = Traits::Measured(samples_[i]) - j.prediction;
    return {r.dot(sigma.ldlt().solve(r)), K, std::sqrt(r.squaredNorm() / K)};
  }

  // Solves with the weights recomputed at the estimate until they stop moving.
  Status Solve(const std::vector<bool>& used, bool robust, CellAndTcp* current) const {
    for (int pass = 0; pass < options_.max_reweightings; ++pass) {
      const CellAndTcp previous = *current;
      const Eigen::Quaterniond& q0 = current->sensor_from_base.rotation;
      double q[4] = {q0.w(), q0.x(), q0.y(), q0.z()};
      double* t = current->sensor_from_base.translation.data();
      double* tcp = current->tcp_in_flange.data();
      ceres::Problem problem;
      for (size_t i = 0; i < samples_.size(); ++i) {
        if (!used[i]) continue;
        MatrixK sigma;
        MeasurementJacobians<K> j;
        if (!Covariance(static_cast<int>(i), *current, &sigma, &j))
          return OutOfRange("pose " + samples_[i].id + ": the TCP estimate is behind a camera");
        const std::optional<MatrixK> w = WhiteningMatrix<K>(sigma);
        if (!w)
          return InvalidArgument("pose " + samples_[i].id +
                                 ": its covariance is not positive definite");
        problem.AddResidualBlock(NewCost(traits_, samples_[i], *w),
                                 robust ? new ceres::HuberLoss(options_.huber_threshold) : nullptr,
                                 q, t, tcp);
      }
      problem.SetManifold(q, new ceres::QuaternionManifold);
      if (known_cell()) {
        problem.SetParameterBlockConstant(q);
        problem.SetParameterBlockConstant(t);
      }
      const Status solved =
          SolveDenseProblem(&problem, options_.max_iterations, "the maximum-likelihood solve");
      if (!solved.ok()) return solved;
      current->sensor_from_base.rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
      if (!current->tcp_in_flange.allFinite() || !current->sensor_from_base.translation.allFinite())
        return NotConverged("the maximum-likelihood solve produced a non-finite result");
      const Eigen::Matrix<double, 9, 1> step = ParameterDifference(previous, *current);
      if (step.segment<3>(0).norm() < 1e-13 && step.tail<6>().norm() < 1e-10) break;
    }
    return Status::Ok();
  }

  StatusOr<Matrix9d> CovarianceAt(const std::vector<bool>& used, const CellAndTcp& at) const {
    Matrix9d info = Matrix9d::Zero();
    for (size_t i = 0; i < samples_.size(); ++i) {
      if (!used[i]) continue;
      MatrixK sigma;
      MeasurementJacobians<K> j;
      if (!Covariance(static_cast<int>(i), at, &sigma, &j))
        return OutOfRange("pose " + samples_[i].id + ": the TCP estimate is behind a camera");
      info += j.d_params.transpose() * sigma.ldlt().solve(j.d_params);
    }
    return CovarianceFromInformation(info, known_cell(),
                                     options_.known_sensor_from_base_covariance);
  }

 private:
  Traits traits_;
  const std::vector<Sample>& samples_;
  const NoiseModel& noise_;
  const MaximumLikelihoodOptions& options_;
};

template <class Sample>
std::vector<Rigid3> UsedPoses(const std::vector<Sample>& samples, const std::vector<bool>& used) {
  std::vector<Rigid3> poses;
  for (size_t i = 0; i < samples.size(); ++i)
    if (used[i]) poses.push_back(samples[i].base_from_flange);
  return poses;
}

// Initial values from 3-D points (given or triangulated): the linear method, or with a known
// cell the mean of each pose's own TCP, R_i^T (R0^T (p_i - T0) - T_i).
StatusOr<CellAndTcp> Initialise(const std::vector<PointSample>& points,
                                const MaximumLikelihoodOptions& options) {
  if (options.initial.has_value()) return *options.initial;
  if (options.known_sensor_from_base.has_value()) {
    const Rigid3& cell = *options.known_sensor_from_base;
    const Rigid3 base_from_sensor = cell.Inverse();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const PointSample& s : points)
      sum += s.base_from_flange.Inverse() * (base_from_sensor * s.p_in_sensor);
    if (points.empty()) return Degenerate("no poses to initialise the TCP from");
    return CellAndTcp{cell, sum / static_cast<double>(points.size())};
  }
  return SolveLinearMethod(points, options.linear);
}

// Measured points on a line (R0 undetermined about it), judged against their own noise before
// any estimate: a noisy line would otherwise give the initialisation a garbage S; and points that
// barely move (tilts about the target itself), which leave R0 as free.
Status CheckPointSpread(const std::vector<PointSample>& points, const NoiseModel& noise,
                        const MaximumLikelihoodOptions& options) {
  if (points.size() < 2) return Status::Ok();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double noise_var = 0.0;
  for (const PointSample& p : points) {
    mean += p.p_in_sensor;
    noise_var += p.covariance_mm2 ? p.covariance_mm2->trace() / 3.0
                                  : noise.point_sigma_mm * noise.point_sigma_mm;
  }
  const double n = static_cast<double>(points.size());
  mean /= n;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const PointSample& p : points)
    scatter += (p.p_in_sensor - mean) * (p.p_in_sensor - mean).transpose();
  const SymmetricEigen<3> eig(scatter / n);
  const double across = std::sqrt(std::max(eig.eigenvalues()(1), 0.0));
  if (across < 5.0 * std::sqrt(noise_var / n) + 1e-9)
    return Degenerate(DescribeCollinearMotion(points));
  if (across < options.min_point_spread_mm)
    return Degenerate(
        "the target moves only " + FormatSignificant(across, 2) +
        " mm (RMS across the second axis of its motion) over the poses, so the rotation of "
        "sensor_from_base is not determined: the tilts turn about the tool tip itself. Add "
        "pure translations (e.g. +-15 mm along base X, Y and Z, as the paper does), or tilt "
        "about a point away from the tip");
  return Status::Ok();
}

template <class Traits>
StatusOr<TcpEstimate> RunMl(const Traits& traits,
                            const std::vector<typename Traits::Sample>& samples,
                            const std::vector<PointSample>& init_points, const NoiseModel& noise,
                            const MaximumLikelihoodOptions& options,
                            const std::function<Status(const CellAndTcp&, const std::vector<bool>&,
                                                       int, TcpEstimate*)>& evaluate) {
  constexpr int K = Traits::kDim;
  const bool known = options.known_sensor_from_base.has_value();
  const int min_poses = known ? options.min_poses_known_cell : options.min_poses;
  const int num_free = known ? 3 : 9;
  const Status design =
      CheckTcpDesign(BaseFromFlanges(samples), min_poses, known, options.observability);
  if (!design.ok()) return design;

  if (!known) {
    const Status spread = CheckPointSpread(init_points, noise, options);
    if (!spread.ok()) return spread;
  }
  std::vector<std::string> ids;
  for (const auto& sample : samples) ids.push_back(sample.id);
  // The robust start (robust_start.h): gross outliers left out before the first estimate.
  RobustStart start;
  start.excluded.assign(samples.size(), false);
  if (!options.initial.has_value()) {
    start = known ? FindRobustStartKnownCell(ids, init_points, *options.known_sensor_from_base,
                                             noise, options.robust_start)
                  : FindRobustStart(ids, init_points, noise, options.robust_start);
  }
  std::vector<PointSample> start_points;
  for (const PointSample& p : init_points) {
    if (std::find(start.excluded_ids.begin(), start.excluded_ids.end(), p.id) ==
        start.excluded_ids.end())
      start_points.push_back(p);
  }
  std::vector<bool> kept(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) kept[i] = !start.excluded[i];
  if (!known && !start.excluded_ids.empty()) {
    const Status spread = CheckPointSpread(start_points, noise, options);
    if (!spread.ok()) return AfterExclusions(spread, start.excluded_ids);
  }
  StatusOr<CellAndTcp> init = Initialise(start_points, options);
  if (!init.ok()) return AfterExclusions(init.status(), start.excluded_ids);
  CellAndTcp current = *init;
  {
    const std::vector<Rigid3> poses = UsedPoses(samples, kept);
    Status design = CheckTcpDesign(poses, min_poses, known, options.observability);
    if (design.ok()) {
      design = AnalyzeObservability(poses, current.sensor_from_base, current.tcp_in_flange, known,
                                    options.observability)
                   .status();
    }
    if (!design.ok()) return AfterExclusions(design, start.excluded_ids);
  }

  const MlSolver<Traits> solver(traits, samples, noise, options);
  OutlierRejectionOptions rejection;
  rejection.excluded = start.excluded;
  if (start.ran) rejection.min_scale2 = start.scale2;
  rejection.reject_outliers = options.reject_outliers;
  rejection.outlier_probability = options.outlier_probability;
  rejection.min_poses = min_poses;
  rejection.residual_unit = K == 4 ? "px" : "mm";
  rejection.num_parameters = num_free;
  const StatusOr<OutlierRejection> rejected_or = SolveRejectingOutliers(
      ids, rejection,
      {.solve = [&](const std::vector<bool>& used,
                    bool robust) { return solver.Solve(used, robust, &current); },
       .fit = [&](int i) { return solver.Fit(i, current); },
       .observable =
           [&](const std::vector<bool>& used) {
             const std::vector<Rigid3> poses = UsedPoses(samples, used);
             const Status design = CheckTcpDesign(poses, min_poses, known, options.observability);
             if (!design.ok()) return design;
             return AnalyzeObservability(poses, current.sensor_from_base, current.tcp_in_flange,
                                         known, options.observability)
                 .status();
           },
       // A trend that one or two poses make is theirs (an outlier in a tilt, or an image swap
       // that makes two poses wrong, looks like a trend).
       .systematic =
           [&](const std::vector<bool>& used) {
             return DescribeSystematicTrend(
                 init_points, ids, used, [&](int i) { return solver.Fit(i, current).chi2; },
                 current, known, noise, options.misfit);
           }});
  if (!rejected_or.ok()) return rejected_or.status();
  const std::vector<bool>& used = rejected_or->used;
  std::vector<std::string> rejected = start.excluded_ids;
  for (const std::string& id : rejected_or->RejectedIds()) rejected.push_back(id);

  const StatusOr<ObservabilityReport> obs =
      AnalyzeObservability(UsedPoses(samples, used), current.sensor_from_base,
                           current.tcp_in_flange, known, options.observability);
  if (!obs.ok()) return AfterRejections(obs.status(), rejected);
  const StatusOr<Matrix9d> cov = solver.CovarianceAt(used, current);
  if (!cov.ok()) return AfterRejections(cov.status(), rejected);

  TcpEstimate estimate;
  estimate.method = TcpMethod::kMaximumLikelihood;
  estimate.sensor_from_base = current.sensor_from_base;
  estimate.sensor_from_base_fixed = known;
  estimate.tcp_in_flange = current.tcp_in_flange;
  estimate.SetCovariance(*cov);
  estimate.rejected_poses = rejected;
  const Status evaluated = evaluate(current, used, num_free, &estimate);
  if (!evaluated.ok()) return evaluated;
  estimate.warnings = start.warnings;
  for (const std::string& w : rejected_or->Warnings()) estimate.warnings.push_back(w);
  for (const std::string& w : obs->warnings) estimate.warnings.push_back(w);
  // The final misfit test: when it fails, the warning gives the factor and the likely causes,
  // and the covariance is inflated by chi2/dof (at least 1) when options ask.
  const MisfitOutcome outcome =
      TestFinalFit(estimate.chi2, estimate.dof, init_points, ids, used, *rejected_or, rejection,
                   current, known, noise, options.misfit, options.inflate_covariance_on_misfit);
  estimate.misfit_factor = outcome.misfit_factor;
  if (outcome.covariance_scale != 1.0) estimate.SetCovariance(*cov * outcome.covariance_scale);
  estimate.predicted_wander_mm = outcome.predicted_wander_mm;
  estimate.misfit_trend_share = outcome.rotation_trend_share;
  estimate.misfit_trend_share_probability = outcome.rotation_trend_share_probability;
  if (!outcome.warning.empty()) estimate.warnings.push_back(outcome.warning);
  return estimate;
}

bool AllFinite(const std::vector<PixelSample>& pixels, std::string* bad_id) {
  for (const PixelSample& s : pixels)
    if (!s.uv_left.allFinite() || !s.uv_right.allFinite()) return *bad_id = s.id, false;
  return true;
}

bool AllFinite(const std::vector<PointSample>& points, std::string* bad_id) {
  for (const PointSample& s : points)
    if (!s.p_in_sensor.allFinite()) return *bad_id = s.id, false;
  return true;
}

}  // namespace

void MaximumLikelihoodOptions::Check() const {
  TCPCAL_CHECK(huber_threshold > 0.0);
  TCPCAL_CHECK(outlier_probability > 0.0 && outlier_probability < 0.5);
  TCPCAL_CHECK(min_poses >= 5 && min_poses_known_cell >= 1);
  TCPCAL_CHECK(min_point_spread_mm >= 0.0);
  TCPCAL_CHECK(max_reweightings >= 1 && max_iterations >= 1);
  TCPCAL_CHECK(!known_sensor_from_base_covariance.has_value() ||
               known_sensor_from_base.has_value());
  observability.Check();
  linear.Check();
  robust_start.Check();
  misfit.Check();
}

StatusOr<TcpEstimate> EstimateTcpMaximumLikelihood(const StereoRig& rig,
                                                   const std::vector<PixelSample>& pixels,
                                                   const NoiseModel& noise,
                                                   const MaximumLikelihoodOptions& options) {
  options.Check();
  noise.Check();
  std::string bad;
  if (!AllFinite(pixels, &bad)) return InvalidArgument("pose " + bad + ": pixels not finite");
  bool all_same = pixels.size() > 1;
  for (const PixelSample& s : pixels)
    all_same = all_same && (s.uv_left - pixels[0].uv_left).norm() < 1e-9 &&
               (s.uv_right - pixels[0].uv_right).norm() < 1e-9;
  const Status design = CheckTcpDesign(
      BaseFromFlanges(pixels),
      options.known_sensor_from_base ? options.min_poses_known_cell : options.min_poses,
      options.known_sensor_from_base.has_value(), options.observability);
  if (!design.ok()) return design;
  if (all_same)
    return Degenerate("static measurements: the target centre has the same pixels in all " +
                      std::to_string(pixels.size()) +
                      " poses although the robot moved: the target is not on the tool or the "
                      "images are stale");
  // Initial values from the triangulated centres; poses that do not triangulate (a gross
  // outlier can put a point behind a camera) are left out of the initialisation only.
  std::vector<PointSample> points;
  for (const PixelSample& s : pixels) {
    const StatusOr<std::vector<PointSample>> one = TriangulatePixelSamples(rig, {s}, noise);
    if (one.ok()) points.push_back(one->front());
  }
  const PixelTraits traits{StereoRigParams(rig)};
  return RunMl<PixelTraits>(
      traits, pixels, points, noise, options,
      [&](const CellAndTcp& at, const std::vector<bool>& used, int num_free, TcpEstimate* e) {
        return EvaluatePixelResiduals(rig, pixels, at, noise, used, num_free, e);
      });
}

StatusOr<TcpEstimate> EstimateTcpMaximumLikelihood(const std::vector<PointSample>& points,
                                                   const NoiseModel& noise,
                                                   const MaximumLikelihoodOptions& options) {
  options.Check();
  noise.Check();
  std::string bad;
  if (!AllFinite(points, &bad)) return InvalidArgument("pose " + bad + ": point not finite");
  const Status design = CheckTcpDesign(
      BaseFromFlanges(points),
      options.known_sensor_from_base ? options.min_poses_known_cell : options.min_poses,
      options.known_sensor_from_base.has_value(), options.observability);
  if (!design.ok()) return design;
  bool all_same = points.size() > 1;
  for (const PointSample& s : points)
    all_same = all_same && (s.p_in_sensor - points[0].p_in_sensor).norm() < 1e-9;
  if (all_same)
    return Degenerate("static measurements: the measured point is the same in all " +
                      std::to_string(points.size()) +
                      " poses although the robot moved: the target is not on the tool or the "
                      "measurements are stale");
  return RunMl<PointTraits>(
      PointTraits{}, points, points, noise, options,
      [&](const CellAndTcp& at, const std::vector<bool>& used, int num_free, TcpEstimate* e) {
        EvaluatePointResiduals(points, at, noise, used, num_free, e);
        return Status::Ok();
      });
}

std::unique_ptr<ceres::CostFunction> MakePixelCost(const StereoRig& rig, const PixelSample& sample,
                                                   const Eigen::Matrix4d& whitening) {
  return std::unique_ptr<ceres::CostFunction>(
      NewCost(PixelTraits{StereoRigParams(rig)}, sample, whitening));
}

std::unique_ptr<ceres::CostFunction> MakePointCost(const PointSample& sample,
                                                   const Eigen::Matrix3d& whitening) {
  return std::unique_ptr<ceres::CostFunction>(NewCost(PointTraits{}, sample, whitening));
}

}  // namespace tcpcal
