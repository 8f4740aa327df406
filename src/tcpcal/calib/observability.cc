#include "tcpcal/calib/observability.h"

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/linear_algebra.h"

namespace tcpcal {
namespace {

const char* AxisName(int k) { return k == 0 ? "X" : (k == 1 ? "Y" : "Z"); }

// Index of the unit axis most perpendicular to v; ties go to the earlier axis (X, then Y),
// which for a tool along Z are the tilts that matter.
int MostPerpendicularAxis(const Eigen::Vector3d& v) {
  int best = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(v(k)) < std::abs(v(best)) - 1e-9) best = k;
  return best;
}

// Rotation axes (flange frame) of R_ref^T R_i for poses that rotate relative to the first.
std::vector<Eigen::Vector3d> RelativeRotationAxes(const std::vector<Rigid3>& base_from_flange,
                                                  double tolerance_rad) {
  std::vector<Eigen::Vector3d> axes;
  if (base_from_flange.empty()) return axes;
  const Eigen::Quaterniond ref = base_from_flange.front().rotation;
  for (const Rigid3& pose : base_from_flange) {
    const Eigen::Vector3d rvec = RotationVectorFromQuaternion(ref.conjugate() * pose.rotation);
    if (rvec.norm() > tolerance_rad) axes.push_back(rvec.normalized());
  }
  return axes;
}

// Eigen-decomposition of the Pe marginal information: ascending eigenvalues.
SymmetricEigen<3> TcpMarginalInformation(const std::vector<Rigid3>& base_from_flange,
                                         const Rigid3& sensor_from_base,
                                         const Eigen::Vector3d& tcp_in_flange,
                                         bool sensor_from_base_known) {
  // Unit isotropic noise: J_i = [-R0 [q_i]x, I, R0 R_i] with q_i the TCP in the base frame.
  const Eigen::Matrix3d r0 = sensor_from_base.RotationMatrix();
  Eigen::Matrix<double, 9, 9> info = Eigen::Matrix<double, 9, 9>::Zero();
  for (const Rigid3& pose : base_from_flange) {
    const Eigen::Vector3d q = pose * tcp_in_flange;
    Eigen::Matrix<double, 3, 9> j;
    j.block<3, 3>(0, 0) = -r0 * Hat(q);
    j.block<3, 3>(0, 3) = Eigen::Matrix3d::Identity();
    j.block<3, 3>(0, 6) = r0 * pose.RotationMatrix();
    info += j.transpose() * j;
  }
  Eigen::Matrix3d marginal = info.block<3, 3>(6, 6);
  if (!sensor_from_base_known) {
    // Schur complement with a pseudo-inverse: an unobservable nuisance direction carries no
    // information about Pe (PSD information has I_xP v = 0 where I_xx v = 0).
    const Eigen::Matrix<double, 6, 6> ixx = info.block<6, 6>(0, 0);
    const SymmetricEigen<6> eig(ixx);
    const double cutoff = 1e-12 * std::max(eig.eigenvalues().maxCoeff(), 1e-300);
    Eigen::Matrix<double, 6, 6> pinv = Eigen::Matrix<double, 6, 6>::Zero();
    for (int k = 0; k < 6; ++k)
      if (eig.eigenvalues()(k) > cutoff)
        pinv += eig.eigenvectors().col(k) * eig.eigenvectors().col(k).transpose() /
                eig.eigenvalues()(k);
    const Eigen::Matrix<double, 6, 3> ixp = info.block<6, 3>(0, 6);
    marginal -= ixp.transpose() * pinv * ixp;
  }
  return SymmetricEigen<3>(0.5 * (marginal + marginal.transpose()));
}

}  // namespace

void ObservabilityOptions::Check() const {
  TCPCAL_CHECK(weak_dop > 0.0 && unobservable_dop > weak_dop);
  TCPCAL_CHECK(weak_spread_ratio > 0.0 && weak_spread_ratio < 1.0);
  TCPCAL_CHECK(same_pose_tolerance_mm > 0.0 && same_rotation_tolerance_rad > 0.0);
}

std::string FormatVector(const Eigen::Vector3d& v, int precision) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(precision) << "[" << v.x() << ", " << v.y() << ", " << v.z()
     << "]";
  return os.str();
}

std::string FixForCollinearMotion(const Eigen::Vector3d& d_in_base) {
  return std::string("add a move along base ") + AxisName(MostPerpendicularAxis(d_in_base));
}

std::string FixForTcpDirection(const std::vector<Rigid3>& base_from_flange,
                               const Eigen::Vector3d& v_in_flange) {
  const std::vector<Eigen::Vector3d> axes = RelativeRotationAxes(base_from_flange, 1e-6);
  const std::string tilt = std::string("add a tilt about the tool's ") +
                           AxisName(MostPerpendicularAxis(v_in_flange)) + " axis";
  if (axes.empty())
    return "all poses have the same orientation, so the TCP cannot be told apart from "
           "sensor_from_base: add at least 3 tilts about the tool's X and Y axes (e.g. +-25 deg)";
  bool one_axis = true;
  for (const Eigen::Vector3d& a : axes) one_axis = one_axis && std::abs(a.dot(axes[0])) > 0.999;
  std::ostringstream os;
  if (one_axis) {
    os << "all orientation changes are about one axis (flange " << FormatVector(axes[0])
       << "), so the TCP component along it is unobservable: " << tilt;
  } else {
    os << "the TCP direction " << FormatVector(v_in_flange)
       << " (flange frame) is not determined by the tilts: " << tilt;
  }
  return os.str();
}

Status CheckTcpDesign(const std::vector<Rigid3>& base_from_flange, int min_poses,
                      bool sensor_from_base_known, const ObservabilityOptions& options) {
  options.Check();
  const int n = static_cast<int>(base_from_flange.size());
  if (n < min_poses) {
    std::ostringstream os;
    os << "too few poses: have " << n << ", need " << min_poses;
    return Degenerate(os.str());
  }
  for (int i = 0; i < n; ++i) {
    const Rigid3& pose = base_from_flange[i];
    if (!pose.rotation.coeffs().allFinite() || !pose.translation.allFinite()) {
      std::ostringstream os;
      os << "pose " << i + 1 << " is not finite";
      return InvalidArgument(os.str());
    }
  }
  bool all_same = true;
  for (int i = 1; i < n && all_same; ++i) {
    all_same = (base_from_flange[i].translation - base_from_flange[0].translation).norm() <=
                   options.same_pose_tolerance_mm &&
               AngleBetween(base_from_flange[i].rotation, base_from_flange[0].rotation) <=
                   options.same_rotation_tolerance_rad;
  }
  if (all_same) {
    std::ostringstream os;
    os << "static data: all " << n
       << " poses are the same robot pose, which determines nothing: move the robot "
          "(translations along base X, Y, Z and tilts about the tool's X and Y axes)";
    return Degenerate(os.str());
  }
  if (sensor_from_base_known) return Status::Ok();

  // With T0 unknown, Pe is seen only through how R_i moves it: information ~ sum of
  // (R_i - mean R)^T (R_i - mean R). A null direction is a rotation axis common to all poses.
  Eigen::Matrix3d mean = Eigen::Matrix3d::Zero();
  for (const Rigid3& pose : base_from_flange) mean += pose.RotationMatrix();
  mean /= n;
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  for (const Rigid3& pose : base_from_flange) {
    const Eigen::Matrix3d d = pose.RotationMatrix() - mean;
    info += d.transpose() * d;
  }
  const SymmetricEigen<3> eig(info);
  const double tilt_rms = std::sqrt(std::max(eig.eigenvalues()(0), 0.0) / n);
  if (tilt_rms < options.same_rotation_tolerance_rad)
    return Degenerate("the TCP is unobservable: " +
                      FixForTcpDirection(base_from_flange, eig.eigenvectors().col(0)));
  return Status::Ok();
}

StatusOr<ObservabilityReport> AnalyzeObservability(const std::vector<Rigid3>& base_from_flange,
                                                   const Rigid3& sensor_from_base,
                                                   const Eigen::Vector3d& tcp_in_flange,
                                                   bool sensor_from_base_known,
                                                   const ObservabilityOptions& options) {
  options.Check();
  TCPCAL_CHECK(tcp_in_flange.allFinite());
  ObservabilityReport report;
  const int n = static_cast<int>(base_from_flange.size());
  TCPCAL_CHECK(n >= 1);

  if (!sensor_from_base_known) {
    // sensor_from_base's rotation about the line of collinear TCP positions is unobservable.
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Rigid3& pose : base_from_flange) mean += pose * tcp_in_flange;
    mean /= n;
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const Rigid3& pose : base_from_flange) {
      const Eigen::Vector3d d = pose * tcp_in_flange - mean;
      scatter += d * d.transpose();
    }
    const SymmetricEigen<3> eig(scatter / n);
    const double spread1 = std::sqrt(std::max(eig.eigenvalues()(2), 0.0));
    const double spread2 = std::sqrt(std::max(eig.eigenvalues()(1), 0.0));
    const Eigen::Vector3d line = eig.eigenvectors().col(2);
    if (spread1 <= options.same_pose_tolerance_mm)
      return Degenerate(
          "sensor_from_base is unobservable: the TCP did not move in the base frame (every pose "
          "pivots about one point): add translations along base X, Y and Z");
    if (spread2 <= options.same_pose_tolerance_mm * std::max(1.0, spread1)) {
      return Degenerate(
          "sensor_from_base is unobservable: the TCP positions are collinear (along "
          "base " +
          FormatVector(line) + "): " + FixForCollinearMotion(line));
    }
    if (spread2 < options.weak_spread_ratio * spread1) {
      std::ostringstream os;
      os << "sensor_from_base rotation is weakly determined: the TCP positions are nearly "
            "collinear (along base "
         << FormatVector(line) << ", spread " << std::setprecision(3) << spread2 << " mm across vs "
         << spread1 << " mm along): " << FixForCollinearMotion(line);
      report.warnings.push_back(os.str());
    }
  }

  const auto eig = TcpMarginalInformation(base_from_flange, sensor_from_base, tcp_in_flange,
                                          sensor_from_base_known);
  for (int k = 0; k < 3; ++k) {
    const double lambda = eig.eigenvalues()(k);  // ascending: worst first
    report.tcp_dop(k) =
        lambda > 0.0 ? 1.0 / std::sqrt(lambda) : std::numeric_limits<double>::infinity();
    report.tcp_directions.col(k) = eig.eigenvectors().col(k);
  }
  const Eigen::Vector3d worst = report.tcp_directions.col(0);
  if (!(report.tcp_dop(0) <= options.unobservable_dop)) {
    std::ostringstream os;
    os << "the TCP is unobservable along " << FormatVector(worst) << " (flange frame; DOP "
       << std::setprecision(3) << report.tcp_dop(0) << " > " << options.unobservable_dop
       << "): " << FixForTcpDirection(base_from_flange, worst);
    return Degenerate(os.str());
  }
  for (int k = 0; k < 3; ++k) {
    if (report.tcp_dop(k) <= options.weak_dop) continue;
    const Eigen::Vector3d v = report.tcp_directions.col(k);
    std::ostringstream os;
    os << "the TCP is weakly determined along " << FormatVector(v) << " (flange frame): DOP "
       << std::setprecision(3) << report.tcp_dop(k) << " > " << options.weak_dop << ", i.e. "
       << report.tcp_dop(k) << " mm of TCP error per mm of measurement noise: "
       << FixForTcpDirection(base_from_flange, v) << " or tilt further";
    report.warnings.push_back(os.str());
  }
  return report;
}

}  // namespace tcpcal
