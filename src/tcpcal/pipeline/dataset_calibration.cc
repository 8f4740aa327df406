#include "tcpcal/pipeline/dataset_calibration.h"

#include <algorithm>
#include <optional>
#include <utility>

#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

StatusOr<TcpEstimate> Solve(TcpMethod method, const StereoRig& rig,
                            const std::vector<PixelSample>& samples,
                            const DatasetCalibrationOptions& options) {
  switch (method) {
    case TcpMethod::kPaper:
      return EstimateTcpPaper(rig, samples, options.noise, options.paper);
    case TcpMethod::kLinear:
      return EstimateTcpLinear(rig, samples, options.noise, options.linear);
    case TcpMethod::kMaximumLikelihood:
      return EstimateTcpMaximumLikelihood(rig, samples, options.noise, options.ml);
  }
  TCPCAL_CHECK_MSG(false, "unknown method");
  return InvalidArgument("unknown method");
}

}  // namespace

void DatasetCalibrationOptions::Check() const {
  TCPCAL_CHECK(!methods.empty());
  dataset.Check();
  noise.Check();
  ml.Check();
  paper.Check();
  linear.Check();
  tool_frame.Check();
  robot_prediction.Check();
}

std::optional<StatusOr<ToolFrameEstimate>> SolveToolFrame(const ImageDataset& dataset,
                                                          const NoiseModel& noise,
                                                          const ToolFrameOptions& options) {
  if (dataset.targets.size() < 2) return std::nullopt;
  return EstimateToolFrame(dataset.rig, dataset.targets, dataset.ToolSamples(), noise, options);
}

std::optional<StatusOr<NormalAxisEstimate>> SolveDiskAxis(const ImageDataset& dataset,
                                                          const TcpEstimate& estimate) {
  if (dataset.targets.size() != 1 || dataset.marker.type != TargetType::kDisk) return std::nullopt;
  std::vector<NormalSample> normals;
  for (const DatasetPose& p : dataset.poses) {
    if (!p.used() || !p.normal_in_sensor) continue;
    if (std::find(estimate.rejected_poses.begin(), estimate.rejected_poses.end(), p.pose.id) !=
        estimate.rejected_poses.end())
      continue;
    normals.push_back({p.pose.id, p.pose.base_from_flange, *p.normal_in_sensor});
  }
  if (normals.empty()) return std::nullopt;  // raw centres: no normals
  return EstimateAxisFromNormals(normals, estimate.sensor_from_base,
                                 estimate.covariance.block<3, 3>(kRotationIndex, kRotationIndex));
}

void AdoptToolFrame(std::optional<StatusOr<ToolFrameEstimate>> frame,
                    DatasetCalibration* calibration) {
  calibration->tool_frame = std::move(frame);
  if (!calibration->tool_frame) return;
  const StatusOr<ToolFrameEstimate>& f = *calibration->tool_frame;
  if (!f.ok()) {
    calibration->dataset.notes.push_back(
        "tool frame: " + f.status().message() +
        "; the TCP is from the TCP target alone and the tool's orientation is not calibrated");
    return;
  }
  MethodResult& first = calibration->results.front();
  if (first.method == TcpMethod::kMaximumLikelihood) first.estimate = AsTcpEstimate(*f);
}

const TcpEstimate& DatasetCalibration::Result() const {
  TCPCAL_CHECK(ok());
  return results.front().estimate.value();
}

StatusOr<DatasetCalibration> CalibrateDataset(const std::filesystem::path& dir,
                                              const DatasetCalibrationOptions& options) {
  options.Check();
  return CalibrateImageDataset(LoadImageDataset(dir, options.dataset), options);
}

StatusOr<DatasetCalibration> CalibrateImageDataset(ImageDataset dataset,
                                                   const DatasetCalibrationOptions& options) {
  options.Check();
  DatasetCalibration out;
  out.dataset = std::move(dataset);
  // The robot's first solve is the ml result itself when the second pass changes no pose (the
  // common case: nothing skipped, every pick where the robot says): solved once, not twice.
  std::optional<StatusOr<TcpEstimate>> first_ml;
  out.robot_prediction = ApplyRobotPrediction(
      [&](const std::vector<PixelSample>& samples) {
        first_ml = Solve(TcpMethod::kMaximumLikelihood, out.dataset.rig, samples, options);
        return *first_ml;
      },
      options.noise, options.robot_prediction, options.dataset, &out.dataset,
      [&](const std::vector<ToolPixelSample>& samples) {
        return EstimateToolFrame(out.dataset.rig, out.dataset.targets, samples, options.noise,
                                 options.tool_frame);
      });
  const bool samples_changed = !out.robot_prediction.recovered.empty() ||
                               !out.robot_prediction.contradicted.empty() ||
                               !out.robot_prediction.targets_recovered.empty();
  const std::vector<PixelSample> samples = out.dataset.Samples();
  for (TcpMethod method : options.methods) {
    if (method == TcpMethod::kMaximumLikelihood && first_ml && !samples_changed) {
      out.results.push_back({method, *first_ml});
    } else {
      out.results.push_back({method, Solve(method, out.dataset.rig, samples, options)});
    }
  }
  AdoptToolFrame(SolveToolFrame(out.dataset, options.noise, options.tool_frame), &out);
  const Status& first = out.results.front().estimate.status();
  if (!first.ok()) {
    return Status(first.code(), std::string(TcpMethodName(options.methods.front())) + ": " +
                                    first.message() + out.dataset.UsableNote(samples.size()));
  }
  out.disk_axis = SolveDiskAxis(out.dataset, out.Result());
  return out;
}

}  // namespace tcpcal
