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

}  // namespace

StatusOr<TcpEstimate> EstimateClosedForm(const ClosedFormMethod& method,
                                         const std::vector<PointSample>& samples,
                                         const NoiseModel& noise) {
  StatusOr<TcpEstimate> estimate = Solve(method, samples, noise);
  if (!estimate.ok()) return estimate;
  EvaluatePointResiduals(samples, {estimate->sensor_from_base, estimate->tcp_in_flange}, noise,
                         std::vector<bool>(samples.size(), true), 9, &estimate.value());
  return estimate;
}

StatusOr<TcpEstimate> EstimateClosedForm(const ClosedFormMethod& method, const StereoRig& rig,
                                         const std::vector<PixelSample>& pixels,
                                         const NoiseModel& noise) {
  const StatusOr<std::vector<PointSample>> points = TriangulatePixelSamples(rig, pixels, noise);
  if (!points.ok()) return points.status();
  StatusOr<TcpEstimate> estimate = Solve(method, *points, noise);
  if (!estimate.ok()) return estimate;
  const Status s =
      EvaluatePixelResiduals(rig, pixels, {estimate->sensor_from_base, estimate->tcp_in_flange},
                             noise, std::vector<bool>(pixels.size(), true), 9, &estimate.value());
  if (!s.ok()) return s;
  return estimate;
}

}  // namespace tcpcal
