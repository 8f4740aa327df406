// One entry point for a TCP calibration: picks the method (`ml` by default, `linear`, `paper`)
// for pixel or 3-D point samples, so that callers (the CLI, the dataset pipeline) need not know
// each solver's options. docs/solvers.md describes the methods.
#pragma once

#include <vector>

#include "tcpcal/calib/linear_method.h"
#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/calib/paper_method.h"
#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct TcpCalibrationOptions {
  TcpMethod method = TcpMethod::kMaximumLikelihood;
  NoiseModel noise;             // pixel / point / robot noise (weights and covariances)
  PaperMethodOptions paper;     // for method kPaper
  LinearMethodOptions linear;   // for kLinear (and ml's initialisation: ml.linear)
  MaximumLikelihoodOptions ml;  // for kMaximumLikelihood
  void Check() const;
};

StatusOr<TcpEstimate> CalibrateTcp(const StereoRig& rig, const std::vector<PixelSample>& pixels,
                                   const TcpCalibrationOptions& options = {});
StatusOr<TcpEstimate> CalibrateTcp(const std::vector<PointSample>& points,
                                   const TcpCalibrationOptions& options = {});

}  // namespace tcpcal
