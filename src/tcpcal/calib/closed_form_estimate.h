// What the closed-form TCP methods (the paper's, paper_method.h; the linear one,
// linear_method.h) share around their solvers: the design checks before the solve, the
// observability analysis at the solution, the sandwich covariance of the estimator
// (tcp_fit.h), and the residuals of every pose, in mm for point samples and in px for pixel
// samples (which are triangulated first). Before the solve, the robust start (robust_start.h)
// leaves out the poses that are gross outliers, names them in the warnings and the rejected
// poses, and says so when the design left is what fails.
#pragma once

#include <vector>

#include "tcpcal/calib/observability.h"
#include "tcpcal/calib/robust_start.h"
#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tcp_fit.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct ClosedFormMethod {
  TcpMethod method = TcpMethod::kLinear;
  // The solver: points in, (sensor_from_base, Pe) out.
  PointEstimator solve;
  // Fewest poses CheckTcpDesign accepts before the solve (a method may count its own kinds).
  int min_poses = 3;
  ObservabilityOptions observability;
  // Compute the sandwich covariance (one extra solve per coordinate of every sample).
  bool compute_covariance = true;
  RobustStartOptions robust_start;
};

// The method on point samples: residuals in mm.
StatusOr<TcpEstimate> EstimateClosedForm(const ClosedFormMethod& method,
                                         const std::vector<PointSample>& samples,
                                         const NoiseModel& noise);

// The method on pixel samples: triangulated first (TriangulatePixelSamples), residuals in px.
StatusOr<TcpEstimate> EstimateClosedForm(const ClosedFormMethod& method, const StereoRig& rig,
                                         const std::vector<PixelSample>& pixels,
                                         const NoiseModel& noise);

}  // namespace tcpcal
