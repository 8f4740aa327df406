// The paper's two-step TCP method, exactly (Liu et al. 2015, section 1, eqs. 3-9):
//  1. Pure translations of one orientation: (P_j - P_k) = R0 (T_j - T_k) (eq. 5) over all
//     pairs, X A = B solved for the rotation X = R0 by SVD (eq. 6: X = V U^T with U, V the
//     singular vectors of A B^T), with the det = +1 fix so that a noisy, nearly planar set can
//     not give a reflection.
//  2. Orientation changes: R0^T (P_j - P_k) - (T_j - T_k) = (R_j - R_k) Pe (eq. 8) over all
//     pairs of orientation poses, stacked and solved by least squares (eq. 9).
//  3. T0 = mean of P_i - R0 (R_i Pe + T_i) over all poses (eq. 3).
// Unweighted, so not optimal: kept as the reference the other methods are compared with.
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

struct PaperMethodOptions {
  // Minimum counts of the two kinds of poses (the paper: 4 translations, "several"
  // orientation changes; 3 is the least for which Pe has no common null direction).
  int min_translation_poses = 4;
  int min_orientation_poses = 3;
  // Poses whose orientation is within this of the translation group's belong to it (deg);
  // robot files print quaternions to 6 decimals (~1e-4 deg).
  double same_orientation_tolerance_deg = 0.01;
  ObservabilityOptions observability;
  // Compute the sandwich covariance (cheap; off only inside Monte-Carlo loops that don't need it).
  bool compute_covariance = true;
  // EstimateTcpPaper's exclusion of gross outliers before the solve (closed_form_estimate.h);
  // not used by SolvePaperMethod, the estimator alone.
  RobustStartOptions robust_start;
  void Check() const;
};

// Which poses are the translations and which the orientation changes. Samples with a kind use
// it (a translation whose orientation differs from the others' is kInvalidArgument);
// those without join the largest group of one orientation, or else the orientation poses.
struct PaperPoseGroups {
  std::vector<int> translations;
  std::vector<int> orientations;
};
StatusOr<PaperPoseGroups> GroupPaperPoses(const std::vector<Rigid3>& base_from_flange,
                                          const std::vector<std::optional<PoseKind>>& kinds,
                                          const std::vector<std::string>& ids,
                                          const PaperMethodOptions& options = {});

// Steps 1-3 on 3-D points without covariance or diagnostics (the estimator itself).
// kDegenerate naming the fix: too few poses of a kind, translations that do not move or are
// collinear, orientation poses with one common rotation axis.
StatusOr<CellAndTcp> SolvePaperMethod(const std::vector<PointSample>& samples,
                                      const PaperMethodOptions& options = {});

// The full estimate with the sandwich covariance and diagnostics, from 3-D points.
StatusOr<TcpEstimate> EstimateTcpPaper(const std::vector<PointSample>& samples,
                                       const NoiseModel& noise,
                                       const PaperMethodOptions& options = {});
// From pixels: triangulated first (TriangulatePixelSamples), residuals reported in px.
StatusOr<TcpEstimate> EstimateTcpPaper(const StereoRig& rig, const std::vector<PixelSample>& pixels,
                                       const NoiseModel& noise,
                                       const PaperMethodOptions& options = {});

}  // namespace tcpcal
