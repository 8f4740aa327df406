// The JSON pieces of `tcpcal calibrate`'s result (docs/cli.md, "calibrate --json"): an
// estimate, the per-pose detection record, the one-disk axis.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include "tcpcal/calib/normal_axis.h"
#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/pipeline/calibration_methods.h"
#include "tcpcal/pipeline/detection_summary.h"
#include "tcpcal/pipeline/image_dataset.h"
#include "tcpcal/pipeline/robot_prediction.h"

namespace tcpcal::cli {

// method, tcp_mm, tcp_sigma_mm, tcp_95_radius_mm, sensor_from_base, rms_px (or rms_mm),
// poses_used, rejected_poses.
nlohmann::ordered_json EstimateJson(const TcpEstimate& e);

// `compare` (--compare): each method's estimate keys, or its `method` and `error`.
nlohmann::ordered_json CompareJson(const std::vector<MethodResult>& results);

// Per pose, target and camera: how many candidates the detector saw and accepted, the evidence
// that chose the target, and the image-quality signals (docs/cli.md, `detection`).
nlohmann::ordered_json DetectionJson(const ImageDataset& dataset);

// `detection_summary` (docs/cli.md): the dataset's detection in a few ranges.
nlohmann::ordered_json DetectionSummaryJson(const DetectionSummary& summary);

// `robot_prediction` of calibrate --json (docs/cli.md): the second pass over skipped poses.
nlohmann::ordered_json RobotPredictionJson(const RobotPredictionSummary& summary);

// axis_in_flange, sigma_deg, angle_to_flange_z_deg, scatter_rms_deg, poses, note.
nlohmann::ordered_json DiskAxisJson(const NormalAxisEstimate& a);

}  // namespace tcpcal::cli
