#include "tcpcal/calib/linear_method.h"

#include <cmath>
#include <sstream>
#include <string>

#include "tcpcal/calib/closed_form_estimate.h"
#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/calib/paper_method.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/linear_algebra.h"

namespace tcpcal {
namespace {

// Least squares of a x = b by SVD with the columns scaled to unit norm; the unscaled null
// vector of the smallest singular value on rank deficiency.
struct ScaledSolve {
  Eigen::VectorXd x;
  bool rank_deficient = false;
  Eigen::VectorXd null_vector;
};

ScaledSolve SolveScaled(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, double tolerance) {
  Eigen::VectorXd scale = a.colwise().norm().transpose();
  for (int k = 0; k < scale.size(); ++k)
    if (!(scale(k) > 0.0)) scale(k) = 1.0;
  const Eigen::MatrixXd as = a * scale.cwiseInverse().asDiagonal();
  const SingularValues<Eigen::Dynamic, Eigen::Dynamic> svd(as);
  const Eigen::VectorXd& sv = svd.singularValues();
  ScaledSolve out;
  const int last = static_cast<int>(sv.size()) - 1;
  if (a.rows() < a.cols() || !(sv(last) > tolerance * sv(0))) {
    out.rank_deficient = true;
    out.null_vector = (svd.matrixV().col(last).array() / scale.array()).matrix();
    return out;
  }
  out.x = (svd.solve(b).array() / scale.array()).matrix();
  return out;
}

// Why S is not determined: the measured points do not span 3-D. The fix is named in base axes
// from the pure translations (the poses sharing the most common orientation), whose moves are
// the points' moves in the base frame.
std::string SpanMessage(const std::vector<PointSample>& samples) {
  std::vector<std::optional<PoseKind>> kinds;
  std::vector<std::string> ids;
  for (const PointSample& s : samples) kinds.push_back(s.kind), ids.push_back(s.id);
  const StatusOr<PaperPoseGroups> groups = GroupPaperPoses(BaseFromFlanges(samples), kinds, ids);
  std::vector<Eigen::Vector3d> moves;
  if (groups.ok())
    for (int i : groups->translations) moves.push_back(samples[i].base_from_flange.translation);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& m : moves) mean += m;
  if (!moves.empty()) mean /= static_cast<double>(moves.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& m : moves) scatter += (m - mean) * (m - mean).transpose();
  const SymmetricEigen<3> eig(scatter);
  const bool have_moves = moves.size() >= 2 && eig.eigenvalues()(2) > 1e-12;

  Eigen::Vector3d p_mean = Eigen::Vector3d::Zero();
  for (const PointSample& s : samples) p_mean += s.p_in_sensor;
  p_mean /= static_cast<double>(samples.size());
  Eigen::Matrix3d p_scatter = Eigen::Matrix3d::Zero();
  for (const PointSample& s : samples)
    p_scatter += (s.p_in_sensor - p_mean) * (s.p_in_sensor - p_mean).transpose();
  const SymmetricEigen<3> p_eig(p_scatter);
  const bool collinear = p_eig.eigenvalues()(1) < 1e-12 * std::max(p_eig.eigenvalues()(2), 1e-300);
  if (collinear) return DescribeCollinearMotion(samples);
  std::string axis = "X, Y or Z";
  if (have_moves && eig.eigenvalues()(1) > 1e-12) {
    const Eigen::Vector3d normal = eig.eigenvectors().col(0);
    int k = 0;
    for (int j = 1; j < 3; ++j)
      if (std::abs(normal(j)) > std::abs(normal(k))) k = j;
    axis = k == 0 ? "X" : (k == 1 ? "Y" : "Z");
  }
  return "the measured TCP positions are coplanar, so the linear method cannot determine "
         "sensor_from_base: add a move out of that plane, along base " +
         axis;
}

}  // namespace

std::string DescribeCollinearMotion(const std::vector<PointSample>& samples) {
  std::vector<std::optional<PoseKind>> kinds;
  std::vector<std::string> ids;
  for (const PointSample& s : samples) kinds.push_back(s.kind), ids.push_back(s.id);
  const StatusOr<PaperPoseGroups> groups = GroupPaperPoses(BaseFromFlanges(samples), kinds, ids);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> moves;
  if (groups.ok())
    for (int i : groups->translations) moves.push_back(samples[i].base_from_flange.translation);
  for (const Eigen::Vector3d& m : moves) mean += m;
  if (!moves.empty()) mean /= static_cast<double>(moves.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& m : moves) scatter += (m - mean) * (m - mean).transpose();
  const SymmetricEigen<3> eig(scatter);
  if (moves.size() < 2 || !(eig.eigenvalues()(2) > 1e-12))
    return "the measured TCP positions are collinear, so sensor_from_base is not determined: "
           "add moves along base X, Y and Z";
  const Eigen::Vector3d line = eig.eigenvectors().col(2);
  return "the measured TCP positions are collinear (the translations run along base " +
         FormatVector(line) +
         "), so sensor_from_base is not determined: " + FixForCollinearMotion(line);
}

void LinearMethodOptions::Check() const {
  TCPCAL_CHECK(min_poses >= 5);
  TCPCAL_CHECK(rank_tolerance > 0.0 && rank_tolerance < 1e-3);
  observability.Check();
  robust_start.Check();
}

StatusOr<CellAndTcp> SolveLinearMethod(const std::vector<PointSample>& samples,
                                       const LinearMethodOptions& options) {
  options.Check();
  const int n = static_cast<int>(samples.size());
  if (n < options.min_poses) {
    std::ostringstream os;
    os << "too few poses: have " << n << ", need " << options.min_poses;
    return Degenerate(os.str());
  }
  // Unknowns: vec(S) column-major (9), u (3), Pe (3).
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(3 * n, 15);
  Eigen::VectorXd b(3 * n);
  for (int i = 0; i < n; ++i) {
    const PointSample& s = samples[i];
    for (int c = 0; c < 3; ++c)
      a.block<3, 3>(3 * i, 3 * c) = Eigen::Matrix3d::Identity() * s.p_in_sensor(c);
    a.block<3, 3>(3 * i, 9).setIdentity();
    a.block<3, 3>(3 * i, 12) = -s.base_from_flange.RotationMatrix();
    b.segment<3>(3 * i) = s.base_from_flange.translation;
  }
  const ScaledSolve full = SolveScaled(a, b, options.rank_tolerance);
  if (full.rank_deficient) {
    const Eigen::Vector3d pe_part = full.null_vector.segment<3>(12);
    const std::vector<Rigid3> poses = BaseFromFlanges(samples);
    if (pe_part.norm() > 1e-3 * full.null_vector.norm())
      return Degenerate("the TCP is unobservable: " +
                        FixForTcpDirection(poses, pe_part.normalized()));
    return Degenerate(SpanMessage(samples));
  }
  const Eigen::Matrix3d s_fitted =
      FitToRotation(Eigen::Map<const Eigen::Matrix3d>(full.x.data()));  // R0^T

  // Re-solve (u, Pe) with S on SO(3): u - R_i Pe = T_i - S p_i.
  Eigen::MatrixXd a2(3 * n, 6);
  Eigen::VectorXd b2(3 * n);
  for (int i = 0; i < n; ++i) {
    const PointSample& s = samples[i];
    a2.block<3, 3>(3 * i, 0).setIdentity();
    a2.block<3, 3>(3 * i, 3) = -s.base_from_flange.RotationMatrix();
    b2.segment<3>(3 * i) = s.base_from_flange.translation - s_fitted * s.p_in_sensor;
  }
  const ScaledSolve second = SolveScaled(a2, b2, options.rank_tolerance);
  if (second.rank_deficient)
    return Degenerate("the TCP is unobservable: " +
                      FixForTcpDirection(BaseFromFlanges(samples),
                                         second.null_vector.segment<3>(3).normalized()));
  const Eigen::Matrix3d r0 = s_fitted.transpose();
  CellAndTcp out;
  out.sensor_from_base =
      Rigid3(Eigen::Quaterniond(r0).normalized(), -(r0 * second.x.segment<3>(0)));
  out.tcp_in_flange = second.x.segment<3>(3);
  if (!out.tcp_in_flange.allFinite() || !out.sensor_from_base.translation.allFinite())
    return Degenerate("the linear method produced a non-finite result");
  return out;
}

namespace {

ClosedFormMethod Method(const LinearMethodOptions& options) {
  ClosedFormMethod method;
  method.method = TcpMethod::kLinear;
  method.solve = [options](const std::vector<PointSample>& s) {
    return SolveLinearMethod(s, options);
  };
  method.min_poses = options.min_poses;
  method.observability = options.observability;
  method.compute_covariance = options.compute_covariance;
  method.robust_start = options.robust_start;
  return method;
}

}  // namespace

StatusOr<TcpEstimate> EstimateTcpLinear(const std::vector<PointSample>& samples,
                                        const NoiseModel& noise,
                                        const LinearMethodOptions& options) {
  return EstimateClosedForm(Method(options), samples, noise);
}

StatusOr<TcpEstimate> EstimateTcpLinear(const StereoRig& rig,
                                        const std::vector<PixelSample>& pixels,
                                        const NoiseModel& noise,
                                        const LinearMethodOptions& options) {
  return EstimateClosedForm(Method(options), rig, pixels, noise);
}

}  // namespace tcpcal
