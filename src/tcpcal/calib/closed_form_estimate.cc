#include "tcpcal/calib/closed_form_estimate.h"

#include "tcpcal/calib/measurement_model.h"

namespace tcpcal {
namespace {

StatusOr<TcpEstimate> Solve(const ClosedFormMethod& method, const std::vector<PointSample>& points,
                            const NoiseModel& noise) {
  noise.Check();
  const std::vector<Rigid3> poses = BaseFromFlanges(points);
  const Status design = CheckTcpDesign(poses, method.min_poses, false, method.observability);
  if (!design.ok()) return design;
  const StatusOr<CellAndTcp> solution = method.solve(points);
  if (!solution.ok()) return solution.status();
  const StatusOr<ObservabilityReport> obs = AnalyzeObservability(
      poses, solution->sensor_from_base, solution->tcp_in_flange, false, method.observability);
  if (!obs.ok()) return obs.status();
  TcpEstimate estimate;
  estimate.method = method.method;
  estimate.sensor_from_base = solution->sensor_from_base;
  estimate.tcp_in_flange = solution->tcp_in_flange;
  estimate.warnings = obs->warnings;
  if (method.compute_covariance) {
    const StatusOr<Matrix9d> cov = SandwichCovariance(method.solve, points, *solution, noise);
    if (!cov.ok()) return cov.status();
    estimate.SetCovariance(*cov);
  }
  return estimate;
}

RobustStart StartOf(const ClosedFormMethod& method, const std::vector<PointSample>& points,
                    const NoiseModel& noise) {
  std::vector<std::string> ids;
  for (const PointSample& p : points) ids.push_back(p.id);
  return FindRobustStart(ids, points, noise, method.robust_start);
}

std::vector<bool> Kept(const RobustStart& start) {
  std::vector<bool> kept(start.excluded.size());
  for (size_t i = 0; i < kept.size(); ++i) kept[i] = !start.excluded[i];
  return kept;
}

// The excluded poses go first among the rejected ones and their warnings first among all.
void AddExclusions(const RobustStart& start, TcpEstimate* estimate) {
  estimate->rejected_poses.insert(estimate->rejected_poses.begin(), start.excluded_ids.begin(),
                                  start.excluded_ids.end());
  estimate->warnings.insert(estimate->warnings.begin(), start.warnings.begin(),
                            start.warnings.end());
}

}  // namespace

StatusOr<TcpEstimate> EstimateClosedForm(const ClosedFormMethod& method,
                                         const std::vector<PointSample>& samples,
                                         const NoiseModel& noise) {
  const RobustStart start = StartOf(method, samples, noise);
  StatusOr<TcpEstimate> estimate = Solve(method, KeptSamples(samples, start), noise);
  if (!estimate.ok()) return AfterExclusions(estimate.status(), start.excluded_ids);
  EvaluatePointResiduals(samples, {estimate->sensor_from_base, estimate->tcp_in_flange}, noise,
                         Kept(start), 9, &estimate.value());
  AddExclusions(start, &estimate.value());
  return estimate;
}

StatusOr<TcpEstimate> EstimateClosedForm(const ClosedFormMethod& method, const StereoRig& rig,
                                         const std::vector<PixelSample>& pixels,
                                         const NoiseModel& noise) {
  const StatusOr<std::vector<PointSample>> points = TriangulatePixelSamples(rig, pixels, noise);
  if (!points.ok()) return points.status();
  const RobustStart start = StartOf(method, *points, noise);
  StatusOr<TcpEstimate> estimate = Solve(method, KeptSamples(*points, start), noise);
  if (!estimate.ok()) return AfterExclusions(estimate.status(), start.excluded_ids);
  const Status s =
      EvaluatePixelResiduals(rig, pixels, {estimate->sensor_from_base, estimate->tcp_in_flange},
                             noise, Kept(start), 9, &estimate.value());
  if (!s.ok()) return s;
  AddExclusions(start, &estimate.value());
  return estimate;
}

}  // namespace tcpcal
