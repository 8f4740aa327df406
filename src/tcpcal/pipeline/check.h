// `tcpcal check` as a library call: after a collision, has the tool moved? From 1-3 poses and
// the cell file of an earlier calibration, the per-pose TCP checks (calib/recalibration.h
// CheckTcp), the TCP deviation they give together (calib/tcp_deviation.h CombineTcpChecks), and
// with several targets and a cell that stores the tool's orientation, the turn of the tool axis
// (calib/tool_axis_deviation.h); PASS or FAIL, and the corrected tool for the FAIL case.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/cramer_rao_bound.h"
#include "tcpcal/calib/recalibration.h"
#include "tcpcal/calib/robust_start.h"
#include "tcpcal/calib/tcp_deviation.h"
#include "tcpcal/calib/tool_axis_deviation.h"
#include "tcpcal/calib/tool_frame.h"
#include "tcpcal/dataset/cell_file.h"
#include "tcpcal/pipeline/image_dataset.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct ToolCheckOptions {
  // Largest harmless TCP change |deviation|, mm.
  double tolerance_mm = TcpDeviationOptions{}.tolerance_mm;
  // Largest harmless turn of the tool axis, deg (tested with several targets and a cell that
  // stores the tool's orientation).
  double tolerance_deg = ToolAxisDeviationOptions{}.tolerance_deg;
  // Probability of failing an unchanged tool, over both tests (see SignificancePerTest).
  double significance = TcpDeviationOptions{}.significance;
  NoiseModel noise;  // measurement and robot noise of the check poses
  // With three or more check poses, gross outliers among them are named and left out
  // (calib/robust_start.h, FindRobustStartKnownCell).
  RobustStartOptions robust_start;
  void Check() const;  // CHECKs tolerances >= 0, 0 < significance < 1, noise.Check()
};

// With the axis tested too, each test gets half the significance (Bonferroni), so that an
// unchanged tool fails with probability <= `significance` overall.
double SignificancePerTest(double significance, bool axis_tested);

// The check data: a loaded dataset folder, or pixel samples (with the cell's rig), or points.
struct CheckMeasurements {
  std::optional<ImageDataset> images;
  std::vector<PixelSample> pixels;  // needs cell.rig
  std::vector<PointSample> points;
  std::vector<std::string> notes;  // e.g. poses the loader skipped; the result's first notes
  // Pose ids of the pose file without a measurement (the file forms); noted after the poses'.
  std::vector<std::string> unmeasured_poses;
};

// The axis part of a check.
struct AxisCheck {
  ToolFrameEstimate now;  // the tool frame from the check poses, the cell held fixed
  ToolAxisDeviation deviation;
  std::vector<ToolTarget> targets;
};

struct ToolCheck {
  std::vector<TcpCheck> poses;              // one per pose that gave a check and was kept
  std::vector<std::string> excluded_poses;  // gross outliers left out (the notes say why)
  std::vector<Rigid3> base_from_flange;     // of those poses
  TcpDeviation tcp;
  std::optional<AxisCheck> axis;  // nullopt: not tested (a note says why)
  double tolerance_mm = 0.0;
  double tolerance_deg = 0.0;
  double significance = 0.0;
  double significance_per_test = 0.0;
  bool passed = false;             // the TCP, and the axis when tested, within tolerance
  std::string verdict;             // the TCP's verdict, then "; " and the axis's
  std::vector<std::string> notes;  // poses without a check, untested axis, warnings
  // The tool to use now: the current TCP, and with an axis check the current orientation, in
  // the cell's tool-frame convention.
  Rigid3 corrected_flange_from_tool;
};

// kNotFound "no pose gives a check; NOTE; ..." when no pose gives a check; kInvalidArgument
// when the cell's stored convention does not apply to the check's targets. CHECKs pixels
// without cell.rig.
StatusOr<ToolCheck> CheckTool(const CheckMeasurements& measurements, const CellFile& cell,
                              const ToolCheckOptions& options);

}  // namespace tcpcal
