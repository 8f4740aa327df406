// The after-collision check's statistic: has the TCP moved from the stored one?
//
// CombineTcpChecks (what `tcpcal check` uses): each check pose i gives the target centre's
// deviation from where the stored calibration predicts it, d_i = p_i - f_i(theta_ref), in the
// sensor frame (CheckTcp). A TCP change dPe moves it by H_i dPe with H_i = R0 R_i (= df_i/dPe),
// so the generalised least-squares estimate of the change from n >= 1 poses is
//   dPe = (H^T C^-1 H)^-1 H^T C^-1 d,   Cov(dPe) = (H^T C^-1 H)^-1,
// with d, H stacked over the poses and C = blockdiag(measurement + robot covariance of pose i)
// + J P J^T, J the stacked df_i/dtheta (3n x 9) and P the stored 9x9 covariance of theta =
// (sensor_from_base, TCP). The J P J^T term correlates the poses: they share the stored
// calibration's error, which more check poses cannot average away. Everything is first order.
//
// CompareTcp: two independent TCP estimates (covariances added), for reports.
//
// Decision (both): FAIL when the deviation is both
//   (a) larger than the tolerance: |dPe| > tolerance_mm, and
//   (b) significant: p = P(chi2(3) >= dPe^T Cov^-1 dPe) < significance (default 0.01).
// (b) bounds the false-alarm rate of an unchanged tool by `significance` whatever the number of
// poses, as long as the covariance is right or too large; (a) keeps a precise check from failing
// on a real but harmless shift smaller than the tolerance. A deviation beyond the tolerance that
// the data cannot tell from noise passes with a warning (detectable_mm > tolerance_mm).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "tcpcal/calib/recalibration.h"
#include "tcpcal/calib/tcp_estimate.h"

namespace tcpcal {

struct TcpDeviationOptions {
  // Largest harmless TCP change, mm (|d|).
  double tolerance_mm = 0.1;
  // Probability of failing an unchanged tool that the test allows (chi-square(3) upper tail).
  double significance = 0.01;
  void Check() const;  // CHECKs tolerance >= 0, 0 < significance < 1
};

struct TcpDeviation {
  Eigen::Vector3d current_tcp_mm = Eigen::Vector3d::Zero();    // flange frame
  Eigen::Vector3d reference_tcp_mm = Eigen::Vector3d::Zero();  // flange frame
  Eigen::Vector3d deviation_mm = Eigen::Vector3d::Zero();      // current - reference
  Eigen::Matrix3d covariance_mm2 = Eigen::Matrix3d::Zero();    // of deviation_mm
  Eigen::Vector3d sigma_mm = Eigen::Vector3d::Zero();          // per flange axis
  double deviation_norm_mm = 0.0;                              // |d|
  double sigma_along_deviation_mm = 0.0;                       // sigma of d along its own direction
  double mahalanobis = 0.0;                                    // sqrt(d^T S^-1 d)
  double p_value = 1.0;  // chi-square(3) upper tail of mahalanobis^2
  // Radius of the ball holding 95 % of the deviation's noise: smaller changes cannot be
  // told from noise (GaussianBallRadius of S).
  double detectable_mm = 0.0;
  bool passed = true;
  std::string verdict;  // one line: why PASS or FAIL
  std::string warning;  // non-empty when the check cannot resolve the tolerance
};

// The decision of the file comment. CHECKs options.Check() and a positive-definite S.
TcpDeviation CompareTcp(const Eigen::Vector3d& current_tcp_mm,
                        const Eigen::Matrix3d& current_covariance_mm2,
                        const Eigen::Vector3d& reference_tcp_mm,
                        const Eigen::Matrix3d& reference_covariance_mm2,
                        const TcpDeviationOptions& options);

// The file comment's GLS combination of one or more CheckTcp results (checks[i] made at
// base_from_flange[i], as reported, with reference and the same noise model). CHECKs equal,
// non-zero sizes.
TcpDeviation CombineTcpChecks(const std::vector<TcpCheck>& checks,
                              const std::vector<Rigid3>& base_from_flange,
                              const TcpEstimate& reference, const TcpDeviationOptions& options);

// The covariance of sensor_from_base with the TCP of a re-calibration (RecalibrateTcp) that held
// the cell fixed at its estimate with covariance Sigma_c, so that a later check against the
// re-calibrated tool counts the cell's uncertainty once. To first order the re-calibrated TCP's
// error is A dc + n with A = -(sum H_i^T W_i H_i)^-1 sum H_i^T W_i G_i (H_i = df_i/dPe,
// G_i = df_i/d(dtheta, T0) at the estimate, W_i = the sample's total covariance^-1), so
// Cov(dc, dPe) = Sigma_c A^T (6x3, rows dtheta rad then T0 mm). `points`: the poses the
// re-calibration used (pixel samples: TriangulatePixelSamples first, which is the same to first
// order).
Eigen::Matrix<double, 6, 3> RecalibrationCellTcpCovariance(const std::vector<PointSample>& points,
                                                           const Rigid3& sensor_from_base,
                                                           const Eigen::Vector3d& tcp_in_flange,
                                                           const Matrix6d& cell_covariance,
                                                           const NoiseModel& noise);

}  // namespace tcpcal
