// The linear TCP method: one linear least-squares problem over all poses, needing no pure
// translations. With S = R0^T and u = -R0^T T0, eq. 3 of the paper becomes linear in the
// 15 unknowns (S, u, Pe):
//   S p_i + u - R_i Pe = T_i      (3 equations per pose)
// solved by SVD (columns scaled to unit norm so that millimetre-sized p and unit-sized
// rotations weigh alike); then S is fitted onto SO(3) (FitToRotation) and (u, Pe) re-solved with
// S fixed (6 unknowns). Exact on noise-free data; unweighted, so it initialises `ml`.
#pragma once

#include <string>
#include <vector>

#include "tcpcal/calib/observability.h"
#include "tcpcal/calib/robust_start.h"
#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tcp_fit.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct LinearMethodOptions {
  // Fewest poses: 15 unknowns need 5 poses of 3 equations.
  int min_poses = 5;
  // The design matrix counts as rank-deficient below this ratio of its singular values.
  double rank_tolerance = 1e-10;
  ObservabilityOptions observability;
  bool compute_covariance = true;  // the sandwich covariance
  // EstimateTcpLinear's exclusion of gross outliers before the solve (closed_form_estimate.h);
  // not used by SolveLinearMethod, the estimator alone.
  RobustStartOptions robust_start;
  void Check() const;
};

// The estimator alone. kDegenerate naming the fix when the 15x15 problem is rank-deficient
// (a null direction in Pe: the tilts' message; in S: the points do not span 3-D).
StatusOr<CellAndTcp> SolveLinearMethod(const std::vector<PointSample>& samples,
                                       const LinearMethodOptions& options = {});

// The diagnosis for measured points on a line: names the base axis to add a move along (from
// the pure translations, the poses sharing the most common orientation).
std::string DescribeCollinearMotion(const std::vector<PointSample>& samples);

StatusOr<TcpEstimate> EstimateTcpLinear(const std::vector<PointSample>& samples,
                                        const NoiseModel& noise,
                                        const LinearMethodOptions& options = {});
StatusOr<TcpEstimate> EstimateTcpLinear(const StereoRig& rig,
                                        const std::vector<PixelSample>& pixels,
                                        const NoiseModel& noise,
                                        const LinearMethodOptions& options = {});

}  // namespace tcpcal
