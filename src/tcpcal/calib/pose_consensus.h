// The robot's consistency across poses, found robustly: which of each pose's candidate points
// are the TCP, when some poses hold several candidates (a target and a twin of it that no image
// evidence told apart) and some hold none that fits (a wrong pick, a typo in a pose row).
//
// The model is the linear method's (linear_method.h): the TCP seen at pose i satisfies
//   base_from_sensor * p_in_sensor_i = base_from_flange_i * tcp_in_flange,
// so a candidate's residual is the 3-D distance, in the base frame (mm), between the two sides.
// The search is RANSAC with a least-median-of-squares score (Rousseeuw 1984; Fischler & Bolles
// 1981): random sets of sample_size poses, one random candidate each, solved by the linear
// method; each pose is scored by its nearest candidate, a hypothesis by the median of those
// squared distances, so up to half the poses may be wrong without moving the winner. The winner
// is refined: the residual scale is estimated from the data (the median squared distance of
// the 3-D residuals over the chi-square(3) median, never below the declared noise and never
// above max_scale_mm), the poses
// with a candidate inside inlier_chi2 of that scale are refitted, and so on until the inlier set
// stops changing. The scale is the data's, not the options': a robot whose kinematic model is
// off inflates every pose and keeps them all, while a pose tens of millimetres off is outside.
//
// A pose is never resolved by a tie. A twin on the tool is itself a point fixed to the flange,
// so "the twin at every ambiguous pose" is as rigid as "the target at every ambiguous pose"; only
// the poses that are unambiguous tell them apart. The search is therefore run again with the
// chosen candidates of the ambiguous poses taken away; when that alternative is supported by
// nearly as many poses (within min_support_margin) as the winner, the ambiguous poses are left
// unresolved. So are they when the unambiguous poses themselves disagree (a twin picked while the
// target was hidden is unambiguous too): fewer of them fit the winner than do not, plus the
// margin. A pose with two candidates inside the winner's gate is unresolved too.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/tcp_fit.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/tool/pose_kind.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

// One robot pose with every point that may be its TCP target, in the sensor frame (mm).
struct CandidatePose {
  std::string id;
  Rigid3 base_from_flange;
  std::optional<PoseKind> kind;
  std::vector<Eigen::Vector3d> candidates_in_sensor;  // empty: the pose is left out
};

struct PoseConsensusOptions {
  // Poses per random hypothesis: one more than the linear method's 5, so that a hypothesis is
  // over-determined and a random near-degenerate set scores badly instead of fitting exactly.
  int sample_size = 6;
  // Random hypotheses: at least min_iterations; then stop once the best hypothesis' support
  // makes a missed all-correct set less likely than 1 - confidence, or at max_iterations.
  int min_iterations = 100;
  int max_iterations = 3000;
  double confidence = 0.9999;
  // A candidate is consistent when its squared distance is at most inlier_chi2 scale^2: the
  // chi-square(3) quantile at 1 - 1e-4 (4.6 sigma of a 3-D Gaussian).
  double inlier_chi2 = 21.108;
  // The scale (per axis, mm) never falls below this: the declared noise of a base-frame TCP
  // point (the robot's repeatability and the triangulation's noise). Set by the caller.
  double min_scale_mm = 0.02;
  // ... and never rises above this (mm): a robot with an uncalibrated kinematic model (errors
  // of 1 mm and 0.1 deg in its lengths and angles) fits the paper's design to ~0.5 mm RMS
  // (docs/solvers.md), so a larger scale means a hypothesis that is wrong, not noisy data. It
  // keeps a bad random hypothesis, whose residuals are all large, from looking consistent.
  double max_scale_mm = 2.0;
  // An alternative labelling supported by more than (winner's support - min_support_margin)
  // poses leaves the ambiguous poses unresolved.
  int min_support_margin = 2;
  // Fewest consistent poses for a consensus at all.
  int min_support = 6;
  // A random set, or a refined consistent set, whose points spread less than this (mm, RMS
  // across the second axis of their scatter) is degenerate and not used: points on a line, or
  // at one point as the tilts about the target give, leave the rotation of sensor_from_base
  // free about that line, so they fit one another with a wrong cell and would outvote the
  // poses that fix it. The same bound as MaximumLikelihoodOptions::min_point_spread_mm.
  double min_point_spread_mm = 1.0;
  std::uint64_t seed = 1;  // the search is deterministic for a given seed
  void Check() const;
};

// What the search decided, per pose in input order.
struct PoseConsensus {
  // Index into candidates_in_sensor of the pose's consistent candidate, or one of:
  static constexpr int kOutside = -1;     // no candidate is consistent
  static constexpr int kUnresolved = -2;  // several candidates could be (see file comment)
  static constexpr int kNoCandidate = -3;
  std::vector<int> choice;
  CellAndTcp solution;         // the linear method on the consistent candidates
  double scale_mm = 0.0;       // the residual scale the gate used (per axis)
  double data_scale_mm = 0.0;  // the robust scale the consistent poses show (before the floor)
  int support = 0;             // poses with a consistent (and resolved) candidate
  int hypotheses = 0;          // random sets tried (both searches)
  // When the ambiguous poses were left unresolved: the alternative's support, in words.
  std::string tie;
  // The residual distance (mm) of each pose's nearest candidate at the solution; NaN without
  // candidates.
  std::vector<double> distance_mm;
};

// The search on `poses` (file comment). kDegenerate when fewer than options.min_support poses
// have candidates, or no random set gives a solvable design, or the best consensus holds fewer
// than min_support poses.
StatusOr<PoseConsensus> FindPoseConsensus(const std::vector<CandidatePose>& poses,
                                          const PoseConsensusOptions& options = {});

}  // namespace tcpcal
