#include "tcpcal/pipeline/calibration_methods.h"

#include "tcpcal/calib/tcp_calibration.h"

namespace tcpcal {

std::vector<TcpMethod> MethodList(TcpMethod chosen, bool compare) {
  std::vector<TcpMethod> methods = {chosen};
  if (compare) {
    for (TcpMethod m : {TcpMethod::kMaximumLikelihood, TcpMethod::kPaper, TcpMethod::kLinear})
      if (m != chosen) methods.push_back(m);
  }
  return methods;
}

std::vector<MethodResult> CalibrateSamples(const StereoRig& rig,
                                           const std::vector<PixelSample>& pixels,
                                           const std::vector<TcpMethod>& methods,
                                           const NoiseModel& noise) {
  std::vector<MethodResult> results;
  TcpCalibrationOptions options;
  options.noise = noise;
  for (TcpMethod method : methods) {
    options.method = method;
    results.push_back({method, CalibrateTcp(rig, pixels, options)});
  }
  return results;
}

std::vector<MethodResult> CalibrateSamples(const std::vector<PointSample>& points,
                                           const std::vector<TcpMethod>& methods,
                                           const NoiseModel& noise) {
  std::vector<MethodResult> results;
  TcpCalibrationOptions options;
  options.noise = noise;
  for (TcpMethod method : methods) {
    options.method = method;
    results.push_back({method, CalibrateTcp(points, options)});
  }
  return results;
}

std::optional<SigmaGate> TcpSigmaGate(const TcpEstimate& estimate, double max_sigma_mm) {
  if (!(max_sigma_mm > 0.0)) return std::nullopt;
  SigmaGate gate;
  gate.limit_mm = max_sigma_mm;
  gate.largest_mm = estimate.tcp_sigma_mm.maxCoeff(&gate.axis);
  gate.passed = gate.largest_mm <= max_sigma_mm;
  return gate;
}

}  // namespace tcpcal
