#include "tcpcal/pipeline/recalibration.h"

#include <utility>

#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/calib/recalibration.h"
#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

MaximumLikelihoodOptions NoRejection() {
  MaximumLikelihoodOptions options;
  options.reject_outliers = false;
  return options;
}

}  // namespace

CellMovement AssessCellMovement(const StatusOr<TcpEstimate>& fit_without_rejection,
                                double threshold) {
  TCPCAL_CHECK(threshold > 0.0);
  CellMovement m;
  m.threshold = threshold;
  if (!fit_without_rejection.ok()) {
    m.verdict = CellVerdict::kNoFit;
    m.fit_status = fit_without_rejection.status();
    return m;
  }
  const TcpEstimate& e = *fit_without_rejection;
  const int dim = e.residual_unit == "px" ? 4 : 3;
  for (const PoseResidual& r : e.residuals) m.chi2 += r.chi2;
  m.poses = static_cast<int>(e.residuals.size());
  m.dof = dim * m.poses - 3;
  if (m.dof <= 0) {
    m.verdict = CellVerdict::kUntestable;
    return m;
  }
  m.chi2_per_dof = m.chi2 / m.dof;
  m.verdict = m.chi2_per_dof <= threshold ? CellVerdict::kUnchanged : CellVerdict::kMoved;
  return m;
}

bool CellHasMoved(const CellMovement& movement) {
  return movement.verdict == CellVerdict::kMoved || movement.verdict == CellVerdict::kNoFit;
}

std::optional<std::string> RigChangeNote(const StereoRig& rig, const CellFile& cell) {
  if (!cell.rig) return std::nullopt;
  const bool same = rig.left.GetParams() == cell.rig->left.GetParams() &&
                    rig.right.GetParams() == cell.rig->right.GetParams() &&
                    (rig.right_from_left.translation - cell.rig->right_from_left.translation)
                            .cwiseAbs()
                            .maxCoeff() < 1e-9;
  if (same) return std::nullopt;
  return "the stereo rig differs from the one stored in the cell file (" + cell.rig->name +
         "): if the sensor was re-calibrated, its frame may have moved; run a full calibration "
         "with a new cell file";
}

Recalibration RecalibrateSamples(const StereoRig& rig, const std::vector<PixelSample>& pixels,
                                 const CellFile& cell, const NoiseModel& noise) {
  Recalibration r;
  r.estimate = RecalibrateTcp(rig, pixels, cell.Known(), noise);
  r.fit_without_rejection = RecalibrateTcp(rig, pixels, cell.Known(), noise, NoRejection());
  r.movement = AssessCellMovement(r.fit_without_rejection);
  // The same to first order as the pixels for the cross covariance.
  StatusOr<std::vector<PointSample>> points = TriangulatePixelSamples(rig, pixels, noise);
  if (points.ok()) r.points = std::move(points).value();
  return r;
}

Recalibration RecalibrateSamples(const std::vector<PointSample>& points, const CellFile& cell,
                                 const NoiseModel& noise) {
  Recalibration r;
  r.estimate = RecalibrateTcp(points, cell.Known(), noise);
  r.fit_without_rejection = RecalibrateTcp(points, cell.Known(), noise, NoRejection());
  r.movement = AssessCellMovement(r.fit_without_rejection);
  r.points = points;
  return r;
}

DatasetRecalibration RecalibrateDataset(const std::filesystem::path& dir,
                                        const DatasetCalibrationOptions& options,
                                        const CellFile& cell) {
  DatasetRecalibration out;
  DatasetCalibration c;
  c.dataset = LoadImageDataset(dir, options.dataset);
  if (std::optional<std::string> note = RigChangeNote(c.dataset.rig, cell))
    c.dataset.notes.push_back(*note);
  const std::vector<PixelSample> samples = c.dataset.Samples();
  out.recalibration = RecalibrateSamples(c.dataset.rig, samples, cell, options.noise);
  c.results.push_back({TcpMethod::kMaximumLikelihood, out.recalibration.estimate});
  ToolFrameOptions frame = options.tool_frame;
  frame.known_sensor_from_base = cell.sensor_from_base;
  frame.known_sensor_from_base_covariance = cell.sensor_from_base_covariance;
  AdoptToolFrame(SolveToolFrame(c.dataset, options.noise, frame), &c);
  const Status& first = c.results.front().estimate.status();
  if (!first.ok()) {
    out.calibration = Status(
        first.code(), "re-calibration: " + first.message() + c.dataset.UsableNote(samples.size()));
    return out;
  }
  out.calibration = std::move(c);
  return out;
}

}  // namespace tcpcal
