#include "tcpcal/pipeline/robot_prediction.h"

#include <cmath>
#include <sstream>

#include "tcpcal/camera/triangulation.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/robust_statistics.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

// The image of a point with covariance in one camera, or nullopt behind it.
std::optional<PredictedImage> Image(const Camera& camera, const Eigen::Vector3d& p_in_cam,
                                    const Eigen::Matrix3d& covariance_mm2, double min_sigma_px) {
  Eigen::Matrix<double, 2, 3> duv_dp;
  const std::optional<Eigen::Vector2d> uv = camera.Project(p_in_cam, &duv_dp);
  if (!uv) return std::nullopt;
  PredictedImage image;
  image.center_px = *uv;
  image.covariance_px2 = duv_dp * covariance_mm2 * duv_dp.transpose() +
                         min_sigma_px * min_sigma_px * Eigen::Matrix2d::Identity();
  return image;
}

// A found detection inside the predicted region (squared Mahalanobis distance with both
// covariances at most gate2), as the identification's prediction gate measures it.
bool Inside(const std::optional<PredictedImage>& predicted, const CameraDetection& found,
            double gate2) {
  if (!predicted || !found.found) return true;
  const Eigen::Vector2d e = found.center_px - predicted->center_px;
  const Eigen::Matrix2d c = predicted->covariance_px2 + found.covariance_px2;
  return e.dot(c.inverse() * e) <= gate2;
}

std::string Join(const std::vector<std::string>& ids) {
  std::string out;
  for (const std::string& id : ids) out += (out.empty() ? "" : ", ") + id;
  return out;
}

// The TCP target usable at this pose: what Samples() takes (with several targets a pose can be
// used for the others while the TCP target is missing).
bool TcpTargetUsed(const DatasetPose& pose) {
  return pose.used() && (pose.targets.empty() || pose.targets.front().used());
}

bool Ambiguous(const DatasetPose& pose) {
  return !TcpTargetUsed(pose) && pose.images_read && !pose.targets.empty() &&
         !pose.targets.front().tied_pairs.empty();
}

// Every pose's candidate TCP points: a usable pose's centres (the raw ellipse centres, as the
// tied pairs are) triangulated, an ambiguous pose's tied pairs; other poses have none. Also the
// typical triangulation sigma per axis (mm) of the usable poses.
std::vector<CandidatePose> CandidatePoses(const ImageDataset& dataset, double* sigma_mm) {
  std::vector<CandidatePose> out;
  std::vector<double> sigmas;
  for (const DatasetPose& pose : dataset.poses) {
    CandidatePose c{pose.pose.id, pose.pose.base_from_flange, pose.pose.kind, {}};
    if (TcpTargetUsed(pose)) {
      TriangulationOptions options;
      // The centre's own sigma scales the point's covariance (a centre without one: the
      // triangulation's default).
      const double sigma_px = std::sqrt(0.5 * pose.left.covariance_px2.trace());
      if (std::isfinite(sigma_px) && sigma_px > 0.0) options.sigma_px = sigma_px;
      const StatusOr<Triangulation> t = TriangulateLinear(dataset.rig, pose.left.raw_center_px,
                                                          pose.right.raw_center_px, options);
      if (t.ok()) {
        c.candidates_in_sensor.push_back(t->p_in_sensor);
        sigmas.push_back(std::sqrt(t->covariance_mm2.trace() / 3.0));
      }
    } else if (Ambiguous(pose)) {
      for (const CandidatePair& pair : pose.targets.front().tied_pairs)
        c.candidates_in_sensor.push_back(pair.p_in_sensor);
    }
    out.push_back(std::move(c));
  }
  *sigma_mm = sigmas.empty() ? 0.0 : Median(sigmas);
  return out;
}

// The robot's consistency across poses (file comment): ambiguous poses whose one consistent
// pair is found are measured again at that pair's images.
void ResolveByConsistency(const NoiseModel& noise, const RobotPredictionOptions& options,
                          const ImageDatasetOptions& dataset_options, ImageDataset* dataset,
                          RobotPredictionSummary* summary) {
  const int n = static_cast<int>(dataset->poses.size());
  bool any = false;
  for (const DatasetPose& pose : dataset->poses) any = any || Ambiguous(pose);
  if (!options.resolve_by_consistency || !any) return;
  double triangulation_sigma_mm = 0.0;
  const std::vector<CandidatePose> candidates = CandidatePoses(*dataset, &triangulation_sigma_mm);
  PoseConsensusOptions consensus = options.consensus;
  consensus.min_scale_mm =
      std::max(consensus.min_scale_mm, std::hypot(noise.robot_sigma_mm, triangulation_sigma_mm));
  consensus.max_scale_mm = std::max(consensus.max_scale_mm, consensus.min_scale_mm);
  summary->consistency_ran = true;
  const StatusOr<PoseConsensus> found = FindPoseConsensus(candidates, consensus);
  if (!found.ok()) {
    summary->consistency_note = "no consensus: " + found.status().message();
    return;
  }
  summary->consistency_note = found->tie;
  std::vector<std::vector<TargetPrediction>> predictions(n);
  const double s2 = options.min_sigma_px * options.min_sigma_px;
  for (int i = 0; i < n; ++i) {
    const DatasetPose& pose = dataset->poses[i];
    const int c = found->choice[i];
    if (!Ambiguous(pose) || c < 0) continue;
    const CandidatePair& pair = pose.targets.front().tied_pairs[c];
    TargetPrediction prediction;
    prediction.target_id = dataset->targets.front().id;
    prediction.left = PredictedImage{pair.left_px, s2 * Eigen::Matrix2d::Identity()};
    prediction.right = PredictedImage{pair.right_px, s2 * Eigen::Matrix2d::Identity()};
    predictions[i] = {std::move(prediction)};
  }
  RemeasurePoses(predictions, dataset_options, dataset);
  for (int i = 0; i < n; ++i) {
    if (!predictions[i].empty() && TcpTargetUsed(dataset->poses[i]))
      summary->resolved.push_back(dataset->poses[i].pose.id);
  }
}

// The dataset note of the consistency search, when it ran.
std::string ConsistencyNote(const RobotPredictionSummary& summary, int ambiguous) {
  std::ostringstream note;
  note << "robot consistency: " << ambiguous << " ambiguous poses, " << summary.resolved.size()
       << " resolved by the one choice of their pairs that a TCP fixed to the flange fits";
  if (!summary.resolved.empty()) note << " (" << Join(summary.resolved) << ")";
  if (!summary.consistency_note.empty()) note << "; " << summary.consistency_note;
  return note.str();
}

// With several targets: the tool frame from a first solve on every usable target, which places
// the other targets; nullopt (and why, in the summary) when it cannot be had.
std::optional<ToolFrameEstimate> FirstToolFrame(const ToolFrameSolve& solve,
                                                const ImageDataset& dataset,
                                                RobotPredictionSummary* summary) {
  if (dataset.targets.size() < 2 || !solve) return std::nullopt;
  StatusOr<ToolFrameEstimate> frame = solve(dataset.ToolSamples());
  if (!frame.ok()) {
    summary->tool_frame_note = "only the TCP target was predicted: the first tool-frame solve " +
                               std::string("failed: ") + frame.status().message();
    return std::nullopt;
  }
  return std::move(frame).value();
}

}  // namespace

TargetPrediction PredictToolTarget(const StereoRig& rig, const ToolFrameEstimate& frame,
                                   const ToolTarget& target, const Rigid3& base_from_flange,
                                   const NoiseModel& noise, double min_sigma_px) {
  // The target in the flange, P = R_ft p + T_ft, and its covariance from the frame's (phi, T_ft)
  // covariance: dP/dphi = -R_ft [p]x, dP/dT_ft = I.
  const Eigen::Matrix3d r_ft = frame.flange_from_tool.RotationMatrix();
  Eigen::Matrix<double, 3, 6> j;
  j.leftCols<3>() = -r_ft * Hat(target.p_in_tool);
  j.rightCols<3>().setIdentity();
  TcpEstimate placed;
  placed.tcp_in_flange = frame.flange_from_tool * target.p_in_tool;
  placed.tcp_covariance_mm2 = j * frame.flange_from_tool_covariance * j.transpose();
  placed.sensor_from_base = frame.sensor_from_base;
  return PredictTcpTarget(rig, placed, base_from_flange, noise, target.id, min_sigma_px);
}

std::vector<TargetPrediction> PredictTargets(const StereoRig& rig, const TcpEstimate& tcp,
                                             const std::optional<ToolFrameEstimate>& frame,
                                             const std::vector<ToolTarget>& targets,
                                             const Rigid3& base_from_flange,
                                             const NoiseModel& noise, double min_sigma_px) {
  std::vector<TargetPrediction> out;
  out.push_back(
      PredictTcpTarget(rig, tcp, base_from_flange, noise, targets.front().id, min_sigma_px));
  if (!frame) return out;
  for (size_t k = 1; k < targets.size(); ++k) {
    out.push_back(
        PredictToolTarget(rig, *frame, targets[k], base_from_flange, noise, min_sigma_px));
  }
  return out;
}

void RobotPredictionOptions::Check() const {
  TCPCAL_CHECK(min_used_poses >= 1);
  TCPCAL_CHECK(std::isfinite(min_sigma_px) && min_sigma_px > 0.0);
  consensus.Check();
}

TargetPrediction PredictTcpTarget(const StereoRig& rig, const TcpEstimate& estimate,
                                  const Rigid3& base_from_flange, const NoiseModel& noise,
                                  const std::string& target_id, double min_sigma_px) {
  const Eigen::Vector3d tcp_in_base = base_from_flange * estimate.tcp_in_flange;
  const Eigen::Vector3d p_in_sensor = estimate.sensor_from_base * tcp_in_base;
  // In the base frame: the TCP's own uncertainty, and the robot's repeatability (a base-frame
  // translation d_t and rotation d_rot of the flange: dp = d_t + d_rot x (R * tcp)).
  const Eigen::Matrix3d r_flange = base_from_flange.RotationMatrix();
  const Eigen::Vector3d arm = r_flange * estimate.tcp_in_flange;
  const double sigma_rad = noise.robot_sigma_deg * kDegToRad;
  const Eigen::Matrix3d robot_mm2 =
      noise.robot_sigma_mm * noise.robot_sigma_mm * Eigen::Matrix3d::Identity() +
      sigma_rad * sigma_rad *
          (arm.squaredNorm() * Eigen::Matrix3d::Identity() - arm * arm.transpose());
  const Eigen::Matrix3d in_base =
      r_flange * estimate.tcp_covariance_mm2 * r_flange.transpose() + robot_mm2;
  const Eigen::Matrix3d r_sensor = estimate.sensor_from_base.RotationMatrix();
  const Eigen::Matrix3d in_sensor = r_sensor * in_base * r_sensor.transpose();
  const Eigen::Matrix3d r_right = rig.right_from_left.RotationMatrix();

  TargetPrediction prediction;
  prediction.target_id = target_id;
  prediction.left = Image(rig.left, p_in_sensor, in_sensor, min_sigma_px);
  prediction.right = Image(rig.right, rig.right_from_left * p_in_sensor,
                           r_right * in_sensor * r_right.transpose(), min_sigma_px);
  return prediction;
}

RobotPredictionSummary ApplyRobotPrediction(const TcpSolve& solve, const NoiseModel& noise,
                                            const RobotPredictionOptions& options,
                                            const ImageDatasetOptions& dataset_options,
                                            ImageDataset* dataset,
                                            const ToolFrameSolve& solve_tool_frame) {
  options.Check();
  RobotPredictionSummary summary;
  const int n = static_cast<int>(dataset->poses.size());
  if (!options.enabled || n == 0) return summary;
  int ambiguous = 0;
  for (const DatasetPose& pose : dataset->poses) ambiguous += Ambiguous(pose) ? 1 : 0;
  ResolveByConsistency(noise, options, dataset_options, dataset, &summary);
  if (summary.consistency_ran) dataset->notes.push_back(ConsistencyNote(summary, ambiguous));
  const std::vector<PixelSample> samples = dataset->Samples();
  summary.first_solve_poses = static_cast<int>(samples.size());
  std::optional<TcpEstimate> first;
  if (summary.first_solve_poses < options.min_used_poses) {
    summary.why_not = "only " + std::to_string(samples.size()) + " usable poses (at least " +
                      std::to_string(options.min_used_poses) + " needed for a first solve)";
  } else {
    StatusOr<TcpEstimate> solved = solve(samples);
    if (solved.ok()) {
      first = std::move(solved).value();
    } else {
      summary.why_not = "the first solve on the " + std::to_string(samples.size()) +
                        " usable poses failed: " + solved.status().message();
    }
  }
  if (first) {
    const std::optional<ToolFrameEstimate> frame =
        FirstToolFrame(solve_tool_frame, *dataset, &summary);
    const double gate2 = dataset_options.measurement.prediction_sigmas *
                         dataset_options.measurement.prediction_sigmas;
    std::vector<std::vector<TargetPrediction>> predictions(n);
    std::vector<bool> was_skipped(n, false);
    std::vector<std::vector<bool>> target_was_used(n);
    for (int i = 0; i < n; ++i) {
      DatasetPose& pose = dataset->poses[i];
      if (!pose.images_read) continue;
      std::vector<TargetPrediction> predicted =
          PredictTargets(dataset->rig, *first, frame, dataset->targets, pose.pose.base_from_flange,
                         noise, options.min_sigma_px);
      bool outside = false, missing = false;
      for (size_t k = 0; k < pose.targets.size() && k < predicted.size(); ++k) {
        const TargetDetection& t = pose.targets[k];
        target_was_used[i].push_back(t.used());
        if (!t.used()) {
          missing = true;
        } else if (!Inside(predicted[k].left, t.left, gate2) ||
                   !Inside(predicted[k].right, t.right, gate2)) {
          outside = true;
        }
      }
      if (!TcpTargetUsed(pose)) {
        was_skipped[i] = true;
        summary.remeasured.push_back(pose.pose.id);
      } else if (outside) {
        summary.contradicted.push_back(pose.pose.id);
      } else if (!(frame && missing)) {
        continue;
      }
      predictions[i] = std::move(predicted);
    }
    summary.ran = true;
    bool any = false;
    for (const std::vector<TargetPrediction>& p : predictions) any = any || !p.empty();
    if (!any) return summary;
    RemeasurePoses(predictions, dataset_options, dataset);
    for (int i = 0; i < n; ++i) {
      const DatasetPose& pose = dataset->poses[i];
      if (was_skipped[i] && TcpTargetUsed(pose)) summary.recovered.push_back(pose.pose.id);
      for (size_t k = 1; k < target_was_used[i].size() && k < pose.targets.size(); ++k) {
        if (!target_was_used[i][k] && pose.targets[k].used())
          summary.targets_recovered.push_back(pose.pose.id + " " + pose.targets[k].target_id);
      }
    }
  } else if (dataset->SkippedPoses().empty()) {
    return summary;  // nothing to recover, and nothing to say
  }
  std::ostringstream note;
  note << "robot prediction: ";
  if (!summary.ran) {
    note << "the picks were not checked against the robot and skipped poses not measured "
            "again: "
         << summary.why_not;
  } else {
    note << "from a first solve on " << summary.first_solve_poses << " poses, "
         << summary.remeasured.size() << " skipped poses measured again at their predicted "
         << "images, recovered " << summary.recovered.size();
    if (!summary.recovered.empty()) note << " (" << Join(summary.recovered) << ")";
    if (!summary.contradicted.empty()) {
      note << "; " << summary.contradicted.size()
           << " poses whose target was outside the robot's predicted image measured again ("
           << Join(summary.contradicted) << ")";
    }
    if (!summary.targets_recovered.empty()) {
      note << "; other targets found at their predicted images: "
           << Join(summary.targets_recovered);
    }
    if (!summary.tool_frame_note.empty()) note << "; " << summary.tool_frame_note;
  }
  dataset->notes.push_back(note.str());
  return summary;
}

}  // namespace tcpcal
