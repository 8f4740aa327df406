// Which TCP methods a calibration runs, running them on measurements already joined with their
// poses, and the quality gate on the result's sigma.
#pragma once

#include <optional>
#include <vector>

#include "tcpcal/calib/cramer_rao_bound.h"
#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/pipeline/dataset_calibration.h"

namespace tcpcal {

// The chosen method first (it gives the result); with `compare` the other two follow in the
// order ml, paper, linear.
std::vector<TcpMethod> MethodList(TcpMethod chosen, bool compare);

// Each method on the samples (calib/tcp_calibration.h CalibrateTcp), in `methods` order.
std::vector<MethodResult> CalibrateSamples(const StereoRig& rig,
                                           const std::vector<PixelSample>& pixels,
                                           const std::vector<TcpMethod>& methods,
                                           const NoiseModel& noise);
std::vector<MethodResult> CalibrateSamples(const std::vector<PointSample>& points,
                                           const std::vector<TcpMethod>& methods,
                                           const NoiseModel& noise);

// The quality gate: every per-axis TCP sigma within the limit.
struct SigmaGate {
  bool passed = false;
  double limit_mm = 0.0;
  double largest_mm = 0.0;  // the largest per-axis sigma
  int axis = 0;             // of the largest: 0 x, 1 y, 2 z
};

// nullopt when max_sigma_mm <= 0 (no gate).
std::optional<SigmaGate> TcpSigmaGate(const TcpEstimate& estimate, double max_sigma_mm);

}  // namespace tcpcal
