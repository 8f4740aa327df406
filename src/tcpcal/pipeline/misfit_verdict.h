// The one scale on which a calibration's final residuals are judged against its noise model,
// and what a gross misfit is most likely caused by. docs/solvers.md, "The misfit scale".
//
// The figure is f = sqrt(chi2 / dof) of the chosen method's final fit (1 when the residuals are
// the size the noise model predicts):
//   consistent  the misfit test passed (`ml`: calib/misfit_statistics.h; the other methods: chi2
//               within its 1 - kMisfitProbability / 2 quantile): nothing to say.
//   moderate    beyond it, f <= kGrossMisfitFactor: what a robot's kinematic error over the
//               calibration's small workspace, or an optimistic noise model, gives. The solver's
//               warning names the factor and (ml) inflates the sigmas by it; the result stands.
//   gross       f > kGrossMisfitFactor and not a robot's kinematic error: another reading of
//               the pose file fits better (dataset/pose_reading.h), or the misfit does not
//               follow the pose's rotation (its share there no larger than a misfit without
//               structure puts by chance at kTrendShareProbability, or no trend statistic:
//               methods other than `ml`). The
//               result is marked failed (the CLI exits 1) with the likely causes ranked.
//               Beyond the limit but following the rotation, with no better reading, the misfit
//               is an arm whose kinematic model is far off: moderate, with a note that says so.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/misfit_statistics.h"
#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/pipeline/image_dataset.h"

namespace tcpcal {

// Above this f the misfit is gross unless a robot's kinematic error explains it. Measured on the
// simulated paper-2015 cell with the default noise model (robot repeatability 0.02 mm /
// 0.002 deg; docs/solvers.md, "The misfit scale"): clean data f = 0.9-1.0; kinematic errors of
// 0.3 mm / 0.03 deg per joint parameter f up to 12, of 1 mm / 0.1 deg (an arm never calibrated)
// median 14-15 and up to 41-48, beyond 25 in 4-10 % of arms; the quaternions written x, y, z, w
// f = 46 (14.6 px RMS, seeds 1-5); a right camera's principal point 20 px off f = 25.
inline constexpr double kGrossMisfitFactor = 25.0;
// A misfit beyond kGrossMisfitFactor is a robot's kinematic error, not a slip in the data, when
// no other reading of the pose file fits better and the share of it that follows the pose's
// rotation (TcpEstimate::misfit_trend_share) is one a misfit without structure reaches with at
// most kTrendShareProbability (misfit_statistics.h; misfit_trend_share_probability). Measured
// among the arms beyond the
// limit at 1 mm / 0.1 deg (docs/solvers.md, "The misfit scale"): shares 0.63-0.94 with 12 tilts of
// 25 deg, 0.65-0.92 with the paper's 6, 0.41-0.93 with 12 of 40 deg; a rig file off (a principal
// point 20-40 px or a focal length 2 % off): at most 0.014.
// Another reading of the pose file is named as the cause when its RMS residual is at least this
// many times smaller than the declared reading's (both fitted by the linear method on every pose).
inline constexpr double kReadingImprovementToName = 10.0;

enum class MisfitLevel { kConsistent, kModerate, kGross };
const char* MisfitLevelName(MisfitLevel level);  // "consistent", "moderate", "gross"

struct MisfitCause {
  std::string cause;  // what is likely wrong, with the evidence
  std::string fix;    // what to do about it (empty when `pose_format` is the fix)
  // When the fix is to read the pose file with this format.
  std::optional<PoseFileFormat> pose_format;
  // For another reading of the pose file: the declared reading's RMS over this one's (>= 1).
  double improvement = 0.0;
};

struct MisfitVerdict {
  MisfitLevel level = MisfitLevel::kConsistent;
  double factor = 0.0;  // f = sqrt(chi2 / dof); 0 without residual dof
  double gross_limit = kGrossMisfitFactor;
  double rms = 0.0;         // the fit's RMS residual component
  std::string unit = "px";  // of rms
  // The share of the misfit that follows the pose's rotation (TcpEstimate::misfit_trend_share);
  // 0 when the method has no such statistic or the residuals fit; and how often a misfit without
  // structure puts that much there (1 then).
  double rotation_trend_share = 0.0;
  double rotation_trend_share_probability = 1.0;
  // Gross only: the likely causes, most likely first.
  std::vector<MisfitCause> causes;
  // Gross only: why the misfit is not a robot's kinematic error ("another reading of the pose
  // file fits better", "only 0.1 % of it follows the pose's rotation ...").
  std::string not_kinematic;
  // Moderate beyond the gross limit only: the note that the misfit is an arm whose kinematic
  // model is far off, what that means for the TCP, and the causes should the arm be known good.
  std::string far_off_kinematics;
};

// What the verdict may re-solve: the samples the estimate was fitted to (pixels with their rig,
// or points) and the pose file's declared format, whose other readings are tried.
struct MisfitInputs {
  const StereoRig* rig = nullptr;
  const std::vector<PixelSample>* pixels = nullptr;  // with rig
  const std::vector<PointSample>* points = nullptr;  // instead of pixels
  std::optional<PoseFileFormat> pose_format;         // nullopt: no other reading tried
  NoiseModel noise;
};

// The level of `estimate`'s fit on the scale above and, when gross, the ranked causes: another
// reading of the pose file that fits kReadingImprovementToName times better; then, when the
// translations fit and the orientation poses do not, the orientations' causes (a convention other
// than the declared one, a tool or work object active when the poses were recorded, a target that
// moved on the tool), else the pairing's (poses and images of different runs, the wrong rig
// file); the noise model last.
MisfitVerdict JudgeMisfit(const TcpEstimate& estimate, const MisfitInputs& inputs);

// The inputs of an estimate from a dataset folder: the dataset's samples (held in `pixels`) and
// rig, with the pose format its poses were read in.
MisfitInputs DatasetMisfitInputs(const ImageDataset& dataset, const NoiseModel& noise,
                                 std::vector<PixelSample>* pixels);

// JudgeMisfit on DatasetMisfitInputs.
MisfitVerdict JudgeMisfit(const TcpEstimate& estimate, const ImageDataset& dataset,
                          const NoiseModel& noise);

// The one-line verdict of a gross misfit: "the residuals are 46.1 times the noise model
// (sqrt(chi2/dof); RMS 14.6094 px), beyond the gross-misfit limit 25, and another reading of the
// pose file fits better: the result is wrong".
std::string DescribeGrossMisfit(const MisfitVerdict& verdict);

// The other readings of the pose file (dataset/pose_reading.h) that fit at least
// kReadingImprovementToName times better than the declared one, best first; empty without a
// pose format or samples. JudgeMisfit's first causes, and on their own the likely cause of a
// solve that failed: a pose file misread makes the robust start exclude the poses it turned, and
// the design left is then refused with a fix (more tilts) that is not the cause.
std::vector<MisfitCause> BetterPoseReadings(const MisfitInputs& inputs);

}  // namespace tcpcal
