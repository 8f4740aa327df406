// The three input forms of `tcpcal calibrate` (calibrate.cc): a dataset folder of images, or
// --poses with --observations (pixels and a rig) or --points; each solved, or re-calibrated
// against the cell file when --cell names an existing one. InputError names the flag of a bad
// or missing input.
#pragma once

#include "calibrate_output.h"
#include "tcpcal/calib/cramer_rao_bound.h"

namespace tcpcal::cli {

// The noise flags as the library's model.
NoiseModel Noise(const CalibrateOptionsCli& cli);

// DIR: pipeline/dataset_calibration.h CalibrateDataset, or with a cell RecalibrateDataset.
CalibrationRun RunOnDataset(const CalibrateOptionsCli& cli);

// --poses with --observations or --points: CalibrateSamples, or with a cell RecalibrateSamples.
CalibrationRun RunOnFiles(const CalibrateOptionsCli& cli);

}  // namespace tcpcal::cli
