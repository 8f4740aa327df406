// What a calibration writes into cell.json, and when (docs/formats.md "cell.json").
//
// A full calibration (no cell file yet) writes a new cell: the rig, sensor_from_base with its
// covariance and the tool, with the tool frame's orientation when several targets gave one. A
// re-calibration keeps the cell and replaces the tool: the new TCP and its covariance, the
// cell-TCP cross covariance over the poses it used (so that a later check counts the cell's
// uncertainty once), and the orientation from the tool frame, or, without one, the stored
// orientation is dropped rather than kept stale beside a new TCP. Nothing is written when the
// calibration failed, its quality gate failed, or the cell has moved.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/cramer_rao_bound.h"
#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/calib/tool_frame.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/dataset/cell_file.h"
#include "tcpcal/pipeline/recalibration.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct CellUpdateInputs {
  // The calibration's first result (a re-calibration's, with the cell held fixed).
  const StatusOr<TcpEstimate>* estimate = nullptr;
  // The tool frame of a multi-target dataset when it succeeded; nullptr otherwise.
  const ToolFrameEstimate* tool_frame = nullptr;
  // A full calibration's rig (nullopt for 3-D points).
  std::optional<StereoRig> rig;
  // Re-calibration only: the moved-cell test, and the measurements as points (Recalibration).
  std::optional<CellMovement> movement;
  std::vector<PointSample> recalibration_points;
  NoiseModel noise;  // the re-calibration's, for the cross covariance
  // false when the quality gate failed.
  bool gate_passed = true;
  std::string tool_name = "tool";
  // The user's tool-frame convention (target ids); a re-calibration keeps the stored one when
  // both are empty.
  std::string z_from, x_toward;
  std::string input;  // the dataset folder or measurement file
  std::string utc;    // ISO 8601 time of the calibration
};

struct CellUpdate {
  CellFile cell;
  bool created = false;  // a new cell (full calibration) rather than an updated tool
  // A re-calibration without a tool frame dropped the orientation the cell file stored.
  bool orientation_dropped = false;
};

// The cell file to write: a new one when `existing` is nullopt, else `existing` with the
// re-calibrated tool. kFailedCheck (nothing to write) when the estimate failed, the quality
// gate failed or the cell has moved (CellHasMoved); CHECKs that a re-calibration has its
// movement test and that `estimate` is given.
StatusOr<CellUpdate> UpdateCell(const std::optional<CellFile>& existing,
                                const CellUpdateInputs& inputs);

}  // namespace tcpcal
