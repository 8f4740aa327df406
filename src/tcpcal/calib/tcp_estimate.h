// The result of a TCP calibration, whichever method produced it: the TCP (translation of
// flange_from_tool, the paper's Pe), sensor_from_base (the paper's R0, T0), their covariance,
// the per-pose residuals and every warning the solver had. Reports and the CLI consume it.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/geometry/rigid3.h"

namespace tcpcal {

enum class TcpMethod {
  kPaper,              // Liu et al. 2015, eqs. 5-9: R0 from translations, then Pe from orientations
  kLinear,             // one linear least squares over all poses, then projection onto SO(3)
  kMaximumLikelihood,  // Ceres on pixels (or 3-D points), covariance-weighted, robust
};

const char* TcpMethodName(TcpMethod method);  // "paper", "linear", "ml"
std::optional<TcpMethod> ParseTcpMethod(const std::string& name);

// The 9 parameters every covariance in calib is expressed in, in this order:
//   [0:3) dtheta: rotation of sensor_from_base as R0 * Exp(dtheta) (rad, right perturbation),
//   [3:6) T0: translation of sensor_from_base (mm),
//   [6:9) Pe: the TCP in the flange frame (mm).
using Matrix9d = Eigen::Matrix<double, 9, 9>;
inline constexpr int kRotationIndex = 0;
inline constexpr int kTranslationIndex = 3;
inline constexpr int kTcpIndex = 6;

// One pose's fit.
struct PoseResidual {
  std::string id;
  double rms = 0.0;   // RMS of the raw residual components (px or mm, see residual_unit)
  double chi2 = 0.0;  // squared norm of the whitened residual (dof = residual dimension)
  bool rejected = false;
};

struct TcpEstimate {
  TcpMethod method = TcpMethod::kMaximumLikelihood;
  Eigen::Vector3d tcp_in_flange = Eigen::Vector3d::Zero();  // Pe, mm
  Rigid3 sensor_from_base;
  bool sensor_from_base_fixed = false;  // true: given (re-calibration), not estimated

  // First-order covariance in the parameter order above (mm, rad). For `ml` it is
  // (J^T Sigma^-1 J)^-1 at the estimate; for `paper` and `linear` the estimator's own
  // sandwich covariance G Sigma G^T (docs/solvers.md). Rows/columns of fixed parameters are 0.
  Matrix9d covariance = Matrix9d::Zero();
  Eigen::Matrix3d tcp_covariance_mm2 = Eigen::Matrix3d::Zero();
  Eigen::Vector3d tcp_sigma_mm = Eigen::Vector3d::Zero();  // sqrt of its diagonal
  // Radius of the ball around the estimate holding 95 % of the TCP's 3-D Gaussian error
  // (GaussianBallRadius), mm.
  double tcp_95_radius_mm = 0.0;

  std::string residual_unit = "px";  // "px" (pixel samples) or "mm" (point samples)
  double rms = 0.0;                  // RMS residual component over the poses used
  double chi2 = 0.0;                 // sum of whitened squared residuals over the poses used
  int dof = 0;                       // residual components minus free parameters
  // sqrt(chi2 / dof) when the residuals exceed the noise model (the final misfit test failed:
  // the covariance is then inflated by its square, maximum_likelihood.h); 0 when they do not.
  double misfit_factor = 0.0;
  // With the misfit test failed (`ml`): the tip wander predicted for reorientations about this
  // TCP, the RMS 3-D fit residual over the used poses (calib/tip_wander.h PredictTipWanderMm),
  // mm; nullopt when the residuals fit the noise model.
  std::optional<double> predicted_wander_mm;
  // With the misfit test failed (`ml`, the tool frame): the share of the used poses' 3-D misfit
  // (their points' whitened residual left by the fit) that grows with the pose's rotation as a
  // robot's kinematic error does, in [0, 1] (RotationTrendScore, misfit_statistics.h); 0
  // otherwise. It tells a kinematic error from a slip in the data (pipeline/misfit_verdict.h).
  double misfit_trend_share = 0.0;
  // How often a misfit without structure puts that share there by chance
  // (RotationTrendScore::ShareProbability); 1 when the misfit test passed or has no trend.
  double misfit_trend_share_probability = 1.0;
  std::vector<PoseResidual> residuals;      // every pose, in input order
  std::vector<std::string> poses_used;      // ids
  std::vector<std::string> rejected_poses;  // ids, in order of rejection
  std::vector<std::string> warnings;        // what the user should know, with the fix

  // Fills tcp_covariance_mm2, tcp_sigma_mm and tcp_95_radius_mm from `covariance`.
  void SetCovariance(const Matrix9d& cov);
  // One paragraph: method, TCP with sigma, 95 % radius, RMS, poses, rejections, warnings.
  std::string BriefReport() const;
};

}  // namespace tcpcal
