// The robot's evidence in naming the TCP target (docs/vision.md, "Identification"): once the
// TCP is estimated from the poses where the target was unambiguous, the robot's reported flange
// pose says where the target must image at every other pose,
//   p_in_sensor = sensor_from_base * base_from_flange * tcp_in_flange,
// with an uncertainty from the first estimate's TCP covariance and the robot's repeatability. A
// pose skipped at first (two candidates that no image evidence told apart, a twin bolt head of
// the same size and facing) is measured again with that prediction: a candidate pair outside
// the predicted region is refused (vision/stereo_target_measurement.h, evidence 4), so the
// pose is recovered when exactly one pair is inside it, and stays skipped otherwise. A pose
// whose first pick lies outside the region is measured again the same way.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/pipeline/image_dataset.h"
#include "tcpcal/vision/stereo_target_measurement.h"

namespace tcpcal {

struct RobotPredictionOptions {
  // Measure skipped poses again at their predicted images. Off: the first pass is the result.
  bool enabled = true;
  // The first solve needs at least this many usable poses (and must itself succeed: an
  // unobservable TCP predicts nothing).
  int min_used_poses = 6;
  // Floor of the predicted centre's sigma per image axis, px: what the first-order covariance
  // leaves out (the robot's accuracy beyond its repeatability, lens-model errors). The gate is
  // StereoTargetOptions::prediction_sigmas of this and the propagated covariance.
  double min_sigma_px = 2.0;
  void Check() const;
};

// Where the TCP target `target_id` images at `base_from_flange` according to `estimate`
// (first-order propagation of its TCP covariance and of the robot noise in `noise`, plus
// min_sigma_px^2 on each axis). A camera the point does not project into is left out.
TargetPrediction PredictTcpTarget(const StereoRig& rig, const TcpEstimate& estimate,
                                  const Rigid3& base_from_flange, const NoiseModel& noise,
                                  const std::string& target_id, double min_sigma_px);

// What the second pass did, for the dataset's notes and the CLI's summary.
struct RobotPredictionSummary {
  bool ran = false;     // a first solve succeeded: every pick was checked against the robot
  std::string why_not;  // when !ran: why
  int first_solve_poses = 0;
  std::vector<std::string> remeasured;    // skipped pose ids measured again
  std::vector<std::string> recovered;     // of them, the ones now usable
  std::vector<std::string> contradicted;  // used poses whose pick was outside the prediction
};

// The second pass over `dataset` (loaded by LoadImageDataset with `dataset_options`): a first
// solve with `solve` (ml with its outlier test) on the usable poses, then the TCP target's
// prediction at every pose. A skipped pose with both images is measured again with it; so is a
// used pose whose chosen centre lies outside the predicted region in either camera (a twin of
// the target picked when the target itself was hidden: a candidate inconsistent with the robot
// is never used), which then finds the target or is skipped. Adds one note to
// dataset->notes saying what it did.
RobotPredictionSummary ApplyRobotPrediction(
    const std::function<StatusOr<TcpEstimate>(const std::vector<PixelSample>&)>& solve,
    const NoiseModel& noise, const RobotPredictionOptions& options,
    const ImageDatasetOptions& dataset_options, ImageDataset* dataset);

}  // namespace tcpcal
