// The misfit test of `ml` (docs/solvers.md, "The misfit test and the predicted wander"): do the
// final residuals exceed the noise model? Two statistics, each at half the test's significance
// (Bonferroni), so that with an exact model the test fails with probability at most
// `significance`:
//
//   total            the whitened chi-square of the fit over every residual component, against
//                    chi-square(dof) (the residual components less the free parameters);
//   rotation trend   a score (Lagrange-multiplier) test, on the 3-D residuals of the measured
//                    points, of one alternative: a flange position error that grows linearly
//                    with the pose's rotation, dT_i = M w_i (M 3x3, w_i the rotation vector of
//                    R_i against the poses' mean rotation). That is the first-order effect of a
//                    robot's kinematic model error over the small workspace of a calibration;
//                    the translations of one orientation carry none of it, and a total over
//                    every pose dilutes it with their pure noise.
//
// The score statistic at the estimate (whitened residuals r, parameter Jacobian J, the
// alternative's Jacobian K, P = I - J (J^T J)^-1 J^T):
//   S = (K^T P r)^T (K^T P K)^+ (K^T P r) ~ chi-square(rank(P K))
// under the model (Rao 1948; e.g. Boos & Stefanski, Essential Statistical Inference, 2013,
// sec. 3.2.4). The part of M the TCP absorbs (R_i Pe turns with w_i: a skew M, to first order)
// drops out of P K: the rank is 6 in the simulated paper design, and up to 9 where the second
// order of large tilts keeps it. S is chi-square with the rank whatever it is.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/outlier_rejection.h"
#include "tcpcal/calib/tcp_fit.h"
#include "tcpcal/calib/tcp_sample.h"

namespace tcpcal {

// The test's default significance, and the start of its warning (which the callers may look
// for).
inline constexpr double kMisfitProbability = 1e-2;
inline constexpr const char* kResidualsExceedNoiseModel = "the residuals exceed the noise model";
// A misfit whose share in the rotation trend a misfit without structure reaches with at most
// this probability (RotationTrendScore::ShareProbability) has a robot's kinematic error's shape
// (docs/solvers.md, "The misfit scale"; pipeline/misfit_verdict.h uses the same probability).
inline constexpr double kTrendShareProbability = 1e-3;

struct MisfitTestOptions {
  // The probability that the test fails for data the noise model describes, in (0, 0.5); each
  // statistic is tested at half of it. 1 %: the false alarms measured on simulated exact
  // robots stay below 2 % (docs/solvers.md).
  double significance = kMisfitProbability;
  void Check() const;
};

struct RotationTrendScore {
  double chi2 = 0.0;  // S above
  int dof = 0;        // rank(P K); 0 when the poses do not turn (no test)
  double p_value = 1.0;
  double residual_chi2 = 0.0;  // |P r|^2: the points' misfit the fit leaves, S's upper bound
  int residual_dof = 0;        // the directions it lies in: 3 per point less the free parameters
  // S / |P r|^2, in [0, 1]: the share of that misfit the trend explains (0 without a test). A
  // robot's kinematic error puts most of it there; a slip in the data (a wrong rig file, poses
  // and images of different runs) does not.
  double Share() const { return dof > 0 && residual_chi2 > 0.0 ? chi2 / residual_chi2 : 0.0; }
  // How often a misfit without structure, spread evenly over the residual_dof directions, puts
  // at least Share() into the trend's dof of them (ChiSquareShareProbability); 1 without a test.
  double ShareProbability() const;
};

// The score test above on the points of the used poses at `at`, each whitened by its own
// covariance plus the robot's pose noise at `at` (PointSampleCovariance). `sensor_from_base_fixed`:
// only the TCP is a free parameter (a known cell). A pose whose covariance is not positive
// definite is left out.
RotationTrendScore ScoreRotationTrend(const std::vector<PointSample>& points, const CellAndTcp& at,
                                      bool sensor_from_base_fixed, const NoiseModel& noise);

struct MisfitTest {
  double chi2 = 0.0;  // the total, with its dof
  int dof = 0;
  double p_value = 1.0;  // P(chi-square(dof) > chi2)
  RotationTrendScore rotation_trend;
  double significance = 0.0;
  bool failed = false;     // either p value below significance / 2
  bool too_small = false;  // the total below its significance / 2 quantile: sigmas pessimistic
};

// The test of the file comment: the fit's total chi2 and dof (pixels or points) with the score
// on `points` (the used poses' measured or triangulated points). CHECKs options.Check().
MisfitTest TestMisfit(double chi2, int dof, const std::vector<PointSample>& points,
                      const CellAndTcp& at, bool sensor_from_base_fixed, const NoiseModel& noise,
                      const MisfitTestOptions& options = {});

// What the test means for an estimate, shared by `ml` (maximum_likelihood.h) and the tool frame
// (tool_frame.h): before any rejection, whether the residuals' trend with the pose's rotation is
// systematic (a robot's kinematic error, which a per-pose test would mistake for bad tilts) or
// one or two poses' own (an outlier in a tilt looks like a trend); after the fit, the outcome:
// the misfit factor, the scale of the covariance the observed scatter supports, and the user's
// warning with the likely causes.

// How many of the worst-fitting poses the first solve's trend must survive to count as
// systematic.
inline constexpr int kTrendPosesLeftOut = 2;

// The points of the poses marked used, matched by id (`points` may lack poses that did not
// triangulate; `ids` and `used` are per pose).
std::vector<PointSample> PointsOfUsedPoses(const std::vector<PointSample>& points,
                                           const std::vector<std::string>& ids,
                                           const std::vector<bool>& used);

// The systematic check of the outlier loop's first solve (OutlierRejectionCallbacks::
// systematic): the rotation trend of the used poses' points at `at`, at half the test's
// significance, which must also fail without the worst-fitting pose (by `pose_chi2`, asked for
// only when the trend fails) and then without the next worst too, up to kTrendPosesLeftOut.
// Returns why the residuals are systematic, or "" when they are not.
std::string DescribeSystematicTrend(const std::vector<PointSample>& points,
                                    const std::vector<std::string>& ids,
                                    const std::vector<bool>& used,
                                    const std::function<double(int pose)>& pose_chi2,
                                    const CellAndTcp& at, bool sensor_from_base_fixed,
                                    const NoiseModel& noise, const MisfitTestOptions& options);

// The poses the per-pose test rejected within inflated_threshold_factor of its threshold (a
// threshold not already inflated: those of a test for gross outliers only are gross), marked in
// `*tested` (which starts as the used poses); their ids in order.
std::vector<std::string> RejectedButNotGross(const OutlierRejection& rejection,
                                             const OutlierRejectionOptions& options,
                                             std::vector<bool>* tested);

struct MisfitOutcome {
  double misfit_factor = 0.0;     // sqrt(chi2 / dof), at least 1, when flagged; else 0
  double covariance_scale = 1.0;  // chi2 / dof (at least 1) when flagged and inflating
  std::string warning;            // "" when there is nothing to say
  // When flagged (TestFinalFit): the tip wander the fit predicts, PredictTipWanderMm of the used
  // poses' points, mm; its clause (DescribePredictedWander) ends the warning.
  std::optional<double> predicted_wander_mm;
  // When flagged: RotationTrendScore::Share() and ShareProbability() over the used poses
  // (TcpEstimate::misfit_trend_share and misfit_trend_share_probability).
  double rotation_trend_share = 0.0;
  double rotation_trend_share_probability = 1.0;
};

// The outcome on the final test. `with_rejected`: the rotation trend over the used poses and
// `rejected_ids` (RejectedButNotGross), when there are any: a kinematic error that concentrates
// in a few tilts makes them look like bad poses, and the fit without them then passes; it flags
// at the trend's half significance too, with a warning that names both causes. `inflate`: scale
// the covariance by chi2 / dof when flagged.
MisfitOutcome OutcomeOfMisfitTest(const MisfitTest& test,
                                  const std::optional<RotationTrendScore>& with_rejected,
                                  const std::vector<std::string>& rejected_ids, bool inflate);

// The final fit's test and its outcome, as `ml` and the tool frame run it: TestMisfit on the fit's
// chi2 and dof and the points of the `used` poses (`points` matched to the poses by `ids`, at
// `at`); the trend again with the poses `rejection` rejected but not as gross outliers
// (RejectedButNotGross under `rejection_options`); OutcomeOfMisfitTest; and, when flagged, the
// predicted wander. Nothing to say when dof <= 0.
MisfitOutcome TestFinalFit(double chi2, int dof, const std::vector<PointSample>& points,
                           const std::vector<std::string>& ids, const std::vector<bool>& used,
                           const OutlierRejection& rejection,
                           const OutlierRejectionOptions& rejection_options, const CellAndTcp& at,
                           bool sensor_from_base_fixed, const NoiseModel& noise,
                           const MisfitTestOptions& options, bool inflate);

// The clause a flagged warning ends with: "; predicted tip wander W mm RMS when the controller
// reorients about this TCP (...)".
std::string DescribePredictedWander(double wander_mm);

}  // namespace tcpcal
