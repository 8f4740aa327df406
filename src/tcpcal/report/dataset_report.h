// The report input of a calibration: what the pipeline measured and solved, turned into the
// report's own structs (report/calibration_report.h).
#pragma once

#include <vector>

#include "tcpcal/pipeline/dataset_calibration.h"
#include "tcpcal/report/calibration_report.h"

namespace tcpcal {

// The report input for a calibration: every pose with its crops and detections, the
// successful estimates (the first method first), the rig; the caller adds tool data, the
// quality gate, truth, versions and settings.
CalibrationReport MakeCalibrationReport(const DatasetCalibration& calibration);

// The same for measured centres without images (`calibrate --observations`): every sample is a
// used pose with its pixels as the measured centres and no crops.
CalibrationReport MakeCalibrationReport(const StereoRig& rig,
                                        const std::vector<PixelSample>& samples,
                                        const std::vector<MethodResult>& results);

}  // namespace tcpcal
