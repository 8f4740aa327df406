// Re-calibration of a tool against a known cell (cell.json), and the rule that refuses it when
// the cell has moved.
//
// With sensor_from_base held at the cell file's value (calib/recalibration.h RecalibrateTcp),
// a few orientation poses give the TCP. The same solve without outlier rejection tests the
// cell: if the sensor or the robot base has moved since the cell file was made, no TCP fits
// every pose and the residuals' chi-square per degree of freedom is far above 1. Rejection is
// off for that test so that it cannot hide a moved cell by dropping the poses that show it.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/cramer_rao_bound.h"
#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/dataset/cell_file.h"
#include "tcpcal/pipeline/dataset_calibration.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

// A re-calibration is refused when the residuals' chi2 per degree of freedom, over every pose
// of a solve without outlier rejection, exceeds this. A right noise model gives chi2/dof ~ 1
// (for 3-4 poses, > 3 with probability < 1 %); real detectors' covariances are often optimistic
// by a factor of 2-3 in variance, and 10 leaves room for that. Measured on simulated paper-2015
// datasets of 4 tilts (25 deg) against a 12-pose cell, with the sensor moved relative to the
// base along the tool axis: 0.17 mm gives 3.7 (accepted; the TCP absorbs part of such a shift
// and came out 0.06 mm off), 0.47 mm gives 26.7 and 0.97 mm 116 (refused); an unmoved sensor
// 0.7-1.4.
inline constexpr double kMovedCellChi2PerDof = 10.0;

// The verdict of the moved-cell test.
enum class CellVerdict {
  kUnchanged,   // chi2/dof <= the threshold
  kMoved,       // chi2/dof above the threshold
  kNoFit,       // the poses admit no TCP with the cell held fixed (fit.status says why)
  kUntestable,  // too few residuals for a degree of freedom (dof <= 0): accepted untested
};

struct CellMovement {
  CellVerdict verdict = CellVerdict::kUntestable;
  double chi2 = 0.0;
  int dof = 0;                // residual dimension (4 px or 3 mm) x poses - 3 (the TCP)
  double chi2_per_dof = 0.0;  // 0 unless dof > 0
  double threshold = kMovedCellChi2PerDof;
  int poses = 0;      // residuals summed
  Status fit_status;  // kNoFit: why the fit failed
};

// The test on the fit without rejection (RecalibrateTcp with reject_outliers = false).
CellMovement AssessCellMovement(const StatusOr<TcpEstimate>& fit_without_rejection,
                                double threshold = kMovedCellChi2PerDof);

// kMoved or kNoFit: the re-calibration must be refused.
bool CellHasMoved(const CellMovement& movement);

// A note when `rig` differs from the one stored in the cell (the cell's sensor_from_base was
// solved with that one); nullopt when the same or when the cell has no rig.
std::optional<std::string> RigChangeNote(const StereoRig& rig, const CellFile& cell);

// A re-calibration from measurements already joined with their poses.
struct Recalibration {
  StatusOr<TcpEstimate> estimate = Status(StatusCode::kNotFound, "not run");  // with rejection
  StatusOr<TcpEstimate> fit_without_rejection = Status(StatusCode::kNotFound, "not run");
  CellMovement movement;
  // The measurements as points, for the cell-TCP cross covariance that cell.json keeps
  // (cell_update.h); empty when a pixel sample does not triangulate (the cross covariance is
  // then left at zero: conservative).
  std::vector<PointSample> points;
};

Recalibration RecalibrateSamples(const StereoRig& rig, const std::vector<PixelSample>& pixels,
                                 const CellFile& cell, const NoiseModel& noise);
Recalibration RecalibrateSamples(const std::vector<PointSample>& points, const CellFile& cell,
                                 const NoiseModel& noise);

struct DatasetRecalibration {
  // One ml result with the cell held fixed, or the tool frame's with several targets (the cell
  // held fixed there too); or why the re-calibration failed, with the solver's message, the
  // usable pose count and the skipped poses.
  StatusOr<DatasetCalibration> calibration = Status(StatusCode::kNotFound, "not run");
  // The TCP target's alone, also when `calibration` failed (its moved-cell test then says
  // whether the cell admits the poses at all).
  Recalibration recalibration;
};

// `calibrate DIR --cell FILE` with FILE present: loads the folder (throws InputError for bad
// input files), notes a rig change, re-calibrates the TCP and, with several targets, the tool
// frame, both with the cell held fixed, and tests the cell. Only options.dataset, noise and
// tool_frame are used.
DatasetRecalibration RecalibrateDataset(const std::filesystem::path& dir,
                                        const DatasetCalibrationOptions& options,
                                        const CellFile& cell);

}  // namespace tcpcal
