// tcpcal.Calibration: what a calibration gave (calib/tcp_estimate.h's TcpEstimate and, for
// images, the dataset's account: skipped poses, the tool frame, the disk axis, the robot's
// second pass), with the warnings assembled as `tcpcal calibrate` lists them.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "binding_util.h"
#include "tcpcal/pipeline/calibration_methods.h"
#include "tcpcal/pipeline/dataset_calibration.h"
#include "tcpcal/pipeline/detection_summary.h"

namespace tcpcal::python {

struct Calibration {
  TcpEstimate estimate;
  std::vector<MethodResult> others;                          // compare: the other methods
  std::vector<std::pair<std::string, std::string>> skipped;  // id, reason
  std::vector<std::string> warnings;
  std::optional<ToolFrameEstimate> tool_frame;
  std::vector<ToolTarget> targets;  // images: the declared targets
  std::optional<NormalAxisEstimate> disk_axis;
  std::optional<RobotPredictionSummary> robot_prediction;
  std::optional<DetectionSummary> detection;  // images: pipeline/detection_summary.h
  std::optional<SigmaGate> gate;
  std::string source;  // the folder, file or "arrays" / "images"
};

// From CalibrateSamples' results (the first ok) and the poses without a measurement.
Calibration MakeCalibration(std::vector<MethodResult> results,
                            const std::vector<std::pair<std::string, std::string>>& skipped,
                            const std::string& source, double max_sigma_mm);
// From a successful dataset calibration.
Calibration MakeCalibration(DatasetCalibration calibration, const std::string& source,
                            double max_sigma_mm);

void BindCalibrationResult(py::module_& m);

}  // namespace tcpcal::python
