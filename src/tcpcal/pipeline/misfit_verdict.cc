#include "tcpcal/pipeline/misfit_verdict.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <type_traits>

#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/calib/tcp_calibration.h"
#include "tcpcal/dataset/pose_reading.h"
#include "tcpcal/util/gaussian_statistics.h"
#include "tcpcal/util/number_format.h"

namespace tcpcal {
namespace {

// Poses whose orientations differ by less than this are taken for one orientation (the pure
// translations of a design without a kind column): far below a tilt, far above rounding.
constexpr double kSameOrientationRad = 1e-4;
// The translations "fit" while the orientation poses do not when their RMS residuals differ by
// at least this factor.
constexpr double kOrientationBlameRatio = 5.0;

// The RMS residual of the linear method on every pose, the poses re-read by `reread` (nullptr:
// as declared); nullopt when it gives no estimate.
template <class Sample>
std::optional<double> LinearRms(const std::vector<Sample>& samples, const StereoRig* rig,
                                const NoiseModel& noise,
                                const std::function<Rigid3(const Rigid3&)>& reread) {
  std::vector<Sample> copy = samples;
  if (reread)
    for (Sample& s : copy) s.base_from_flange = reread(s.base_from_flange);
  TcpCalibrationOptions options;
  options.method = TcpMethod::kLinear;
  options.noise = noise;
  // Every pose, as the reading is: the robust start would leave out the poses a wrong reading
  // spoils (every tilt, for exchanged angles) and compare what is left.
  options.linear.robust_start.enabled = false;
  StatusOr<TcpEstimate> fit = Status(StatusCode::kNotFound, "");
  if constexpr (std::is_same_v<Sample, PixelSample>) {
    fit = CalibrateTcp(*rig, copy, options);
  } else {
    fit = CalibrateTcp(copy, options);
  }
  if (!fit.ok() || !std::isfinite(fit->rms)) return std::nullopt;
  return fit->rms;
}

template <class Sample>
std::vector<MisfitCause> ReadingCauses(const std::vector<Sample>& samples, const MisfitInputs& in,
                                       const std::string& in_unit) {
  std::vector<MisfitCause> causes;
  if (!in.pose_format) return causes;
  const std::optional<double> declared = LinearRms(samples, in.rig, in.noise, nullptr);
  if (!declared) return causes;
  for (const PoseReading& reading : PlausiblePoseReadings(*in.pose_format)) {
    const std::optional<double> rms = LinearRms(samples, in.rig, in.noise, reading.reread);
    if (!rms || !(*rms * kReadingImprovementToName <= *declared)) continue;
    MisfitCause c;
    c.improvement = *declared / std::max(*rms, 1e-12);
    c.cause = "the poses fit " + FormatSignificant(c.improvement, 3) + "x better with " +
              reading.description + " (RMS " + FormatSignificant(*rms, 3) + " against " +
              FormatSignificant(*declared, 3) + " " + in_unit + ", linear method on every pose)";
    c.fix = reading.fix;
    c.pose_format = reading.format;
    causes.push_back(c);
  }
  std::sort(causes.begin(), causes.end(), [](const MisfitCause& a, const MisfitCause& b) {
    return a.improvement > b.improvement;
  });
  return causes;
}

// Which poses are the pure translations: the kind column, else the largest group of one
// orientation (at least 3 poses).
template <class Sample>
std::map<std::string, bool> TranslationIds(const std::vector<Sample>& samples) {
  std::map<std::string, bool> is_translation;
  bool have_kinds = false;
  for (const Sample& s : samples) have_kinds = have_kinds || s.kind.has_value();
  if (have_kinds) {
    for (const Sample& s : samples)
      is_translation[s.id] = s.kind && *s.kind == PoseKind::kTranslation;
    return is_translation;
  }
  size_t best = 0, best_size = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    size_t n = 0;
    for (const Sample& s : samples)
      n += RotationDistance(s.base_from_flange, samples[i].base_from_flange) < kSameOrientationRad;
    if (n > best_size) best = i, best_size = n;
  }
  for (const Sample& s : samples)
    is_translation[s.id] =
        best_size >= 3 &&
        RotationDistance(s.base_from_flange, samples[best].base_from_flange) < kSameOrientationRad;
  return is_translation;
}

template <class Sample>
std::vector<MisfitCause> EvidenceCauses(const TcpEstimate& e, const std::vector<Sample>& samples,
                                        const std::string& unit) {
  const std::map<std::string, bool> is_translation = TranslationIds(samples);
  double sum[2] = {0, 0};
  int n[2] = {0, 0};
  for (const PoseResidual& r : e.residuals) {
    const auto it = is_translation.find(r.id);
    if (it == is_translation.end()) continue;
    sum[it->second] += r.rms * r.rms;
    ++n[it->second];
  }
  std::vector<MisfitCause> causes;
  const double orientation_rms = n[0] > 0 ? std::sqrt(sum[0] / n[0]) : 0.0;
  const double translation_rms = n[1] > 0 ? std::sqrt(sum[1] / n[1]) : 0.0;
  if (n[0] > 0 && n[1] >= 2 && translation_rms * kOrientationBlameRatio <= orientation_rms) {
    const std::string evidence = "the pure translations fit (RMS " +
                                 FormatSignificant(translation_rms, 3) + " " + unit +
                                 ") and the orientation poses do not (RMS " +
                                 FormatSignificant(orientation_rms, 3) + " " + unit + ")";
    causes.push_back(
        {"the pose file's rotations are not written as its format declares (a "
         "quaternion order or Euler convention of another vendor or library): " +
             evidence,
         "check how the exporting program writes rotations against the pose "
         "format's (docs/formats.md, docs/vendor-poses.md)",
         std::nullopt, 0.0});
    causes.push_back({"the target moved on the tool while it tilted",
                      "fix the target rigidly to the tool, and check that no cable pulls it",
                      std::nullopt, 0.0});
  } else {
    causes.push_back(
        {"the poses and the images are not of the same run, or are paired by the "
         "wrong ids",
         "check that each pose's id names its own images (left/<id>.png, "
         "right/<id>.png) and that the pose file is this run's",
         std::nullopt, 0.0});
    causes.push_back(
        {"the rig file is not this rig's (another calibration, or the left and "
         "right cameras exchanged)",
         "calibrate the rig again (calibrate-rig) from board views of these cameras", std::nullopt,
         0.0});
  }
  causes.push_back({"the noise model is far too small",
                    "give the robot's repeatability as its sigma per axis (about the datasheet's "
                    "ISO 9283 pose repeatability / 3.6) and a realistic pixel sigma",
                    std::nullopt, 0.0});
  return causes;
}

// "81 % of the misfit grows with the pose's rotation (a misfit without structure puts that much
// there with probability 1.1e-12)".
std::string DescribeTrendShare(const MisfitVerdict& v) {
  return FormatSignificant(100.0 * v.rotation_trend_share, 2) +
         " % of the misfit grows with the pose's rotation (a misfit without structure puts that "
         "much there with probability " +
         FormatSignificant(v.rotation_trend_share_probability, 2) + ")";
}

// The note on a misfit beyond the gross limit that has a robot's kinematic error's shape.
std::string FarOffKinematicsNote(const MisfitVerdict& v) {
  return "the residuals are " + FormatSignificant(v.factor, 3) +
         " times the noise model, beyond the gross-misfit limit " +
         FormatSignificant(kGrossMisfitFactor) +
         ", but no other reading of the pose file fits better and " + DescribeTrendShare(v) +
         ", as a robot's kinematic error does: the robot's kinematic model is far off (an arm "
         "never calibrated, or after a crash: about 1 mm / 0.1 deg per joint parameter). The TCP "
         "is the one that compensates it near these poses, its sigmas are inflated to the "
         "scatter, and the predicted wander is what the controller will do: measure it with "
         "tcpcal verify. If the arm's kinematics are known good, the data are wrong instead: the "
         "poses' rotations in a convention other than the declared one, poses and images of "
         "different runs, or the wrong rig file";
}

}  // namespace

const char* MisfitLevelName(MisfitLevel level) {
  switch (level) {
    case MisfitLevel::kConsistent:
      return "consistent";
    case MisfitLevel::kModerate:
      return "moderate";
    case MisfitLevel::kGross:
      return "gross";
  }
  return "?";
}

MisfitVerdict JudgeMisfit(const TcpEstimate& estimate, const MisfitInputs& inputs) {
  MisfitVerdict v;
  v.rms = estimate.rms;
  v.unit = estimate.residual_unit;
  if (estimate.dof <= 0 || !std::isfinite(estimate.chi2)) return v;
  v.factor = std::sqrt(estimate.chi2 / estimate.dof);
  // `ml`'s own misfit test (misfit_statistics.h) decided; for the other methods its total half.
  const bool exceeds = estimate.misfit_factor > 0.0 ||
                       ChiSquareCdf(estimate.chi2, estimate.dof) > 1.0 - 0.5 * kMisfitProbability;
  if (!exceeds) return v;
  v.rotation_trend_share = estimate.misfit_trend_share;
  v.rotation_trend_share_probability = estimate.misfit_trend_share_probability;
  v.level = MisfitLevel::kModerate;
  if (v.factor <= kGrossMisfitFactor) return v;
  v.causes = BetterPoseReadings(inputs);
  const bool has_trend = estimate.misfit_trend_share > 0.0;
  if (v.causes.empty() && has_trend &&
      v.rotation_trend_share_probability <= kTrendShareProbability) {
    v.far_off_kinematics = FarOffKinematicsNote(v);
    return v;
  }
  v.level = MisfitLevel::kGross;
  if (!v.causes.empty()) {
    v.not_kinematic = "another reading of the pose file fits better";
  } else if (has_trend) {
    v.not_kinematic = "only " + DescribeTrendShare(v) +
                      ", where a robot's kinematic error "
                      "concentrates it";
  } else {
    v.not_kinematic =
        "this method cannot tell it from a robot's kinematic error (ml's misfit test can)";
  }
  std::vector<MisfitCause> evidence;
  if (inputs.pixels != nullptr && inputs.rig != nullptr) {
    evidence = EvidenceCauses(estimate, *inputs.pixels, v.unit);
  } else if (inputs.points != nullptr) {
    evidence = EvidenceCauses(estimate, *inputs.points, v.unit);
  }
  for (MisfitCause& c : evidence) v.causes.push_back(std::move(c));
  return v;
}

MisfitInputs DatasetMisfitInputs(const ImageDataset& dataset, const NoiseModel& noise,
                                 std::vector<PixelSample>* pixels) {
  *pixels = dataset.Samples();
  MisfitInputs in;
  in.noise = noise;
  in.pixels = pixels;
  in.rig = &dataset.rig;
  in.pose_format = ParsePoseFileFormat(dataset.pose_format);
  return in;
}

MisfitVerdict JudgeMisfit(const TcpEstimate& estimate, const ImageDataset& dataset,
                          const NoiseModel& noise) {
  std::vector<PixelSample> pixels;
  return JudgeMisfit(estimate, DatasetMisfitInputs(dataset, noise, &pixels));
}

std::string DescribeGrossMisfit(const MisfitVerdict& v) {
  return "the residuals are " + FormatSignificant(v.factor, 3) +
         " times the noise model (sqrt(chi2/dof); RMS " + FormatFixed(v.rms, 4) + " " + v.unit +
         "), beyond the gross-misfit limit " + FormatFixed(v.gross_limit, 0) + ", and " +
         v.not_kinematic + ": the result is wrong";
}

std::vector<MisfitCause> BetterPoseReadings(const MisfitInputs& inputs) {
  if (inputs.pixels != nullptr && inputs.rig != nullptr && !inputs.pixels->empty())
    return ReadingCauses(*inputs.pixels, inputs, "px");
  if (inputs.points != nullptr && !inputs.points->empty())
    return ReadingCauses(*inputs.points, inputs, "mm");
  return {};
}

}  // namespace tcpcal
