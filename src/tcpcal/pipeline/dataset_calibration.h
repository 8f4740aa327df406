// `tcpcal calibrate DIR` as a library call: read a dataset folder of images
// (pipeline/image_dataset.h), detect and correct every target, solve with one or several
// methods, and assemble what the CLI prints, tool.json and the HTML report need. The CLI adds
// only argument parsing, printing and file writing.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/linear_method.h"
#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/calib/normal_axis.h"
#include "tcpcal/calib/paper_method.h"
#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tool_frame.h"
#include "tcpcal/pipeline/image_dataset.h"
#include "tcpcal/pipeline/robot_prediction.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct DatasetCalibrationOptions {
  ImageDatasetOptions dataset;
  // The methods to run; the first is the result (tool data, quality gate). `--compare` runs
  // ml, paper and linear.
  std::vector<TcpMethod> methods = {TcpMethod::kMaximumLikelihood};
  // Noise model: sigma_px is used for centres without their own covariance (the detector's
  // covariance is used otherwise); the robot's repeatability enters every method.
  NoiseModel noise;
  MaximumLikelihoodOptions ml;
  PaperMethodOptions paper;
  LinearMethodOptions linear;
  // Several targets: the tool frame by EstimateToolFrame. When it succeeds and ml is
  // the first method, the ml result is the tool frame's (all targets in one cost), and
  // paper/linear run on the TCP target alone.
  ToolFrameOptions tool_frame;
  // Poses skipped in the first pass are measured again at the TCP target's images predicted
  // from an ml solve on the others (pipeline/robot_prediction.h).
  RobotPredictionOptions robot_prediction;
  void Check() const;
};

struct MethodResult {
  TcpMethod method = TcpMethod::kMaximumLikelihood;
  // The estimate, or why the method could not give one (e.g. the paper's method without pure
  // translations).
  StatusOr<TcpEstimate> estimate = Status(StatusCode::kNotFound, "not run");
};

struct DatasetCalibration {
  ImageDataset dataset;
  // What the second pass over the skipped poses did (dataset.notes has it in words).
  RobotPredictionSummary robot_prediction;
  std::vector<MethodResult> results;  // in options.methods order
  // Several targets: the tool frame, or why it could not be had (then the ml result is the TCP
  // target's alone, and a dataset note says so). nullopt for a one-target dataset.
  std::optional<StatusOr<ToolFrameEstimate>> tool_frame;
  // One disk: the tool axis from the disk's stereo-resolved normal (calib/normal_axis.h), with
  // the first result's sensor_from_base; nullopt for a sphere, several targets, raw centres or a
  // failed first result.
  std::optional<StatusOr<NormalAxisEstimate>> disk_axis;

  // The first method's estimate (CHECKs it succeeded).
  const TcpEstimate& Result() const;
  bool ok() const { return !results.empty() && results.front().estimate.ok(); }
};

// Loads and solves. Throws InputError for bad input files (pipeline/image_dataset.h). Fails
// (kDegenerate, kNotFound, ...) with the solver's message, naming the fix, when fewer usable
// poses remain than the first method needs or its design is degenerate: the status message
// then also lists the skipped poses. Other methods' failures stay in their MethodResult.
StatusOr<DatasetCalibration> CalibrateDataset(const std::filesystem::path& dir,
                                              const DatasetCalibrationOptions& options);

// The same on a dataset already measured (LoadImageDataset or MeasureImageDataset with
// options.dataset): the second pass, the methods, the tool frame and the disk axis.
// CalibrateDataset is LoadImageDataset followed by this.
StatusOr<DatasetCalibration> CalibrateImageDataset(ImageDataset dataset,
                                                   const DatasetCalibrationOptions& options);

// The tool frame of a loaded multi-target dataset (nullopt for one target): EstimateToolFrame on
// targets/ToolSamples() with options.tool_frame (which may hold a known cell).
std::optional<StatusOr<ToolFrameEstimate>> SolveToolFrame(const ImageDataset& dataset,
                                                          const NoiseModel& noise,
                                                          const ToolFrameOptions& options);

// The disk-normal axis of a one-disk dataset (see DatasetCalibration::disk_axis).
std::optional<StatusOr<NormalAxisEstimate>> SolveDiskAxis(const ImageDataset& dataset,
                                                          const TcpEstimate& estimate);

// Puts a tool frame into a calibration: the ml result becomes AsTcpEstimate(frame) when ml is
// the first method and the frame succeeded; a failed frame becomes a dataset note.
void AdoptToolFrame(std::optional<StatusOr<ToolFrameEstimate>> frame,
                    DatasetCalibration* calibration);

}  // namespace tcpcal
