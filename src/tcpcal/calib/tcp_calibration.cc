#include "tcpcal/calib/tcp_calibration.h"

namespace tcpcal {

void TcpCalibrationOptions::Check() const {
  noise.Check();
  paper.Check();
  linear.Check();
  ml.Check();
}

StatusOr<TcpEstimate> CalibrateTcp(const StereoRig& rig, const std::vector<PixelSample>& pixels,
                                   const TcpCalibrationOptions& options) {
  options.Check();
  switch (options.method) {
    case TcpMethod::kPaper:
      return EstimateTcpPaper(rig, pixels, options.noise, options.paper);
    case TcpMethod::kLinear:
      return EstimateTcpLinear(rig, pixels, options.noise, options.linear);
    case TcpMethod::kMaximumLikelihood:
      return EstimateTcpMaximumLikelihood(rig, pixels, options.noise, options.ml);
  }
  return InvalidArgument("unknown method");
}

StatusOr<TcpEstimate> CalibrateTcp(const std::vector<PointSample>& points,
                                   const TcpCalibrationOptions& options) {
  options.Check();
  switch (options.method) {
    case TcpMethod::kPaper:
      return EstimateTcpPaper(points, options.noise, options.paper);
    case TcpMethod::kLinear:
      return EstimateTcpLinear(points, options.noise, options.linear);
    case TcpMethod::kMaximumLikelihood:
      return EstimateTcpMaximumLikelihood(points, options.noise, options.ml);
  }
  return InvalidArgument("unknown method");
}

}  // namespace tcpcal
