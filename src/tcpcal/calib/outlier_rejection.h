// The outlier rejection of the maximum-likelihood solvers (the TCP's, maximum_likelihood.h, and
// the tool frame's, tool_frame.h; docs/solvers.md, "Robustness"), one loop for both:
//
//   solve (under a robust loss when rejecting); then, while rejecting:
//     the worst used pose by its chi-square test (whitened squared residual against the
//     (1 - alpha) quantile of chi-square with its dof, times the data's own scale below);
//     stop when it passes;
//     keep it, with a warning, when rejecting it would leave fewer than min_poses poses or
//     when the design without it fails the observability check (the reason is the check's);
//     otherwise reject it and solve again (robust);
//   finally a plain least-squares solve on the inliers: the ML estimate whose covariance the
//   solvers report.
//
// "Worst" is the smallest upper-tail probability P(chi-square(dof) > chi2); between poses of
// the same dof that is the largest chi2, which also orders the gross outliers whose tail
// probabilities underflow to 0 (between different dofs those go by the largest chi2 / dof). A
// pose whose chi2 is not finite (not predictable, e.g. behind a camera) is the worst of all.
//
// The scale (docs/solvers.md, "Robust start and the scale of the residuals"): a gross outlier is
// one far outside the bulk of the data at the scale the data show, not at the scale the noise
// model declares. With scale_from_data, the threshold is multiplied by
//   scale2 = max(1, median over the used poses of chi2_i / (median of chi-square(dof_i) * c)),
// c = 1 - num_parameters / (total residual components), the share of the residuals' dof the
// fit leaves. A set whose residuals are all inflated alike (a kinematic error of the robot, a
// noise model set too low) then keeps its poses, and the final misfit test (the solver's) says
// so; a pose far from the bulk is still rejected.
//
// The solvers supply the problem as callbacks that share their current estimate: `solve`
// updates it, `fit` and `observable` read it.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tcpcal/util/status.h"

namespace tcpcal {

struct OutlierRejectionOptions {
  // false: no test, two plain solves (the first is not robust either).
  bool reject_outliers = true;
  // A pose is an outlier when P(chi-square(dof) > its chi2) < this, in (0, 1).
  double outlier_probability = 1e-3;
  // Never reject below this many used poses (>= 1).
  int min_poses = 5;
  // The unit of PoseChiSquare::rms in the messages: "px" or "mm".
  std::string residual_unit = "px";
  // Scale the test by the data's own chi-square scale (above); false: the noise model's.
  bool scale_from_data = true;
  // The estimated parameters, for the residual dof of the scale (9 for a TCP and a cell).
  int num_parameters = 0;
  // A floor of scale2 (>= 1), e.g. the scale a robust start measured over every pose before any
  // was rejected: the median above is of the poses still used, and a systematic error that
  // grows with the tilt (a robot's kinematic error) would otherwise shrink it with each tilt
  // rejected, and reject the next.
  double min_scale2 = 1.0;
  // When the data's scale at the first solve, before any rejection, exceeds this (residuals 1.4x
  // the noise model over the bulk of the poses), the residuals are inflated across the board: a
  // systematic error (a robot's kinematic model, a noise model set too low) that grows with the
  // tilt, which a per-pose test would mistake for outlying tilts and reject into a weaker design.
  // The test is then made inflated_threshold_factor times more lenient (10 x in residual: only
  // a gross outlier is rejected, the kind the robust start would have named) and the summary
  // says why. For data that fit the model the median-based scale exceeds 2 by chance in about
  // 0.1 % of 12-pose sets.
  double max_scale2_to_test = 2.0;
  double inflated_threshold_factor = 100.0;
  // Poses left out from the start (e.g. gross outliers of a robust start): never used, never
  // tested. Empty, or one entry per pose.
  std::vector<bool> excluded;
  void Check() const;
};

// One pose's chi-square at the current estimate (report/ has the full per-pose PoseFit).
struct PoseChiSquare {
  double chi2 = 0.0;  // whitened squared residual; infinity when the pose cannot be predicted
  int dof = 0;        // its number of residual components (>= 1)
  double rms = 0.0;   // RMS of its raw residual components (residual_unit)
};

struct OutlierRejectionCallbacks {
  // Solves on the poses marked used, under a robust loss when `robust`.
  std::function<Status(const std::vector<bool>& used, bool robust)> solve;
  // Pose i's fit at the current estimate.
  std::function<PoseChiSquare(int i)> fit;
  // Whether the poses marked used still determine the estimate, judged at the current one: ok,
  // or why not with the fix (kDegenerate).
  std::function<Status(const std::vector<bool>& used)> observable;
  // Optional: at the first solve, before any rejection, why the residuals of the used poses
  // show a systematic error (e.g. one that grows with the pose's rotation, misfit_statistics.h), or
  // "" when they do not. A systematic error makes the test look only for gross outliers, as an
  // inflated scale does (max_scale2_to_test).
  std::function<std::string(const std::vector<bool>& used)> systematic;
};

// A pose that failed the outlier test.
struct OutlierVerdict {
  int index = 0;
  std::string id;
  PoseChiSquare fit;
  double threshold = 0.0;  // the chi-square quantile it exceeded
  bool rejected = false;   // false: kept, for `reason`
  // The warning the solvers pass on: "rejected pose 3 as an outlier: chi2 ... > ..., RMS
  // residual ... px", or "pose 3 fails the outlier test (...) but was kept: ...".
  std::string reason;
};

struct OutlierRejection {
  std::vector<bool> used;  // per pose, after the rejections
  double scale2 = 1.0;     // the data's chi-square scale at the end
  // Set when the test was made lenient because the residuals were inflated across the board.
  std::string not_tested;
  std::vector<OutlierVerdict> verdicts;          // in the order they were reached
  std::vector<std::string> RejectedIds() const;  // in order of rejection
  std::vector<std::string> Warnings() const;     // every verdict's reason, in order
};

// Runs the loop above over the poses named pose_ids (all used at the start). A failed solve
// ends it with that status. CHECKs options.Check() and that every callback is set.
StatusOr<OutlierRejection> SolveRejectingOutliers(const std::vector<std::string>& pose_ids,
                                                  const OutlierRejectionOptions& options,
                                                  const OutlierRejectionCallbacks& callbacks);

// `status` after `rejected` poses were rejected as outliers: unchanged when none were, else
// with how many and which, and that many rejections usually mean a systematic error rather
// than bad poses. For a design that turns out undetermined only after rejection.
Status AfterRejections(const Status& status, const std::vector<std::string>& rejected);

}  // namespace tcpcal
