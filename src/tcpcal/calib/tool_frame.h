// The full tool frame: flange_from_tool, rotation and translation, by maximum
// likelihood on the pixels of every target the tool carries, in one cost (docs/solvers.md,
// "Tool frame").
//
// Model, for target k at p_k in the tool frame seen at pose i:
//   uv_ik = Project(sensor_from_base * base_from_flange_i * flange_from_tool * p_k)
// over sensor_from_base (R0 unit quaternion, T0) and flange_from_tool (R_ft unit quaternion,
// T_ft = the TCP). One residual block per pose holds all its targets: the robot's pose error is
// shared by them, so their residuals are correlated and are whitened together with the pose's
// full (4K x 4K) covariance, own centre covariances plus J_robot Sigma_robot J_robot^T.
//
// What the targets determine (ToolFrameObservability):
//   - three or more not on one line: the whole frame;
//   - on one line (two targets, or a sleeve): the TCP and the line's direction, the tool axis;
//     the turn about the axis is not observable and is fixed by convention (the smallest
//     rotation taking the line in the tool frame onto the measured axis in the flange), and
//     its rows of the covariance are zero. The TCP (the tool origin) must lie on the line.
// One target is the TCP-only problem of maximum_likelihood.h.
//
// Parameter order of every covariance here (12):
//   [0:3) dtheta of sensor_from_base (R0 Exp(dtheta), rad), [3:6) T0 (mm),
//   [6:9) phi of flange_from_tool (R_ft Exp(phi): a rotation in the TOOL frame, rad),
//   [9:12) T_ft (mm).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/calib/misfit_statistics.h"
#include "tcpcal/calib/sighting_consensus.h"
#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tool_pose_cost.h"
#include "tcpcal/calib/tool_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

using Matrix12d = Eigen::Matrix<double, 12, 12>;

enum class ToolFrameObservability {
  kAxis,  // collinear targets: TCP and tool axis
  kFull,  // the whole flange_from_tool
};

const char* ToolFrameObservabilityName(ToolFrameObservability o);  // "axis", "full"

struct ToolFrameOptions {
  // Targets whose RMS distance from their best-fit line is below this (mm) are collinear.
  double collinear_tolerance_mm = 0.5;
  // Outlier test on each pose's whitened chi2 (dof = 4 x its targets), one pose at a time,
  // never below the minimum number of poses nor when the poses left would not determine the
  // frame (outlier_rejection.h, the loop MaximumLikelihoodOptions' solver runs too).
  bool reject_outliers = true;
  double outlier_probability = 1e-3;
  // Never below this many poses (5 with sensor_from_base unknown, 2 known).
  int min_poses = 5;
  // With the cell known one pose suffices: its targets give 4K >= 8 residuals for at most 6
  // parameters (the quick check from 1-3 poses).
  int min_poses_known_cell = 1;
  int max_reweightings = 4;
  int max_iterations = 100;
  // Re-calibration with a known cell (held fixed; its 6x6 covariance propagated).
  std::optional<Rigid3> known_sensor_from_base;
  std::optional<Matrix6d> known_sensor_from_base_covariance;
  // The check of every target but the most seen one across the poses, at the first cell: a
  // sighting far from where the others put the target on the flange is left out.
  SightingConsensusOptions sightings;
  // The per-target TCP solves that initialise the joint one (their own outlier rejection is
  // off: the joint solve does it with all targets together).
  MaximumLikelihoodOptions initialisation;
  // The misfit test of the final fit (misfit_statistics.h, as `ml`'s): the total chi2 of the
  // pixels, and the rotation trend of the triangulated centres of the target nearest the TCP
  // (the reference target), which also decides, at the first solve, whether the outlier test
  // looks only for gross outliers (misfit_statistics.h). When it fails, the covariance is
  // multiplied by chi2/dof (at least 1) if inflate_covariance_on_misfit.
  MisfitTestOptions misfit;
  bool inflate_covariance_on_misfit = true;
  void Check() const;
};

struct ToolFrameEstimate {
  ToolFrameObservability observability = ToolFrameObservability::kFull;
  Rigid3 flange_from_tool;  // translation: the TCP in the flange, mm
  Rigid3 sensor_from_base;
  bool sensor_from_base_fixed = false;
  // The axis the estimate is about (unit, tool frame): kAxis the targets' line, kFull tool z.
  Eigen::Vector3d axis_in_tool = Eigen::Vector3d::UnitZ();

  Matrix12d covariance = Matrix12d::Zero();  // order above; unobservable/fixed rows are 0
  Matrix6d flange_from_tool_covariance = Matrix6d::Zero();  // (phi rad, T_ft mm)
  Eigen::Vector3d tcp_sigma_mm = Eigen::Vector3d::Zero();
  double tcp_95_radius_mm = 0.0;
  // RMS angular error (deg) of the direction of the tool's x, y and z axes in the flange:
  // sqrt(E|delta a|^2) for a = R_ft e_j. NaN where the estimate does not determine it (kAxis:
  // every axis but axis_in_tool, whose sigma is axis_sigma_deg).
  Eigen::Vector3d tool_axes_sigma_deg = Eigen::Vector3d::Zero();
  double axis_sigma_deg = 0.0;  // of axis_in_tool's direction in the flange

  double rms_px = 0.0;  // RMS residual component over the observations used
  double chi2 = 0.0;
  int dof = 0;
  int observations = 0;  // target sightings used (each 4 residuals)
  std::vector<PoseResidual> residuals;
  std::vector<std::string> poses_used;
  std::vector<std::string> rejected_poses;
  // Sightings left out, (pose id, target id): those the consensus of their target left out
  // (sighting_consensus.h), and those whose centres alone made their pose fail the outlier test
  // (the rest of the pose is used).
  std::vector<std::pair<std::string, std::string>> excluded_sightings;
  std::vector<std::string> warnings;
  // sqrt(chi2 / dof) when the misfit test failed (the covariance is then inflated by its
  // square), 0 when it passed; as TcpEstimate's.
  double misfit_factor = 0.0;
  // With the misfit test failed: the RMS 3-D fit residual of the reference target over the
  // used poses (PredictTipWanderMm), mm, the tip wander the fit predicts.
  std::optional<double> predicted_wander_mm;
  // With the misfit test failed: the share of the reference target's 3-D misfit that follows the
  // pose's rotation; as TcpEstimate's.
  double misfit_trend_share = 0.0;
  double misfit_trend_share_probability = 1.0;

  // Sets covariance and everything derived from it (the TCP's sigma and 95 % radius, the axes'
  // sigmas), for observability and axis_in_tool as set.
  void SetCovariance(const Matrix12d& cov);
  // One paragraph: frame, TCP with sigma, axis sigma, RMS, poses, rejections, warnings.
  std::string BriefReport() const;
};

// Validates the targets: at least two, unique non-empty ids, finite positions, at least two
// distinct. Their geometry decides the observability; collinear targets whose line misses the
// tool origin by more than collinear_tolerance_mm are kDegenerate (the TCP is then unknown).
StatusOr<ToolFrameObservability> ClassifyTargets(const std::vector<ToolTarget>& targets,
                                                 const ToolFrameOptions& options = {});

// The estimate. Samples may miss targets at some poses (a target seen in one image only is
// left out by the caller). kInvalidArgument for unknown target ids or a sample without
// targets; kDegenerate for unobservable designs, with the fix; kNotConverged. CHECKs
// options.Check() and noise.Check().
StatusOr<ToolFrameEstimate> EstimateToolFrame(const StereoRig& rig,
                                              const std::vector<ToolTarget>& targets,
                                              const std::vector<ToolPixelSample>& samples,
                                              const NoiseModel& noise,
                                              const ToolFrameOptions& options = {});

// The Cramer-Rao bound of a multi-target design at the true parameters: the covariance (order
// above) the estimator reaches at best. Only each sample's pose, its targets' ids and their
// covariances are used, not the measured pixels.
StatusOr<Matrix12d> ToolFrameCramerRaoBound(const StereoRig& rig,
                                            const std::vector<ToolTarget>& targets,
                                            const std::vector<ToolPixelSample>& samples,
                                            const Rigid3& gt_sensor_from_base,
                                            const Rigid3& gt_flange_from_tool,
                                            const NoiseModel& noise,
                                            const ToolFrameOptions& options = {});

// The estimate in the form the TCP pipeline (tool.json, the quality gate, cell.json, history,
// the report) consumes: method ml, the TCP = T_ft with the 9x9 covariance of (sensor_from_base,
// TCP) taken from the 12x12 one, the residuals in px.
TcpEstimate AsTcpEstimate(const ToolFrameEstimate& estimate);

// The user's tool-frame convention (tool.json's and cell.json's tool_frame z_from/x_toward): the
// rotation tool_from_user whose columns are the user's axes in the declared tool frame, with
//   z = the direction from target z_from to the tool origin (the TCP), or the declared z;
//   x = the direction from the TCP toward target x_toward, made perpendicular to z, or the
//       declared x made perpendicular to z.
// InvalidArgument naming the target for an unknown id, a target at the TCP, or an x target on
// the z axis, its message starting with the field at fault ("z_from: " or "x_toward: "). Empty
// ids: identity.
StatusOr<Eigen::Matrix3d> ToolFromUserFrame(const std::vector<ToolTarget>& targets,
                                            const std::string& z_from, const std::string& x_toward);

// flange_from_tool and its 6x6 covariance (phi, T) re-expressed for the frame
// flange_from_tool * Rigid3(tool_from_user, 0): phi_user = tool_from_user^T phi. Also the
// tool's axis sigmas (deg, x y z) in that frame.
struct ToolFrameInUserAxes {
  Rigid3 flange_from_tool;
  Matrix6d covariance = Matrix6d::Zero();
  Eigen::Vector3d axes_sigma_deg = Eigen::Vector3d::Zero();
};
ToolFrameInUserAxes InUserAxes(const Rigid3& flange_from_tool, const Matrix6d& covariance,
                               const Eigen::Matrix3d& tool_from_user);

// The angle (deg) between the tool's axis `axis_in_tool` as two flange_from_tool put it.
double ToolAxisAngleDeg(const Rigid3& a, const Rigid3& b,
                        const Eigen::Vector3d& axis_in_tool = Eigen::Vector3d::UnitZ());

}  // namespace tcpcal
