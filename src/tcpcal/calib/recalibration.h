// Re-calibration with a known cell, and the one-pose TCP check.
//
// Once sensor_from_base is known (stored from an earlier full calibration: the sensor and the
// robot base have not moved), every pose alone gives the TCP, Pe = R_i^T (R0^T (p_i - T0) - T_i),
// so a new tool needs only a few poses of any orientation (>= 2 for redundancy and an outlier
// test; no pure translations). This is the `ml` solver with sensor_from_base held fixed; the
// cell's own covariance, when given, is propagated into the TCP's.
//
// The check: with the TCP and the cell known, one pose predicts where the target centre must be
// in the sensor frame; the measured point's deviation from it, with its covariance (measurement
// + robot + the parameters' covariance), says whether the tool has been bent or knocked.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/cramer_rao_bound.h"
#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct KnownCell {
  Rigid3 sensor_from_base;
  // Covariance of sensor_from_base (dtheta rad then T0 mm, tcp_estimate.h order), e.g. the
  // earlier calibration's covariance.topLeftCorner<6, 6>(); nullopt: treated as exact.
  std::optional<Matrix6d> covariance;
};

StatusOr<TcpEstimate> RecalibrateTcp(const StereoRig& rig, const std::vector<PixelSample>& pixels,
                                     const KnownCell& cell, const NoiseModel& noise,
                                     MaximumLikelihoodOptions options = {});
StatusOr<TcpEstimate> RecalibrateTcp(const std::vector<PointSample>& points, const KnownCell& cell,
                                     const NoiseModel& noise,
                                     MaximumLikelihoodOptions options = {});

struct TcpCheck {
  std::string id;
  Eigen::Vector3d measured_in_sensor = Eigen::Vector3d::Zero();   // mm
  Eigen::Vector3d predicted_in_sensor = Eigen::Vector3d::Zero();  // mm
  Eigen::Vector3d deviation_in_sensor = Eigen::Vector3d::Zero();  // measured - predicted, mm
  double deviation_mm = 0.0;                                      // |deviation|
  // Covariance of the deviation (mm^2): measurement + robot noise + parameters.
  Eigen::Matrix3d deviation_covariance_mm2 = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sigma_mm = Eigen::Vector3d::Zero();  // per sensor axis
  // sigma of the deviation along its own direction, mm (0 when the deviation is exactly 0).
  double sigma_along_deviation_mm = 0.0;
  double mahalanobis = 0.0;  // sqrt(d^T Sigma^-1 d)
  // P(a deviation at least this large | the TCP is right): chi-square(3) upper tail.
  double p_value = 1.0;
};

// estimate: the calibration (TCP, sensor_from_base and its covariance). For pixels the point is
// triangulated (TriangulatePixelSamples) and its covariance propagated from the pixels.
StatusOr<TcpCheck> CheckTcp(const StereoRig& rig, const PixelSample& sample,
                            const TcpEstimate& estimate, const NoiseModel& noise);
StatusOr<TcpCheck> CheckTcp(const PointSample& sample, const TcpEstimate& estimate,
                            const NoiseModel& noise);

}  // namespace tcpcal
