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
//
// Before that first solve, the poses that are ambiguous are offered to the robot's consistency
// across poses (calib/pose_consensus.h): every usable pose's TCP point and every tied pair of an
// ambiguous pose, triangulated, searched for the one labelling that fits a point fixed to the
// flange. An ambiguous pose whose one consistent pair this finds is measured again at that
// pair's images. This is what recovers a cell where a twin of the target (a round part of the
// same size, facing the same way) leaves too few unambiguous poses for a first solve; a twin at
// every pose, or nearly every pose, is a tie, and those poses stay skipped.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/pose_consensus.h"
#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/calib/tool_frame.h"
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
  // Resolve ambiguous poses by the robot's consistency before the first solve (file comment).
  bool resolve_by_consistency = true;
  PoseConsensusOptions consensus;  // min_scale_mm is set from the noise model
  void Check() const;
};

// Where the TCP target `target_id` images at `base_from_flange` according to `estimate`
// (first-order propagation of its TCP covariance and of the robot noise in `noise`, plus
// min_sigma_px^2 on each axis). A camera the point does not project into is left out.
TargetPrediction PredictTcpTarget(const StereoRig& rig, const TcpEstimate& estimate,
                                  const Rigid3& base_from_flange, const NoiseModel& noise,
                                  const std::string& target_id, double min_sigma_px);

// Where a target other than the TCP target images at `base_from_flange` according to a tool
// frame estimate: the declared p_in_tool placed by flange_from_tool, with the frame's covariance
// propagated, as PredictTcpTarget does for the TCP.
TargetPrediction PredictToolTarget(const StereoRig& rig, const ToolFrameEstimate& frame,
                                   const ToolTarget& target, const Rigid3& base_from_flange,
                                   const NoiseModel& noise, double min_sigma_px);

// Every declared target's prediction at one pose: the TCP target from `tcp`, the others from
// `frame` when given (else the TCP target alone).
std::vector<TargetPrediction> PredictTargets(const StereoRig& rig, const TcpEstimate& tcp,
                                             const std::optional<ToolFrameEstimate>& frame,
                                             const std::vector<ToolTarget>& targets,
                                             const Rigid3& base_from_flange,
                                             const NoiseModel& noise, double min_sigma_px);

// What the second pass did, for the dataset's notes and the CLI's summary.
struct RobotPredictionSummary {
  bool ran = false;     // a first solve succeeded: every pick was checked against the robot
  std::string why_not;  // when !ran: why
  int first_solve_poses = 0;
  std::vector<std::string> remeasured;    // skipped pose ids measured again
  std::vector<std::string> recovered;     // of them, the ones now usable
  std::vector<std::string> contradicted;  // used poses whose pick was outside the prediction
  // Several targets: targets other than the TCP target found at their predicted images ("o03
  // a"), and why the others were not predicted when the first tool-frame solve failed.
  std::vector<std::string> targets_recovered;
  std::string tool_frame_note;
  // The robot's consistency across poses, when some poses were ambiguous.
  bool consistency_ran = false;
  std::vector<std::string> resolved;  // ambiguous poses measured again at their consistent pair
  std::string consistency_note;       // a tie, or why the search found no consensus
};

using TcpSolve = std::function<StatusOr<TcpEstimate>(const std::vector<PixelSample>&)>;
using ToolFrameSolve =
    std::function<StatusOr<ToolFrameEstimate>(const std::vector<ToolPixelSample>&)>;

// The second pass over `dataset` (loaded by LoadImageDataset with `dataset_options`): ambiguous
// poses offered to the robot's consistency (file comment), then a first solve with `solve` (ml
// with its outlier test) on the usable poses, and with several targets a first tool-frame solve
// with `solve_tool_frame`, then every target's prediction at every pose. A skipped pose with
// both images is measured again with them; so is a used pose whose chosen centre of any target
// lies outside its predicted region in either camera (a twin picked when the target itself was
// hidden: a candidate inconsistent with the robot is never used), which then finds the targets
// or is skipped, and a pose missing one of several targets. Adds notes to dataset->notes saying
// what it did.
RobotPredictionSummary ApplyRobotPrediction(const TcpSolve& solve, const NoiseModel& noise,
                                            const RobotPredictionOptions& options,
                                            const ImageDatasetOptions& dataset_options,
                                            ImageDataset* dataset,
                                            const ToolFrameSolve& solve_tool_frame = nullptr);

}  // namespace tcpcal
