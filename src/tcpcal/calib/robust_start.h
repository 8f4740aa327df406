// The robust start of the TCP solvers (docs/solvers.md, "Robust start and the scale of the
// residuals"): before any least-squares estimate, the poses' measured TCP points are searched for
// the largest set a TCP fixed to the flange fits (pose_consensus.h, at the scale the data show),
// so that a gross error in a pose row (a typo of 200 mm, a wrong angle, a swapped image) is named
// and left out instead of pulling the initial estimate, and the solve, off. Up to half the poses
// may be gross outliers. A uniformly inflated set (a robot whose kinematic model is off) keeps
// its poses: the scale is the data's, and the final misfit test says what it is.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/pose_consensus.h"
#include "tcpcal/calib/tcp_fit.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct RobustStartOptions {
  bool enabled = true;
  // The search needs some poses beyond its random sets of PoseConsensusOptions::sample_size to
  // tell an outlier from a pose that merely fails to fit: with fewer poses the start is skipped.
  int min_poses = 8;
  // A pose is a gross outlier only this far (mm) from where the others put its TCP, whatever
  // the scale: the start is against errors that would pull the first estimate off, and the
  // solver's outlier test, at the data's scale and whitened, judges what is closer. The
  // consensus' scale is not enough: its median is a translation's in the paper's design, and a
  // robot's kinematic error grows with the tilt (with 0.3 mm / 0.03 deg errors the tilts sit
  // 0.3-0.5 mm from a consensus of 0.04 mm, simulated cell seed 7). 2 mm is four times the fit
  // residual of an uncalibrated arm (docs/solvers.md).
  double min_outlier_distance_mm = 2.0;
  // The search's settings (its gate at 4.6 sigma: wider gates were measured to keep gross
  // outliers of small designs in, bench/gross_outliers). min_scale_mm is raised to the declared
  // noise.
  PoseConsensusOptions consensus;
  void Check() const;
};

struct RobustStart {
  bool ran = false;
  std::string why_not;                // when !ran
  std::optional<CellAndTcp> initial;  // the consensus' estimate, when found
  std::vector<bool> excluded;         // per sample: a gross outlier
  std::vector<std::string> excluded_ids;
  std::vector<std::string> warnings;  // one per excluded pose
  double scale_mm = 0.0;              // the residual scale of the consensus (per axis)
  // The consensus' residual scale over the declared noise, squared (>= 1): how much larger than
  // the noise model the data's scatter is, over every consistent pose. The solver's outlier test
  // is scaled by at least this (OutlierRejectionOptions::min_scale2).
  double scale2 = 1.0;
};

// The robust start over `samples` (one per pose, in order) given the points triangulated from
// them (`points`, matched by id; a pose without a point is neither used nor excluded). The
// declared noise of a base-frame TCP point (robot repeatability and the points' covariances) is
// the floor of the scale.
RobustStart FindRobustStart(const std::vector<std::string>& sample_ids,
                            const std::vector<PointSample>& points, const NoiseModel& noise,
                            const RobustStartOptions& options);

// The robust start when sensor_from_base is known (re-calibration, the check): every pose alone
// gives the TCP, tcp_i = flange_from_base_i * base_from_sensor * p_in_sensor_i, so the consensus
// is the location most of those agree on: the coordinate-wise median (half the poses may be
// wrong without moving it), the scale from the median squared distance to it (never below the
// declared noise), then the mean of the poses inside the gate. A pose is a gross outlier when it
// lies outside the gate and at least min_outlier_distance_mm from the consensus. Needs three
// poses (of two, neither can be told wrong); options.min_poses is not used here.
RobustStart FindRobustStartKnownCell(const std::vector<std::string>& sample_ids,
                                     const std::vector<PointSample>& points,
                                     const Rigid3& sensor_from_base, const NoiseModel& noise,
                                     const RobustStartOptions& options);

// The samples the robust start kept, in order.
template <typename Sample>
std::vector<Sample> KeptSamples(const std::vector<Sample>& samples, const RobustStart& start) {
  std::vector<Sample> kept;
  for (size_t i = 0; i < samples.size(); ++i)
    if (i >= start.excluded.size() || !start.excluded[i]) kept.push_back(samples[i]);
  return kept;
}

// A status after the robust start left gross outliers out: says which, since the design without
// them is what failed. `status` unchanged when ok or nothing was excluded.
Status AfterExclusions(const Status& status, const std::vector<std::string>& excluded);

}  // namespace tcpcal
