// What `tcpcal calibrate` shares between its steps (calibrate.cc) and its outputs
// (calibrate_output.cc): the flags, what the solvers gave, and the printing and writing of a
// result: the summary or --json, tool.json (--out) and the HTML report (--report).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tcpcal/calib/cramer_rao_bound.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/dataset/cell_file.h"
#include "tcpcal/pipeline/dataset_calibration.h"
#include "tcpcal/pipeline/recalibration.h"
#include "tool_data_flags.h"

namespace tcpcal::cli {

struct CalibrateOptionsCli {
  std::string preset, rig_path, extrinsics_path;
  std::string dataset_dir;              // positional: a dataset folder of images (docs/formats.md)
  std::string poses_path, pose_format;  // empty: abb, or dataset.json's for a folder
  std::string robot;                    // for --pose-format joints: irb2400
  std::string marker;                   // disk | sphere, overrides dataset.json
  double marker_diameter_mm = 0.0;      // 0: dataset.json's
  bool no_bias_correction = false;
  std::string observations_path, points_path;
  std::string method = "ml";
  bool compare = false;
  double sigma_px = NoiseModel{}.sigma_px;
  double point_sigma_mm = NoiseModel{}.point_sigma_mm;
  double robot_sigma_mm = kDefaultRobotSigmaMm;
  double robot_sigma_deg = kDefaultRobotSigmaDeg;
  double max_sigma_mm = 0.0;  // 0: no quality gate
  std::string out_path, report_path;
  ToolDataFlags tool;
  bool json = false;
  bool explain = false;          // end the summary with a line on each figure (explain.h)
  std::string cell_path;         // --cell: written when missing, re-calibrated against when present
  std::string tool_name;         // empty: the cell file's, or "tool" for a new cell
  std::string history_path;      // --history; default beside the cell file
  std::optional<CellFile> cell;  // read from cell_path when it exists
  // The user's tool-frame convention (tool_frame_output.h); empty: the cell file's, else the
  // declared frame.
  std::string tool_z_from, tool_x_toward;
};

// What the solvers gave, however the measurements were obtained.
struct CalibrationRun {
  std::optional<StereoRig> rig;              // pixel forms
  std::vector<PixelSample> pixels;           // --observations
  std::vector<PointSample> points;           // --points
  std::vector<std::string> notes;            // skipped poses etc., printed as warnings
  std::vector<MethodResult> results;         // the chosen method first
  std::optional<DatasetCalibration> images;  // DIR form
  std::string source;                        // the folder or the measurement file
  std::string pose_format;                   // the PoseFileFormat name the poses were read in
  std::vector<std::pair<std::string, std::string>> skipped;  // id, reason
  // Re-calibration only: the fit without rejection and the moved-cell test, and the
  // measurements as points for cell.json's cross covariance (pipeline/recalibration.h).
  std::optional<Recalibration> recalibration;
};

// The tool frame the run gave (several targets), or nullptr.
const ToolFrameEstimate* RunToolFrame(const CalibrationRun& run);

// Prints the result (or why there is none), writes --out and --report; the exit code: 0 ok,
// 1 the quality gate failed or the misfit is gross (pipeline/misfit_verdict.h; outputs written,
// marked failed) or the calibration failed, 2 a design or dataset that cannot determine the TCP.
int Finish(const CalibrationRun& run, const CalibrateOptionsCli& cli);

}  // namespace tcpcal::cli
