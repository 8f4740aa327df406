#include "tcpcal/calib/paper_method.h"

#include <cmath>
#include <iomanip>
#include <map>
#include <numbers>
#include <sstream>

#include "tcpcal/calib/closed_form_estimate.h"
#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/linear_algebra.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

std::vector<Rigid3> Poses(const std::vector<PointSample>& samples) {
  return BaseFromFlanges(samples);
}

}  // namespace

void PaperMethodOptions::Check() const {
  TCPCAL_CHECK(min_translation_poses >= 3);
  TCPCAL_CHECK(min_orientation_poses >= 3);
  TCPCAL_CHECK(same_orientation_tolerance_deg > 0.0);
  observability.Check();
  robust_start.Check();
}

StatusOr<PaperPoseGroups> GroupPaperPoses(const std::vector<Rigid3>& base_from_flange,
                                          const std::vector<std::optional<PoseKind>>& kinds,
                                          const std::vector<std::string>& ids,
                                          const PaperMethodOptions& options) {
  const int n = static_cast<int>(base_from_flange.size());
  TCPCAL_CHECK(kinds.size() == base_from_flange.size() && ids.size() == base_from_flange.size());
  const double tol = options.same_orientation_tolerance_deg * kDegToRad;
  // The reference orientation: the first pose marked translation, else the orientation shared
  // by the most poses.
  int reference = -1;
  for (int i = 0; i < n && reference < 0; ++i)
    if (kinds[i] == PoseKind::kTranslation) reference = i;
  if (reference < 0) {
    int best_count = 0;
    for (int i = 0; i < n; ++i) {
      int count = 0;
      for (int j = 0; j < n; ++j)
        count += AngleBetween(base_from_flange[i].rotation, base_from_flange[j].rotation) <= tol;
      if (count > best_count) best_count = count, reference = i;
    }
  }
  PaperPoseGroups groups;
  for (int i = 0; i < n; ++i) {
    const double angle = reference < 0 ? 0.0
                                       : AngleBetween(base_from_flange[i].rotation,
                                                      base_from_flange[reference].rotation);
    if (kinds[i] == PoseKind::kTranslation && angle > tol) {
      std::ostringstream os;
      os << "pose " << ids[i] << " is marked translation but its orientation differs from pose "
         << ids[reference] << "'s by " << std::setprecision(3) << angle / kDegToRad
         << " deg: translation poses must share one orientation";
      return InvalidArgument(os.str());
    }
    const bool translation =
        kinds[i] == PoseKind::kTranslation || (!kinds[i].has_value() && angle <= tol);
    (translation ? groups.translations : groups.orientations).push_back(i);
  }
  return groups;
}

StatusOr<CellAndTcp> SolvePaperMethod(const std::vector<PointSample>& samples,
                                      const PaperMethodOptions& options) {
  options.Check();
  std::vector<std::optional<PoseKind>> kinds;
  std::vector<std::string> ids;
  for (const PointSample& s : samples) kinds.push_back(s.kind), ids.push_back(s.id);
  const std::vector<Rigid3> poses = Poses(samples);
  const StatusOr<PaperPoseGroups> groups = GroupPaperPoses(poses, kinds, ids, options);
  if (!groups.ok()) return groups.status();
  const std::vector<int>& tr = groups->translations;
  const std::vector<int>& ori = groups->orientations;
  {
    std::ostringstream os;
    if (static_cast<int>(tr.size()) < options.min_translation_poses)
      os << "too few translation poses: have " << tr.size() << ", need "
         << options.min_translation_poses << " (pure moves of one orientation, e.g. +-15 mm along "
         << "base X, Y, Z)";
    if (static_cast<int>(ori.size()) < options.min_orientation_poses)
      os << (os.tellp() > 0 ? "; " : "") << "too few orientation poses: have " << ori.size()
         << ", need " << options.min_orientation_poses
         << " (tilts about the tool's X and Y axes, e.g. +-25 deg)";
    if (os.tellp() > 0) return Degenerate(os.str());
  }

  // Step 1 (eqs. 5-6): all pairwise differences of the translations.
  Eigen::Matrix3d a_bt = Eigen::Matrix3d::Zero();  // A B^T = sum dT dP^T
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (size_t j = 0; j < tr.size(); ++j) {
    for (size_t k = j + 1; k < tr.size(); ++k) {
      const Eigen::Vector3d dt =
          samples[tr[j]].base_from_flange.translation - samples[tr[k]].base_from_flange.translation;
      const Eigen::Vector3d dp = samples[tr[j]].p_in_sensor - samples[tr[k]].p_in_sensor;
      a_bt += dt * dp.transpose();
      scatter += dt * dt.transpose();
    }
  }
  const SymmetricEigen<3> spread(scatter);
  const double s1 = std::sqrt(std::max(spread.eigenvalues()(2), 0.0));
  const double s2 = std::sqrt(std::max(spread.eigenvalues()(1), 0.0));
  if (s1 <= options.observability.same_pose_tolerance_mm)
    return Degenerate("the translation poses do not move: add moves along base X, Y and Z");
  if (s2 <= 1e-9 * s1) {
    const Eigen::Vector3d line = spread.eigenvectors().col(2);
    return Degenerate("translations are collinear (along base " + FormatVector(line) +
                      "), so R0 is not determined: " + FixForCollinearMotion(line));
  }
  // The paper's R0 = V U^T from the SVD U S V^T of A B^T (sign-corrected to a rotation) is the
  // rotation nearest (A B^T)^T.
  const Eigen::Matrix3d r0 = FitToRotation(a_bt.transpose());

  // Step 2 (eqs. 8-9): all pairwise differences of the orientation poses.
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (size_t j = 0; j < ori.size(); ++j) {
    for (size_t k = j + 1; k < ori.size(); ++k) {
      const PointSample& sj = samples[ori[j]];
      const PointSample& sk = samples[ori[k]];
      const Eigen::Matrix3d a =
          sj.base_from_flange.RotationMatrix() - sk.base_from_flange.RotationMatrix();
      const Eigen::Vector3d b = r0.transpose() * (sj.p_in_sensor - sk.p_in_sensor) -
                                (sj.base_from_flange.translation - sk.base_from_flange.translation);
      ata += a.transpose() * a;
      atb += a.transpose() * b;
    }
  }
  const SymmetricEigen<3> eig(ata);
  // ata ~ (number of pairs) * angle^2: a near-zero eigenvalue is a common rotation axis.
  if (!(eig.eigenvalues()(0) > 1e-12 * std::max(eig.eigenvalues()(2), 1e-300))) {
    std::vector<Rigid3> ori_poses;
    for (int i : ori) ori_poses.push_back(poses[i]);
    return Degenerate("the TCP is unobservable from the orientation poses: " +
                      FixForTcpDirection(ori_poses, eig.eigenvectors().col(0)));
  }
  const Eigen::Vector3d pe =
      eig.eigenvectors() * (eig.eigenvectors().transpose() * atb).cwiseQuotient(eig.eigenvalues());

  // Step 3: T0 from every pose.
  Eigen::Vector3d t0 = Eigen::Vector3d::Zero();
  for (const PointSample& s : samples) t0 += s.p_in_sensor - r0 * (s.base_from_flange * pe);
  t0 /= static_cast<double>(samples.size());

  CellAndTcp out;
  out.sensor_from_base = Rigid3(Eigen::Quaterniond(r0).normalized(), t0);
  out.tcp_in_flange = pe;
  if (!out.tcp_in_flange.allFinite() || !out.sensor_from_base.translation.allFinite())
    return Degenerate("the paper method produced a non-finite result");
  return out;
}

namespace {

ClosedFormMethod Method(const PaperMethodOptions& options) {
  ClosedFormMethod method;
  method.method = TcpMethod::kPaper;
  method.solve = [options](const std::vector<PointSample>& s) {
    return SolvePaperMethod(s, options);
  };
  // The counts per kind are the paper method's own (it says which kind is missing): the shared
  // design check only refuses static data, non-finite poses and a rotation axis common to all.
  method.min_poses = 1;
  method.observability = options.observability;
  method.compute_covariance = options.compute_covariance;
  method.robust_start = options.robust_start;
  return method;
}

}  // namespace

StatusOr<TcpEstimate> EstimateTcpPaper(const std::vector<PointSample>& samples,
                                       const NoiseModel& noise, const PaperMethodOptions& options) {
  return EstimateClosedForm(Method(options), samples, noise);
}

StatusOr<TcpEstimate> EstimateTcpPaper(const StereoRig& rig, const std::vector<PixelSample>& pixels,
                                       const NoiseModel& noise, const PaperMethodOptions& options) {
  return EstimateClosedForm(Method(options), rig, pixels, noise);
}

}  // namespace tcpcal
