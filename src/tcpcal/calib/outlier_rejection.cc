#include "tcpcal/calib/outlier_rejection.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "tcpcal/util/check.h"
#include "tcpcal/util/gaussian_statistics.h"
#include "tcpcal/util/number_format.h"
#include "tcpcal/util/robust_statistics.h"

namespace tcpcal {
namespace {

// A pose's test: its fit and its upper-tail probability (0 when its chi2 is not finite).
struct Tested {
  int index = -1;
  PoseChiSquare fit;
  double tail = 1.0;
};

bool Worse(const Tested& a, const Tested& b) {
  const bool a_finite = std::isfinite(a.fit.chi2), b_finite = std::isfinite(b.fit.chi2);
  if (a_finite != b_finite) return !a_finite;
  if (!a_finite) return false;
  if (a.fit.dof == b.fit.dof) return a.fit.chi2 > b.fit.chi2;
  if (a.tail != b.tail) return a.tail < b.tail;
  return a.fit.chi2 / a.fit.dof > b.fit.chi2 / b.fit.dof;
}

// The data's chi-square scale over the used poses (see the header), >= 1.
double DataScale2(const std::vector<PoseChiSquare>& fits, int num_parameters) {
  if (fits.empty()) return 1.0;
  std::vector<double> ratios;
  int components = 0;
  for (const PoseChiSquare& f : fits) {
    components += f.dof;
    ratios.push_back(std::isfinite(f.chi2) ? f.chi2 / ChiSquareMedian(f.dof)
                                           : std::numeric_limits<double>::infinity());
  }
  const double left = 1.0 - static_cast<double>(num_parameters) / components;
  if (left <= 0.05) return 1.0;  // too few residuals beyond the parameters to judge a scale
  const double scale2 = Median(ratios) / left;
  return std::isfinite(scale2) ? std::max(1.0, scale2) : 1.0;
}

}  // namespace

void OutlierRejectionOptions::Check() const {
  TCPCAL_CHECK(outlier_probability > 0.0 && outlier_probability < 1.0);
  TCPCAL_CHECK(min_poses >= 1);
  TCPCAL_CHECK(num_parameters >= 0);
  TCPCAL_CHECK(std::isfinite(min_scale2) && min_scale2 >= 1.0);
  TCPCAL_CHECK(max_scale2_to_test >= 1.0 && inflated_threshold_factor >= 1.0);
}

std::vector<std::string> OutlierRejection::RejectedIds() const {
  std::vector<std::string> ids;
  for (const OutlierVerdict& v : verdicts)
    if (v.rejected) ids.push_back(v.id);
  return ids;
}

std::vector<std::string> OutlierRejection::Warnings() const {
  std::vector<std::string> out;
  for (const OutlierVerdict& v : verdicts) out.push_back(v.reason);
  if (!not_tested.empty()) out.push_back(not_tested);
  return out;
}

StatusOr<OutlierRejection> SolveRejectingOutliers(const std::vector<std::string>& pose_ids,
                                                  const OutlierRejectionOptions& options,
                                                  const OutlierRejectionCallbacks& callbacks) {
  options.Check();
  TCPCAL_CHECK(callbacks.solve && callbacks.fit && callbacks.observable);
  TCPCAL_CHECK(options.excluded.empty() || options.excluded.size() == pose_ids.size());
  OutlierRejection out;
  out.used.assign(pose_ids.size(), true);
  for (size_t i = 0; i < options.excluded.size(); ++i) out.used[i] = !options.excluded[i];
  Status s = callbacks.solve(out.used, options.reject_outliers);
  if (!s.ok()) return s;
  bool checked_systematic = false;
  while (options.reject_outliers) {
    Tested worst;
    int n_used = 0;
    std::vector<PoseChiSquare> fits;
    for (size_t i = 0; i < pose_ids.size(); ++i) {
      if (!out.used[i]) continue;
      ++n_used;
      Tested t{static_cast<int>(i), callbacks.fit(static_cast<int>(i)), 0.0};
      TCPCAL_CHECK(t.fit.dof >= 1);
      if (std::isnan(t.fit.chi2)) t.fit.chi2 = std::numeric_limits<double>::infinity();
      fits.push_back(t.fit);
      if (worst.index < 0 || Worse(t, worst)) worst = t;
    }
    if (worst.index < 0) break;
    out.scale2 = std::max(options.min_scale2,
                          options.scale_from_data ? DataScale2(fits, options.num_parameters) : 1.0);
    if (out.verdicts.empty() && out.not_tested.empty() && out.scale2 > options.max_scale2_to_test) {
      out.not_tested =
          "the poses were tested only for gross outliers: the residuals are " +
          FormatSignificant(std::sqrt(out.scale2), 3) +
          " x the noise model over the bulk of the poses, a systematic error (the robot's "
          "kinematic model, or a noise model set too low) that a finer per-pose test would "
          "mistake for bad poses";
    }
    if (out.verdicts.empty() && out.not_tested.empty() && !checked_systematic &&
        callbacks.systematic) {
      checked_systematic = true;
      const std::string why = callbacks.systematic(out.used);
      if (!why.empty()) out.not_tested = "the poses were tested only for gross outliers: " + why;
    }
    const double leniency = out.not_tested.empty() ? 1.0 : options.inflated_threshold_factor;
    if (std::isfinite(worst.fit.chi2)) {
      worst.tail = 1.0 - ChiSquareCdf(worst.fit.chi2 / out.scale2, worst.fit.dof);
    }
    const double threshold =
        ChiSquareQuantile(1.0 - options.outlier_probability, worst.fit.dof) * out.scale2 * leniency;
    if (worst.fit.chi2 <= threshold) break;

    OutlierVerdict v{worst.index, pose_ids[worst.index], worst.fit, threshold, false, ""};
    const std::string& id = v.id;
    const std::string dof = std::to_string(worst.fit.dof);
    if (n_used - 1 < options.min_poses) {
      v.reason = "pose " + id + " fails the outlier test (chi2 " +
                 FormatSignificant(worst.fit.chi2) + " > " + FormatSignificant(threshold) +
                 ", dof " + dof + ") but was kept: rejecting it would leave fewer than " +
                 std::to_string(options.min_poses) + " poses";
      out.verdicts.push_back(v);
      break;
    }
    std::vector<bool> trial = out.used;
    trial[worst.index] = false;
    const Status observable = callbacks.observable(trial);
    if (!observable.ok()) {
      v.reason = "pose " + id + " fails the outlier test (chi2 " +
                 FormatSignificant(worst.fit.chi2) + ") but was kept: without it " +
                 observable.message();
      out.verdicts.push_back(v);
      break;
    }
    out.used = trial;
    v.rejected = true;
    v.reason =
        "rejected pose " + id + " as an outlier: chi2 " + FormatSignificant(worst.fit.chi2, 4) +
        " > " + FormatSignificant(threshold, 4) + " (dof " + dof + ", p < " +
        FormatSignificant(options.outlier_probability) +
        (out.scale2 > 1.0 ? ", at the residuals' own scale " + FormatSignificant(out.scale2) + " x"
                          : std::string()) +
        "), RMS residual " + FormatSignificant(worst.fit.rms, 4) + " " + options.residual_unit;
    out.verdicts.push_back(v);
    s = callbacks.solve(out.used, true);
    if (!s.ok()) return s;
  }
  // The final solve is plain least squares on the inliers: the ML estimate under the noise
  // model, whose covariance is the one reported.
  s = callbacks.solve(out.used, false);
  if (!s.ok()) return s;
  return out;
}

Status AfterRejections(const Status& status, const std::vector<std::string>& rejected) {
  if (rejected.empty() || status.ok()) return status;
  std::string ids;
  for (const std::string& id : rejected) ids += (ids.empty() ? "" : ", ") + id;
  return Status(status.code(),
                status.message() + " (after rejecting " + std::to_string(rejected.size()) +
                    " poses as outliers: " + ids +
                    "; that many rejections usually mean a systematic error, e.g. uncorrected "
                    "centres, a wrong marker diameter or rig, or a noise model set too low, "
                    "rather than bad poses)");
}

}  // namespace tcpcal
