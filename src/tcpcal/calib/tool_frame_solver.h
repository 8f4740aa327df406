// The tool frame's solver (tool_frame.h, docs/solvers.md "The tool frame"): the poses' sightings of
// every target, the per-pose prediction with its Jacobian and covariance, and the weighted least
// squares over sensor_from_base and flange_from_tool (12 parameters, fewer free for collinear
// targets or a known cell) with its covariance. EstimateToolFrame drives it (outlier rejection,
// the misfit test); the names live in tool_frame_internal: they are tool_frame.cc's working
// parts, not an API.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/calib/tool_frame.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/tool/tool_target.h"
#include "tcpcal/util/status.h"

namespace tcpcal::tool_frame_internal {

// The 12 parameters: the cell (sensor_from_base) and the tool (flange_from_tool).
struct Params {
  Rigid3 sensor_from_base;
  Rigid3 flange_from_tool;
};

// One sighting: target index, measured pixels and their own covariance.
struct Sighting {
  int target = 0;
  Eigen::Vector4d uv = Eigen::Vector4d::Zero();
  Eigen::Matrix4d own = Eigen::Matrix4d::Identity();
};

// One pose: the controller's flange pose and every target seen in it.
struct PoseData {
  std::string id;
  Rigid3 base_from_flange;
  std::vector<Sighting> sightings;
};

// The pose's prediction, Jacobian w.r.t. the 12 parameters and total covariance.
struct PoseLinearisation {
  Eigen::VectorXd prediction;
  Eigen::MatrixXd d_params;  // 4K x 12
  Eigen::MatrixXd sigma;     // 4K x 4K
};

// Fills the pose's prediction at `at`, its Jacobian and its covariance (the sightings' own and
// the robot's pose noise); false when a target is predicted behind a camera.
bool Linearise(const StereoRigParams& rig, const std::vector<ToolTarget>& targets,
               const PoseData& pose, const Params& at, const NoiseModel& noise,
               PoseLinearisation* out);

class ToolFrameSolver {
 public:
  ToolFrameSolver(const StereoRig& rig, const std::vector<ToolTarget>& targets,
                  std::vector<PoseData> poses, const NoiseModel& noise,
                  const ToolFrameOptions& options, ToolFrameObservability observability,
                  const Eigen::Vector3d& axis_in_tool)
      : rig_(rig),
        targets_(targets),
        poses_(std::move(poses)),
        noise_(noise),
        options_(options),
        observability_(observability),
        axis_in_tool_(axis_in_tool) {}

  bool known_cell() const { return options_.known_sensor_from_base.has_value(); }
  const std::vector<PoseData>& poses() const { return poses_; }

  // The 12 x m basis of the free parameters: x = S y.
  Eigen::MatrixXd FreeBasis() const;
  int NumFree() const { return static_cast<int>(FreeBasis().cols()); }

  // The pose's whitened chi2 at `at` (infinity when a target is behind a camera).
  double Chi2(int i, const Params& at, double* rms_px = nullptr) const {
    return Chi2Of(poses_[i], at, rms_px);
  }
  // The same with the pose's sighting s left out (the pose keeps at least one).
  double Chi2Without(int i, size_t s, const Params& at) const;

  Eigen::VectorXd Measured(int i) const { return MeasuredOf(poses_[i]); }

  // Weighted least squares over the used poses from *current (Huber-robust when asked),
  // re-linearised up to options.max_reweightings times.
  Status Solve(const std::vector<bool>& used, bool robust, Params* current) const;

  // Collinear targets: the convention for the unobservable turn, the smallest rotation taking
  // the axis in the tool frame onto its measured direction in the flange.
  void FixTurnAboutAxis(Params* p) const;

  StatusOr<Matrix12d> CovarianceAt(const std::vector<bool>& used, const Params& at) const;
  StatusOr<Matrix12d> CovarianceFromToolInformation(const Matrix12d& info) const;

 private:
  double Chi2Of(const PoseData& pose, const Params& at, double* rms_px) const;
  static Eigen::VectorXd MeasuredOf(const PoseData& pose);

  const StereoRig& rig_;
  StereoRigParams rig_params_{rig_};
  const std::vector<ToolTarget>& targets_;
  std::vector<PoseData> poses_;
  const NoiseModel& noise_;
  const ToolFrameOptions& options_;
  ToolFrameObservability observability_;
  Eigen::Vector3d axis_in_tool_;
};

}  // namespace tcpcal::tool_frame_internal
