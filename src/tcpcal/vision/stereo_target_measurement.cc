#include "tcpcal/vision/stereo_target_measurement.h"
#include "tcpcal/util/number_format.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <sstream>
#include <utility>

#include "tcpcal/camera/triangulation.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/units.h"
#include "tcpcal/vision/circle_pose.h"

namespace tcpcal {
namespace {

// A centre covariance below this (px, per axis) is not believed: the fit's own figure ignores
// what it cannot see (renderer-like model errors, residual lens-model error), and the ML
// solver's outlier test would reject good poses on a too-small sigma.
constexpr double kMinCenterSigmaPx = 0.01;

// A found target as a CameraDetection: covariance in image pixels (the report's crop comes
// last, CropForReport).
CameraDetection FromTarget(const CircularTarget& target, const Camera& camera) {
  CameraDetection d;
  d.found = true;
  d.target = target;
  d.raw_center_px = target.center_px;
  d.center_px = target.center_px;
  const Eigen::Matrix2d j = camera.DistortionJacobianPx(target.ellipse.center);
  d.covariance_px2 = j * target.center_covariance_px2 * j.transpose();
  d.covariance_px2 += Eigen::Matrix2d::Identity() * kMinCenterSigmaPx * kMinCenterSigmaPx;
  return d;
}

// Replaces both cameras' centres of one target by the images of its true centre; for a disk
// also sets its tilt and its normal in the sensor frame. A failure goes to skip_reason.
void CorrectBias(const StereoRig& rig, const ToolTarget& marker, TargetDetection* t) {
  const Eigen::Matrix3d ql = NormalizedConic(t->left.target.conic, rig.left);
  const Eigen::Matrix3d qr = NormalizedConic(t->right.target.conic, rig.right);
  const double radius_mm = 0.5 * marker.diameter_mm;
  if (marker.type == TargetType::kSphere) {
    auto l = SphereCentreFromConic(ql, radius_mm);
    auto r = SphereCentreFromConic(qr, radius_mm);
    if (!l.ok() || !r.ok()) {
      t->skip_reason =
          "sphere centre correction failed: " + (l.ok() ? r.status() : l.status()).message();
      return;
    }
    t->left.center_px = PixelFromNormalized(rig.left, l->center_xn);
    t->right.center_px = PixelFromNormalized(rig.right, r->center_xn);
    t->tilt_deg = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  auto l = DiskPosesFromConic(ql, radius_mm);
  auto r = DiskPosesFromConic(qr, radius_mm);
  if (!l.ok() || !r.ok()) {
    t->skip_reason =
        "disk centre correction failed: " + (l.ok() ? r.status() : l.status()).message();
    return;
  }
  const StereoDiskChoice choice = ChooseDiskPosesByStereo(*l, *r, rig.right_from_left);
  const DiskPoseCandidate& cl = (*l)[choice.left];
  const DiskPoseCandidate& cr = (*r)[choice.right];
  t->left.center_px = PixelFromNormalized(rig.left, cl.center_xn);
  t->right.center_px = PixelFromNormalized(rig.right, cr.center_xn);
  const double c = std::clamp(cl.normal_in_cam.dot(-cl.center_dir_in_cam), -1.0, 1.0);
  t->tilt_deg = std::acos(std::abs(c)) * kRadToDeg;
  // Both normals point towards their camera; the cameras are on the same side of the disk,
  // so in one frame they agree up to noise, and their mean halves the variance.
  const Eigen::Vector3d right_normal_in_sensor =
      rig.right_from_left.rotation.inverse() * cr.normal_in_cam;
  t->normal_in_sensor = (cl.normal_in_cam + right_normal_in_sensor).normalized();
}

// The diameter (mm) a target of `type` must have for its ellipse in `camera` to lie at the
// distance of p_in_cam: the conic's pose for a radius r is at a distance proportional to r.
std::optional<double> DiameterFromConicMm(const Camera& camera, const CircularTarget& found,
                                          TargetType type, const Eigen::Vector3d& p_in_cam) {
  const Eigen::Matrix3d q = NormalizedConic(found.conic, camera);
  constexpr double kUnitRadiusMm = 0.5;  // a 1 mm target
  std::optional<Eigen::Vector3d> center_in_cam;
  if (type == TargetType::kSphere) {
    auto sphere = SphereCentreFromConic(q, kUnitRadiusMm);
    if (sphere.ok()) center_in_cam = sphere->center_in_cam;
  } else {
    auto disk = DiskPosesFromConic(q, kUnitRadiusMm);
    // Both candidates have the same distance to first order.
    if (disk.ok()) center_in_cam = (*disk)[0].center_in_cam;
  }
  if (!center_in_cam || !(center_in_cam->norm() > 0.0)) return std::nullopt;
  return p_in_cam.norm() / center_in_cam->norm();
}

std::optional<double> StereoDiameterMm(const StereoRig& rig, const CircularTarget& left,
                                       TargetType type, const Eigen::Vector3d& p_in_sensor) {
  return DiameterFromConicMm(rig.left, left, type, p_in_sensor);
}

// Several targets: the named target's stereo diameter must be the declared one.
void CheckAcrossCameras(const StereoRig& rig, const ToolTarget& marker,
                        const StereoTargetOptions& options, TargetDetection* t) {
  auto point = TriangulateLinear(rig, t->left.center_px, t->right.center_px);
  if (!point.ok()) {
    t->skip_reason =
        "target " + marker.id + ": left and right do not triangulate: " + point.status().message();
    return;
  }
  const std::optional<double> diameter =
      StereoDiameterMm(rig, t->left.target, marker.type, point->p_in_sensor);
  if (!diameter) {
    t->skip_reason = "target " + marker.id + ": its left ellipse gives no distance";
    return;
  }
  t->measured_diameter_mm = *diameter;
  if (std::abs(t->measured_diameter_mm / marker.diameter_mm - 1.0) >
      options.max_diameter_mismatch) {
    std::ostringstream m;
    m.precision(3);
    m << "target " << marker.id << ": left and right disagree: the stereo distance gives "
      << t->measured_diameter_mm << " mm across, " << marker.diameter_mm
      << " mm declared (a wrong pairing or identity)";
    t->skip_reason = m.str();
  }
}

// "tip (6 mm), x (8 mm)"
std::string DescribeTargets(const std::vector<ToolTarget>& targets) {
  std::ostringstream out;
  for (size_t i = 0; i < targets.size(); ++i) {
    out << (i ? ", " : "") << targets[i].id << " (" << targets[i].diameter_mm << " mm)";
  }
  return out.str();
}

// The k-th largest ellipse (semi-major axis, undistorted px) is the target with the k-th
// largest diameter. found.size() == targets.size().
std::vector<int> NameBySize(const std::vector<CircularTarget>& found,
                            const std::vector<ToolTarget>& targets) {
  std::vector<size_t> by_image_size(found.size());
  std::vector<size_t> by_diameter(targets.size());
  for (size_t i = 0; i < found.size(); ++i) by_image_size[i] = by_diameter[i] = i;
  std::stable_sort(by_image_size.begin(), by_image_size.end(), [&](size_t a, size_t b) {
    return found[a].ellipse.semi_major > found[b].ellipse.semi_major;
  });
  std::stable_sort(by_diameter.begin(), by_diameter.end(), [&](size_t a, size_t b) {
    return targets[a].diameter_mm > targets[b].diameter_mm;
  });
  std::vector<int> named(targets.size());
  for (size_t k = 0; k < targets.size(); ++k) {
    named[by_diameter[k]] = static_cast<int>(by_image_size[k]);
  }
  return named;
}

// "2.4-2.6" or "2.5" when the range is one value at this precision.
std::string Range(double lo, double hi, int decimals) {
  const std::string a = FormatFixed(lo, decimals), b = FormatFixed(hi, decimals);
  return a == b ? a : a + "-" + b;
}

// The detector's results for one image, and its share of the per-image account.
struct ImageSearch {
  std::string name;  // "left/o03.png"
  TargetSearch search;
};

// Fills the quality signals every path reports.
void SetCandidateCounts(const ImageSearch& image, CameraDetection* d) {
  d->num_candidates = static_cast<int>(image.search.candidates.size());
  // Target-like: refined, or screened out before refinement.
  d->num_accepted =
      static_cast<int>(image.search.targets.size() +
                       std::count_if(image.search.candidates.begin(), image.search.candidates.end(),
                                     [](const TargetCandidate& c) {
                                       return c.verdict == CandidateVerdict::kScreened;
                                     }));
  d->candidates = image.search.candidates;
}

// Candidates that passed the detector's image tests (not yet refined).
int CountAccepted(const std::vector<TargetCandidate>& candidates) {
  return static_cast<int>(std::count_if(
      candidates.begin(), candidates.end(),
      [](const TargetCandidate& c) { return c.verdict == CandidateVerdict::kAccepted; }));
}

// Depth (left camera z, mm) at which the two optical axes pass closest; nullopt when they are
// parallel or meet behind a camera.
std::optional<double> AxesConvergenceDepthMm(const StereoRig& rig) {
  const Rigid3 left_from_right = rig.right_from_left.Inverse();
  const Eigen::Vector3d c = left_from_right.translation;  // right centre, sensor frame
  const Eigen::Vector3d d = left_from_right.rotation * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  // Closest points s z and c + t d: minimise |s z - c - t d|^2.
  const double b = z.dot(d);
  const double denom = 1.0 - b * b;
  if (denom < 1e-9) return std::nullopt;
  const double s = (z.dot(c) - b * d.dot(c)) / denom;
  const double t = (b * z.dot(c) - d.dot(c)) / denom;
  if (!(s > 0.0) || !(t > 0.0)) return std::nullopt;
  return s;
}

// Epipolar distance (px, in the right image) of a pair of undistorted pixels, and its sigma
// from their covariances (first order).
void EpipolarDistance(const StereoRig& rig, const Eigen::Vector2d& left_px,
                      const Eigen::Matrix2d& left_covariance_px2, const Eigen::Vector2d& right_px,
                      const Eigen::Matrix2d& right_covariance_px2, double* distance_px,
                      double* sigma_px) {
  const auto k_of = [](const Camera& c) {
    Eigen::Matrix3d k;
    k << c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0;
    return k;
  };
  const Eigen::Matrix3d kl_inv = k_of(rig.left).inverse();
  const Eigen::Matrix3d kr_inv = k_of(rig.right).inverse();
  const Eigen::Vector3d& t = rig.right_from_left.translation;
  Eigen::Matrix3d tx;
  tx << 0.0, -t.z(), t.y(), t.z(), 0.0, -t.x(), -t.y(), t.x(), 0.0;
  const Eigen::Matrix3d f = kr_inv.transpose() * tx * rig.right_from_left.RotationMatrix() * kl_inv;
  const Eigen::Vector3d ul = left_px.homogeneous();
  const Eigen::Vector3d ur = right_px.homogeneous();
  const Eigen::Vector3d line_r = f * ul;              // in the right image
  const Eigen::Vector3d line_l = f.transpose() * ur;  // in the left image
  const double nr = line_r.head<2>().norm();
  *distance_px = ur.dot(line_r) / std::max(nr, 1e-300);
  // The distance moves one for one with the right centre along the line's normal, and with the
  // left centre along its own line's normal scaled by the lines' relative scale.
  const Eigen::Vector2d dr = line_r.head<2>() / std::max(nr, 1e-300);
  const Eigen::Vector2d dl = line_l.head<2>() / std::max(nr, 1e-300);
  *sigma_px = std::sqrt(dr.dot(right_covariance_px2 * dr) + dl.dot(left_covariance_px2 * dl));
}

// The same for a pair of ellipse centres (undistorted pixels) and their fits' covariances.
void EpipolarDistance(const StereoRig& rig, const CircularTarget& l, const CircularTarget& r,
                      double* distance_px, double* sigma_px) {
  EpipolarDistance(rig, l.ellipse.center, l.center_covariance_px2, r.ellipse.center,
                   r.center_covariance_px2, distance_px, sigma_px);
}

// In front of both cameras and, when the optical axes converge, inside the working volume.
bool InWorkingVolume(const StereoRig& rig, const Eigen::Vector3d& p_in_sensor,
                     const std::optional<double>& convergence_depth_mm,
                     const StereoTargetOptions& options) {
  if (!(p_in_sensor.z() > 0.0) || !((rig.right_from_left * p_in_sensor).z() > 0.0)) return false;
  return !convergence_depth_mm ||
         (p_in_sensor.z() >= options.min_depth_fraction * *convergence_depth_mm &&
          p_in_sensor.z() <= options.max_depth_fraction * *convergence_depth_mm);
}

// How far one pair of candidates got for one declared target.
enum Stage {
  kFailsStereo = 0,
  kFailsSize = 1,
  kFailsNormals = 2,
  kFailsPrediction = 3,
  kPasses = 4
};

struct PairResult {
  int stage = kFailsStereo;
  double epipolar_px = std::numeric_limits<double>::quiet_NaN();
  double epipolar_sigma_px = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d p_in_sensor = Eigen::Vector3d::Zero();
  double diameter_mm = std::numeric_limits<double>::quiet_NaN();
  double normal_deg = std::numeric_limits<double>::quiet_NaN();
};

// Target-independent part: epipolar distance, triangulation and working volume.
PairResult StereoCheck(const StereoRig& rig, const CircularTarget& l, const CircularTarget& r,
                       const std::optional<double>& convergence_depth_mm,
                       const StereoTargetOptions& options) {
  PairResult out;
  EpipolarDistance(rig, l, r, &out.epipolar_px, &out.epipolar_sigma_px);
  if (std::abs(out.epipolar_px) >
      options.max_epipolar_px + options.epipolar_sigmas * out.epipolar_sigma_px) {
    return out;
  }
  auto point = TriangulateLinear(rig, l.center_px, r.center_px);
  if (!point.ok()) return out;
  const Eigen::Vector3d p = point->p_in_sensor;
  if (!InWorkingVolume(rig, p, convergence_depth_mm, options)) return out;
  out.p_in_sensor = p;
  out.stage = kFailsSize;
  return out;
}

const TargetPrediction* FindPrediction(const StereoTargetOptions& options, const std::string& id) {
  for (const TargetPrediction& p : options.predictions) {
    if (p.target_id == id) return &p;
  }
  return nullptr;
}

bool InsidePrediction(const std::optional<PredictedImage>& predicted, const CircularTarget& found,
                      double sigmas) {
  if (!predicted) return true;
  const Eigen::Matrix2d cov = predicted->covariance_px2 + found.center_covariance_px2;
  const Eigen::Vector2d d = found.center_px - predicted->center_px;
  return d.dot(cov.ldlt().solve(d)) <= sigmas * sigmas;
}

// Target-dependent part, from a pair that passed StereoCheck.
void TargetCheck(const StereoRig& rig, const CircularTarget& l, const CircularTarget& r,
                 const ToolTarget& marker, const StereoTargetOptions& options, PairResult* pair) {
  const auto dl = DiameterFromConicMm(rig.left, l, marker.type, pair->p_in_sensor);
  const auto dr =
      DiameterFromConicMm(rig.right, r, marker.type, rig.right_from_left * pair->p_in_sensor);
  if (!dl || !dr) return;
  pair->diameter_mm = 0.5 * (*dl + *dr);
  if (std::abs(*dl / marker.diameter_mm - 1.0) > options.max_diameter_mismatch ||
      std::abs(*dr / marker.diameter_mm - 1.0) > options.max_diameter_mismatch) {
    return;
  }
  pair->stage = kFailsNormals;
  if (marker.type == TargetType::kDisk) {
    const double radius_mm = 0.5 * marker.diameter_mm;
    auto pl = DiskPosesFromConic(NormalizedConic(l.conic, rig.left), radius_mm);
    auto pr = DiskPosesFromConic(NormalizedConic(r.conic, rig.right), radius_mm);
    if (!pl.ok() || !pr.ok()) return;
    pair->normal_deg = ChooseDiskPosesByStereo(*pl, *pr, rig.right_from_left).angle_rad * kRadToDeg;
    if (pair->normal_deg > options.max_normal_disagreement_deg) return;
  }
  pair->stage = kFailsPrediction;
  if (const TargetPrediction* p = FindPrediction(options, marker.id)) {
    if (!InsidePrediction(p->left, l, options.prediction_sigmas) ||
        !InsidePrediction(p->right, r, options.prediction_sigmas)) {
      return;
    }
  }
  pair->stage = kPasses;
}

// The chosen (left, right) index of each target, -1 when none; by tool geometry among the
// pairs each target passed. A target the best assignments name differently is -1 and flagged.
struct Assignment {
  std::vector<std::pair<int, int>> chosen;
  std::vector<bool> ambiguous;
  std::vector<bool> by_geometry;  // more than one pair passed and geometry decided
};

Assignment AssignByGeometry(const std::vector<ToolTarget>& targets,
                            const std::vector<std::vector<std::pair<int, int>>>& passing,
                            const std::vector<std::vector<Eigen::Vector3d>>& points,
                            const StereoTargetOptions& options) {
  const size_t n = targets.size();
  // A target the robot predicted (and whose pair passed inside the prediction) is worth more
  // than any number of unpredicted ones: an assignment is ranked by how many predicted targets
  // it names, then by how many targets. Without it a hidden target's two neighbours, matched to
  // two distractors that happen to lie as far apart as they do, tie with the predicted TCP
  // target and leave it ambiguous.
  std::vector<bool> predicted(n);
  for (size_t k = 0; k < n; ++k) predicted[k] = FindPrediction(options, targets[k].id) != nullptr;
  std::vector<int> current(n, -1);
  std::vector<std::vector<int>> best;
  std::pair<int, int> best_score = {-1, -1};
  constexpr int kMaxAssignments = 100000;
  int visited = 0;
  const auto consistent = [&](size_t k) {
    const auto [i, j] = passing[k][current[k]];
    for (size_t m = 0; m < k; ++m) {
      if (current[m] < 0) continue;
      const auto [im, jm] = passing[m][current[m]];
      if (im == i || jm == j) return false;  // one image blob is one target
      const double tool = (targets[k].p_in_tool - targets[m].p_in_tool).norm();
      const double seen = (points[k][current[k]] - points[m][current[m]]).norm();
      if (std::abs(seen - tool) >
          options.max_tool_distance_mismatch_mm + options.max_tool_distance_fraction * tool) {
        return false;
      }
    }
    return true;
  };
  std::function<void(size_t, int, int)> recurse = [&](size_t k, int named_predicted, int count) {
    if (++visited > kMaxAssignments) return;
    if (k == n) {
      const std::pair<int, int> score = {named_predicted, count};
      if (score > best_score) {
        best_score = score;
        best.clear();
      }
      if (score == best_score) best.push_back(current);
      return;
    }
    for (int c = 0; c < static_cast<int>(passing[k].size()); ++c) {
      current[k] = c;
      if (consistent(k)) recurse(k + 1, named_predicted + (predicted[k] ? 1 : 0), count + 1);
    }
    current[k] = -1;
    recurse(k + 1, named_predicted, count);
  };
  recurse(0, 0, 0);
  Assignment out;
  out.chosen.assign(n, {-1, -1});
  out.ambiguous.assign(n, false);
  out.by_geometry.assign(n, false);
  for (size_t k = 0; k < n; ++k) {
    bool same = true;
    for (const std::vector<int>& a : best) same = same && a[k] == best.front()[k];
    if (!same || best.empty()) {
      out.ambiguous[k] = !best.empty();
      continue;
    }
    const int c = best.front()[k];
    if (c >= 0) {
      out.chosen[k] = passing[k][c];
      out.by_geometry[k] = passing[k].size() > 1;
    }
  }
  return out;
}

// What the stereo screen (file comment) decided for one image's candidates.
struct ScreenedImage {
  // One per candidate (TargetCandidateSearch::candidates): empty = refine; else why not.
  std::vector<std::string> reasons;
  // Of a screened candidate: kFailsStereo (no coarse stereo partner) or kFailsSize, and the
  // range of its coarse diameters over its stereo partners (mm).
  std::vector<int> stage;
  std::vector<double> lo_mm, hi_mm;
  int count = 0;  // candidates screened out
};

struct CandidateScreen {
  ScreenedImage left, right;
  // Pairs with a screened candidate that pass the coarse stereo check: they count among the
  // pairs on epipolar lines of the identification's account.
  int stereo_pairs = 0;
};

// A candidate's coarse ellipse in undistorted pixels: its centre and its major axis's length.
struct CoarseImage {
  bool accepted = false;                                // passed the detector's image tests
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();  // distorted, as detected
  Eigen::Vector2d undistorted_px = Eigen::Vector2d::Zero();
  double major_px = 0.0;  // undistorted
};

std::vector<CoarseImage> CoarseImagesOf(const std::vector<TargetCandidate>& candidates,
                                        const Camera& camera, const UndistortOptions& undistort) {
  std::vector<CoarseImage> out(candidates.size());
  for (size_t k = 0; k < candidates.size(); ++k) {
    const TargetCandidate& c = candidates[k];
    if (c.verdict != CandidateVerdict::kAccepted) continue;
    const StatusOr<Eigen::Vector2d> xn = camera.Undistort(c.center_px, undistort);
    if (!xn.ok()) continue;  // far outside the lens's field: refined, as without a screen
    CoarseImage& e = out[k];
    e.accepted = true;
    e.center_px = c.center_px;
    e.undistorted_px =
        Eigen::Vector2d(camera.fx * xn->x() + camera.cx, camera.fy * xn->y() + camera.cy);
    const Eigen::Vector2d axis(std::cos(c.angle_rad), std::sin(c.angle_rad));
    const Eigen::Matrix2d distorted_from_undistorted =
        camera.DistortionJacobianPx(e.undistorted_px);
    e.major_px = c.major_px * distorted_from_undistorted.lu().solve(axis).norm();
  }
  return out;
}

// The stereo screen: a target-like candidate is refined only when a target-like candidate of
// the other image lies near its epipolar line, both coarse centres triangulate inside the
// working volume, and both coarse ellipses are there the size of a declared target within
// screen_size_tolerance (the major axis in undistorted pixels times the distance over the focal
// length). Every screened candidate gets its reason; the rest are refined and identified as
// without the screen.
CandidateScreen ScreenCandidates(const StereoRig& rig, const std::vector<ToolTarget>& targets,
                                 const std::vector<TargetCandidate>& left_candidates,
                                 const std::vector<TargetCandidate>& right_candidates,
                                 const StereoTargetOptions& options) {
  const std::vector<CoarseImage> l =
      CoarseImagesOf(left_candidates, rig.left, options.detector.undistort);
  const std::vector<CoarseImage> r =
      CoarseImagesOf(right_candidates, rig.right, options.detector.undistort);
  const std::optional<double> convergence = AxesConvergenceDepthMm(rig);
  const double f_left = std::sqrt(rig.left.fx * rig.left.fy);
  const double f_right = std::sqrt(rig.right.fx * rig.right.fy);
  const Eigen::Matrix2d zero = Eigen::Matrix2d::Zero();
  // Per candidate: has a stereo partner, is kept, and its coarse diameters over its partners.
  std::vector<bool> l_stereo(l.size()), r_stereo(r.size()), l_keep(l.size()), r_keep(r.size());
  std::vector<double> l_lo(l.size(), 1e300), l_hi(l.size(), -1e300);
  std::vector<double> r_lo(r.size(), 1e300), r_hi(r.size(), -1e300);
  std::vector<std::pair<size_t, size_t>> stereo_pairs;
  const auto fits_a_target = [&](double diameter_mm) {
    for (const ToolTarget& t : targets) {
      if (std::abs(diameter_mm / t.diameter_mm - 1.0) <= options.screen_size_tolerance) return true;
    }
    return false;
  };
  for (size_t i = 0; i < l.size(); ++i) {
    if (!l[i].accepted) continue;
    for (size_t j = 0; j < r.size(); ++j) {
      if (!r[j].accepted) continue;
      double epipolar_px = 0.0, sigma_px = 0.0;
      EpipolarDistance(rig, l[i].undistorted_px, zero, r[j].undistorted_px, zero, &epipolar_px,
                       &sigma_px);
      const double tolerance_px =
          options.max_epipolar_px +
          options.screen_epipolar_fraction * std::max(l[i].major_px, r[j].major_px);
      if (!(std::abs(epipolar_px) <= tolerance_px)) continue;
      const auto point = TriangulateLinear(rig, l[i].center_px, r[j].center_px);
      if (!point.ok() || !InWorkingVolume(rig, point->p_in_sensor, convergence, options)) continue;
      l_stereo[i] = r_stereo[j] = true;
      stereo_pairs.push_back({i, j});
      const double dl = l[i].major_px * point->p_in_sensor.norm() / f_left;
      const double dr = r[j].major_px * (rig.right_from_left * point->p_in_sensor).norm() / f_right;
      l_lo[i] = std::min(l_lo[i], dl);
      l_hi[i] = std::max(l_hi[i], dl);
      r_lo[j] = std::min(r_lo[j], dr);
      r_hi[j] = std::max(r_hi[j], dr);
      if (fits_a_target(dl) && fits_a_target(dr)) l_keep[i] = r_keep[j] = true;
    }
  }
  const std::string declared = targets.size() == 1 ? FormatFixed(targets[0].diameter_mm, 1) + " mm"
                                                   : DescribeTargets(targets);
  const auto fill = [&](const std::vector<TargetCandidate>& candidates,
                        const std::vector<CoarseImage>& coarse, const std::vector<bool>& stereo,
                        const std::vector<bool>& keep, const std::vector<double>& lo,
                        const std::vector<double>& hi, ScreenedImage* out) {
    const size_t m = candidates.size();
    out->reasons.assign(m, "");
    out->stage.assign(m, kFailsStereo);
    out->lo_mm.assign(m, std::numeric_limits<double>::quiet_NaN());
    out->hi_mm.assign(m, std::numeric_limits<double>::quiet_NaN());
    for (size_t k = 0; k < m; ++k) {
      if (!coarse[k].accepted || keep[k]) continue;
      ++out->count;
      if (!stereo[k]) {
        out->reasons[k] = CandidateLabel(candidates[k].center_px, candidates[k].major_px) +
                          ": no candidate of the other image near its epipolar line inside the "
                          "working volume (coarse ellipses); not refined";
        continue;
      }
      out->stage[k] = kFailsSize;
      out->lo_mm[k] = lo[k];
      out->hi_mm[k] = hi[k];
      out->reasons[k] = CandidateLabel(candidates[k].center_px, candidates[k].major_px) + " is " +
                        Range(lo[k], hi[k], 1) +
                        " mm across at its stereo distance (coarse ellipse; declared " + declared +
                        "); not refined";
    }
  };
  CandidateScreen out;
  fill(left_candidates, l, l_stereo, l_keep, l_lo, l_hi, &out.left);
  fill(right_candidates, r, r_stereo, r_keep, r_lo, r_hi, &out.right);
  for (const auto& [i, j] : stereo_pairs) {
    if (!l_keep[i] || !r_keep[j]) ++out.stereo_pairs;
  }
  return out;
}

// Identification by evidence (file comment) of every declared target among the accepted
// candidates of both images. Fills out->targets (already holding the ids).
// screen: the candidates screened out before refinement (nullptr: none was), which the
// account counts with the refined ones.
void IdentifyByEvidence(const StereoRig& rig, const std::vector<ToolTarget>& targets,
                        const ImageSearch& ls, const ImageSearch& rs,
                        const StereoTargetOptions& options, const CandidateScreen* screen,
                        StereoTargetMeasurement* out) {
  const std::vector<CircularTarget>& lt = ls.search.targets;
  const std::vector<CircularTarget>& rt = rs.search.targets;
  const size_t n = targets.size(), nl = lt.size(), nr = rt.size();
  const std::optional<double> convergence = AxesConvergenceDepthMm(rig);
  // results[k][i * nr + j]
  std::vector<std::vector<PairResult>> results(n, std::vector<PairResult>(nl * nr));
  for (size_t i = 0; i < nl; ++i) {
    for (size_t j = 0; j < nr; ++j) {
      const PairResult stereo = StereoCheck(rig, lt[i], rt[j], convergence, options);
      for (size_t k = 0; k < n; ++k) {
        PairResult& r = results[k][i * nr + j];
        r = stereo;
        if (r.stage >= kFailsSize) TargetCheck(rig, lt[i], rt[j], targets[k], options, &r);
      }
    }
  }
  std::vector<std::vector<std::pair<int, int>>> passing(n);
  std::vector<std::vector<Eigen::Vector3d>> points(n);
  std::vector<std::array<int, 5>> counts(n);  // pairs reaching at least each stage + 1
  for (size_t k = 0; k < n; ++k) {
    counts[k].fill(0);
    if (screen != nullptr) counts[k][kFailsStereo] = screen->stereo_pairs;
    for (size_t i = 0; i < nl; ++i) {
      for (size_t j = 0; j < nr; ++j) {
        const PairResult& r = results[k][i * nr + j];
        for (int s = 0; s < r.stage; ++s) ++counts[k][s];
        if (r.stage == kPasses) {
          passing[k].push_back({static_cast<int>(i), static_cast<int>(j)});
          points[k].push_back(r.p_in_sensor);
        }
      }
    }
  }
  const Assignment assignment = AssignByGeometry(targets, passing, points, options);

  bool any = false;
  for (size_t k = 0; k < n; ++k) {
    const ToolTarget& marker = targets[k];
    TargetDetection& t = out->targets[k];
    const std::array<int, 5>& c = counts[k];
    std::ostringstream text;
    const int screened_l = screen != nullptr ? screen->left.count : 0;
    const int screened_r = screen != nullptr ? screen->right.count : 0;
    text << nl + screened_l << " x " << nr + screened_r << " pairs: " << c[0]
         << " on epipolar lines in the working volume, " << c[1] << " of "
         << FormatFixed(marker.diameter_mm, 1) << " mm across";
    if (marker.type == TargetType::kDisk) text << ", " << c[2] << " with agreeing normals";
    if (FindPrediction(options, marker.id)) text << ", " << c[3] << " inside the prediction";
    t.evidence_text = text.str();
    const std::pair<int, int> chosen = assignment.chosen[k];
    if (chosen.first < 0) {
      std::ostringstream why;
      why << "target " << marker.id << ": ";
      if (n > 1) {
        why << "not found in both images (" << ls.name << ": " << nl << ", " << rs.name << ": "
            << nr << " targets, " << n << " declared: " << DescribeTargets(targets) << "); ";
      }
      if (assignment.ambiguous[k]) {
        for (size_t m = 0; m < passing[k].size(); ++m) {
          const auto [i, j] = passing[k][m];
          t.tied_pairs.push_back({lt[i].center_px, rt[j].center_px, points[k][m]});
        }
        why << "ambiguous: " << passing[k].size()
            << " left/right pairs pass every check and nothing tells them apart ("
            << t.evidence_text << ")";
      } else if (!passing[k].empty()) {
        why << "no pair agrees with the tool's distances to the other targets (" << t.evidence_text
            << ")";
      } else {
        why << "no left/right pair passes (" << t.evidence_text << ")";
      }
      t.skip_reason = why.str();
      continue;
    }
    const PairResult& r = results[k][chosen.first * nr + chosen.second];
    t.left = FromTarget(lt[chosen.first], rig.left);
    t.right = FromTarget(rt[chosen.second], rig.right);
    t.epipolar_px = r.epipolar_px;
    t.epipolar_sigma_px = r.epipolar_sigma_px;
    if (assignment.by_geometry[k]) {
      t.evidence = IdentificationEvidence::kToolGeometry;
    } else if (c[0] == 1) {
      t.evidence = IdentificationEvidence::kStereo;
    } else if (c[1] == 1) {
      t.evidence = IdentificationEvidence::kMetricSize;
    } else if (c[2] == 1) {
      t.evidence = IdentificationEvidence::kNormals;
    } else {
      t.evidence = IdentificationEvidence::kPrediction;
    }
    if (options.correct_bias) CorrectBias(rig, marker, &t);
    if (t.used()) CheckAcrossCameras(rig, marker, options, &t);
    any = any || t.used();
  }

  // The per-image account: each candidate's furthest stage over every pair and target.
  for (int side = 0; side < 2; ++side) {
    const ImageSearch& is = side == 0 ? ls : rs;
    const size_t count = side == 0 ? nl : nr;
    std::vector<int> stage(count, kFailsStereo);
    std::vector<double> d_lo(count, 1e300), d_hi(count, -1e300);
    std::vector<double> a_lo(count, 1e300), a_hi(count, -1e300);
    for (size_t k = 0; k < n; ++k) {
      for (size_t i = 0; i < nl; ++i) {
        for (size_t j = 0; j < nr; ++j) {
          const PairResult& r = results[k][i * nr + j];
          const size_t m = side == 0 ? i : j;
          stage[m] = std::max(stage[m], r.stage);
          if (std::isfinite(r.diameter_mm)) {
            d_lo[m] = std::min(d_lo[m], r.diameter_mm);
            d_hi[m] = std::max(d_hi[m], r.diameter_mm);
          }
          if (std::isfinite(r.normal_deg)) {
            a_lo[m] = std::min(a_lo[m], r.normal_deg);
            a_hi[m] = std::max(a_hi[m], r.normal_deg);
          }
        }
      }
    }
    std::vector<std::string> chosen_ids(count);
    for (size_t k = 0; k < n; ++k) {
      const auto& ch = assignment.chosen[k];
      const int m = side == 0 ? ch.first : ch.second;
      if (m >= 0) chosen_ids[m] += (chosen_ids[m].empty() ? "" : ", ") + targets[k].id;
    }
    std::array<int, 5> by_stage{};
    double lo = 1e300, hi = -1e300, alo = 1e300, ahi = -1e300;
    int accepted = 0, unchosen = 0;
    std::string accepted_ids;
    for (size_t m = 0; m < count; ++m) {
      if (!chosen_ids[m].empty()) {
        ++accepted;
        accepted_ids += (accepted_ids.empty() ? "" : ", ") + chosen_ids[m];
        continue;
      }
      if (stage[m] == kPasses) {
        ++unchosen;
        continue;
      }
      ++by_stage[stage[m]];
      if (stage[m] == kFailsSize && d_lo[m] <= d_hi[m]) {
        lo = std::min(lo, d_lo[m]);
        hi = std::max(hi, d_hi[m]);
      }
      if (stage[m] == kFailsNormals && a_lo[m] <= a_hi[m]) {
        alo = std::min(alo, a_lo[m]);
        ahi = std::max(ahi, a_hi[m]);
      }
    }
    // The candidates screened out before refinement, at the stage the screen refused them.
    int num_screened = 0;
    if (screen != nullptr) {
      const ScreenedImage& si = side == 0 ? screen->left : screen->right;
      for (size_t k = 0; k < si.reasons.size(); ++k) {
        if (si.reasons[k].empty()) continue;
        ++num_screened;
        ++by_stage[si.stage[k]];
        if (si.stage[k] == kFailsSize) {
          lo = std::min(lo, si.lo_mm[k]);
          hi = std::max(hi, si.hi_mm[k]);
        }
      }
    }
    std::ostringstream m;
    const int total = static_cast<int>(is.search.candidates.size());
    const int target_like = static_cast<int>(count) + num_screened;
    m << is.name << ": " << total << " candidate" << (total == 1 ? "" : "s");
    if (total > target_like) m << "; " << total - target_like << " rejected by the detector";
    if (by_stage[kFailsStereo] > 0) {
      m << "; " << by_stage[kFailsStereo]
        << " rejected off every epipolar line or outside the working volume";
    }
    if (by_stage[kFailsSize] > 0) {
      m << "; " << by_stage[kFailsSize] << " rejected as ";
      if (lo <= hi) m << Range(lo, hi, 1) << " mm across";
      m << " (declared "
        << (n == 1 ? FormatFixed(targets[0].diameter_mm, 1) + " mm" : DescribeTargets(targets))
        << ")";
    }
    if (by_stage[kFailsNormals] > 0) {
      m << "; " << by_stage[kFailsNormals] << " rejected as the two cameras' normals disagree";
      if (alo <= ahi) m << " by " << Range(alo, ahi, 0) << " deg";
    }
    if (by_stage[kFailsPrediction] > 0) {
      m << "; " << by_stage[kFailsPrediction] << " rejected outside the predicted region";
    }
    if (unchosen > 0) m << "; " << unchosen << " passing every check but not chosen";
    m << "; " << accepted << " accepted";
    if (accepted > 0) m << " (" << accepted_ids << ")";
    const std::string line = m.str();
    // Each refined candidate that was not chosen says which check refused it.
    std::vector<TargetCandidate> candidates = is.search.candidates;
    for (TargetCandidate& record : candidates) {
      if (record.target < 0 || !chosen_ids[record.target].empty()) continue;
      const int k = record.target;
      std::string why;
      switch (stage[k]) {
        case kFailsStereo:
          why = "off every epipolar line or outside the working volume";
          break;
        case kFailsSize:
          why = d_lo[k] <= d_hi[k] ? Range(d_lo[k], d_hi[k], 1) + " mm across" : "of no distance";
          why +=
              " (declared " +
              (n == 1 ? FormatFixed(targets[0].diameter_mm, 1) + " mm" : DescribeTargets(targets)) +
              ")";
          break;
        case kFailsNormals:
          why = "the two cameras' normals disagree";
          if (a_lo[k] <= a_hi[k]) why += " by " + Range(a_lo[k], a_hi[k], 0) + " deg";
          break;
        case kFailsPrediction:
          why = "outside the predicted region";
          break;
        default:
          why = "passes every check but was not chosen";
      }
      record.reason = "refused by identification: " + why;
    }
    for (TargetDetection& t : out->targets) {
      CameraDetection& d = side == 0 ? t.left : t.right;
      SetCandidateCounts(is, &d);
      d.candidates = candidates;
      d.identification = line;
    }
  }
  if (!any) {
    out->skip_reason = (n == 1 ? "" : "no target usable: ") + out->targets[0].skip_reason + "; " +
                       out->targets[0].left.identification + "; " +
                       out->targets[0].right.identification;
  }
}

// The account of an image where nothing had to be chosen.
std::string PlainAccount(const ImageSearch& is) {
  const int total = static_cast<int>(is.search.candidates.size());
  const int accepted = static_cast<int>(is.search.targets.size());
  std::ostringstream m;
  m << is.name << ": " << total << " candidate" << (total == 1 ? "" : "s");
  if (total > accepted) m << "; " << total - accepted << " rejected by the detector";
  m << "; " << accepted << " accepted";
  return m.str();
}

// One declared target and one accepted candidate in each image: the path of clean one-target
// datasets, which reports the TCP target's correction failure as the pair's.
StereoTargetMeasurement MeasureOnlyCandidates(const StereoRig& rig, const ToolTarget& target,
                                              const ImageSearch& ls, const ImageSearch& rs,
                                              const StereoTargetOptions& options) {
  TargetDetection t;
  t.target_id = target.id;
  t.tilt_deg = 0.0;
  t.left = FromTarget(ls.search.targets[0], rig.left);
  t.right = FromTarget(rs.search.targets[0], rig.right);
  t.evidence = IdentificationEvidence::kOnlyCandidate;
  t.evidence_text = "one candidate in each image";
  EpipolarDistance(rig, ls.search.targets[0], rs.search.targets[0], &t.epipolar_px,
                   &t.epipolar_sigma_px);
  if (options.correct_bias) {
    TargetDetection corrected = t;
    CorrectBias(rig, target, &corrected);
    if (corrected.used()) {
      t = std::move(corrected);
    } else {
      t.skip_reason = corrected.skip_reason;
    }
  }
  StereoTargetMeasurement out;
  out.skip_reason = t.skip_reason;
  out.targets = {std::move(t)};
  return out;
}

// Several declared targets and as many accepted candidates in each image: named by size order
// (the clean path of several targets), each checked across the cameras.
void NameBySizeOrder(const StereoRig& rig, const std::vector<ToolTarget>& targets,
                     const ImageSearch& ls, const ImageSearch& rs,
                     const StereoTargetOptions& options, StereoTargetMeasurement* out) {
  const std::vector<int> l = NameBySize(ls.search.targets, targets);
  const std::vector<int> r = NameBySize(rs.search.targets, targets);
  bool any = false;
  for (size_t k = 0; k < targets.size(); ++k) {
    TargetDetection& t = out->targets[k];
    t.left = FromTarget(ls.search.targets[l[k]], rig.left);
    t.right = FromTarget(rs.search.targets[r[k]], rig.right);
    t.evidence = IdentificationEvidence::kImageSize;
    t.evidence_text = "as many candidates as targets in each image, named by size order";
    EpipolarDistance(rig, ls.search.targets[l[k]], rs.search.targets[r[k]], &t.epipolar_px,
                     &t.epipolar_sigma_px);
    if (options.correct_bias) CorrectBias(rig, targets[k], &t);
    if (t.used()) CheckAcrossCameras(rig, targets[k], options, &t);
    any = any || t.used();
  }
  if (!any) out->skip_reason = "no target usable: " + out->targets[0].skip_reason;
}
}  // namespace

void StereoTargetOptions::Check() const {
  TCPCAL_CHECK(crop_margin_px >= 0 && report_context_radii >= 1.0 && max_report_crop_px >= 16);
  TCPCAL_CHECK(min_diameter_difference >= 0.0 && min_diameter_difference < 1.0);
  TCPCAL_CHECK(max_diameter_mismatch > 0.0);
  TCPCAL_CHECK(max_epipolar_px >= 0.0 && epipolar_sigmas >= 0.0);
  TCPCAL_CHECK(min_depth_fraction > 0.0 && max_depth_fraction > min_depth_fraction);
  TCPCAL_CHECK(max_normal_disagreement_deg > 0.0 && max_normal_disagreement_deg <= 180.0);
  TCPCAL_CHECK(max_tool_distance_mismatch_mm >= 0.0 && max_tool_distance_fraction >= 0.0);
  TCPCAL_CHECK(prediction_sigmas > 0.0);
  TCPCAL_CHECK(screen_epipolar_fraction >= 0.0 && screen_size_tolerance > 0.0);
  for (const TargetPrediction& p : predictions) {
    for (const auto& image : {p.left, p.right}) {
      if (image) TCPCAL_CHECK(image->covariance_px2.determinant() > 0.0);
    }
  }
  detector.Check();
}

std::string TooSimilarDiameters(const std::vector<ToolTarget>& targets, double min_difference) {
  for (size_t i = 0; i < targets.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      const double a = targets[i].diameter_mm;
      const double b = targets[j].diameter_mm;
      if (std::abs(a - b) < min_difference * std::max(a, b)) {
        std::ostringstream m;
        m << "targets " << targets[j].id << " (" << b << " mm) and " << targets[i].id << " (" << a
          << " mm) differ by less than " << 100.0 * min_difference
          << " % in diameter: they cannot be told apart by size";
        return m.str();
      }
    }
  }
  return {};
}

const char* IdentificationEvidenceName(IdentificationEvidence evidence) {
  switch (evidence) {
    case IdentificationEvidence::kNone:
      return "none";
    case IdentificationEvidence::kOnlyCandidate:
      return "only_candidate";
    case IdentificationEvidence::kImageSize:
      return "image_size";
    case IdentificationEvidence::kStereo:
      return "stereo";
    case IdentificationEvidence::kMetricSize:
      return "metric_size";
    case IdentificationEvidence::kNormals:
      return "normals";
    case IdentificationEvidence::kPrediction:
      return "prediction";
    case IdentificationEvidence::kToolGeometry:
      return "tool_geometry";
  }
  return "?";
}

// The report's crop of one camera: the target and the target-like candidates (accepted or
// screened) whose centres lie within report_context_radii of its semi-major axis, so that the
// report can outline the screws of its plate; for a camera where no target was found, every
// target-like candidate within max_report_crop_px. Empty when there is nothing to show.
void CropForReport(const cv::Mat& image, const StereoTargetOptions& options, CameraDetection* d) {
  const auto target_like = [](const TargetCandidate& c) {
    return c.verdict == CandidateVerdict::kAccepted || c.verdict == CandidateVerdict::kScreened;
  };
  Eigen::Vector2d lo, hi;  // the box to show, image pixels
  if (d->found) {
    const double r = d->target.ellipse.semi_major;
    const Eigen::Vector2d c = d->target.center_px;
    lo = c - Eigen::Vector2d::Constant(r);
    hi = c + Eigen::Vector2d::Constant(r);
    for (const TargetCandidate& k : d->candidates) {
      if (!target_like(k) || (k.center_px - c).norm() > options.report_context_radii * r) continue;
      lo = lo.cwiseMin(k.center_px - Eigen::Vector2d::Constant(0.5 * k.major_px));
      hi = hi.cwiseMax(k.center_px + Eigen::Vector2d::Constant(0.5 * k.major_px));
    }
  } else {
    bool any = false;
    for (const TargetCandidate& k : d->candidates) {
      if (!target_like(k)) continue;
      const Eigen::Vector2d half = Eigen::Vector2d::Constant(0.5 * k.major_px);
      lo = any ? lo.cwiseMin(k.center_px - half) : Eigen::Vector2d(k.center_px - half);
      hi = any ? hi.cwiseMax(k.center_px + half) : Eigen::Vector2d(k.center_px + half);
      any = true;
    }
    if (!any) return;
    const Eigen::Vector2d mid = 0.5 * (lo + hi);
    const Eigen::Vector2d half =
        (0.5 * (hi - lo)).cwiseMin(Eigen::Vector2d::Constant(0.5 * options.max_report_crop_px));
    lo = mid - half;
    hi = mid + half;
  }
  lo.array() -= options.crop_margin_px;
  hi.array() += options.crop_margin_px;
  const cv::Rect box(static_cast<int>(std::floor(lo.x())), static_cast<int>(std::floor(lo.y())),
                     static_cast<int>(std::ceil(hi.x() - lo.x())) + 1,
                     static_cast<int>(std::ceil(hi.y() - lo.y())) + 1);
  const cv::Rect clipped = box & cv::Rect(0, 0, image.cols, image.rows);
  if (clipped.area() <= 0) return;
  d->crop = image(clipped).clone();
  d->crop_origin = clipped.tl();
}

void CropsForReport(const cv::Mat& left, const cv::Mat& right, const StereoTargetOptions& options,
                    StereoTargetMeasurement* m) {
  for (TargetDetection& t : m->targets) {
    CropForReport(left, options, &t.left);
    CropForReport(right, options, &t.right);
  }
}

StereoTargetMeasurement MeasureStereoTargets(const cv::Mat& left, const cv::Mat& right,
                                             const StereoRig& rig,
                                             const std::vector<ToolTarget>& targets,
                                             const StereoTargetOptions& options,
                                             const std::string& image_name) {
  TCPCAL_CHECK(!targets.empty());
  const size_t n = targets.size();
  StereoTargetMeasurement out;
  for (const ToolTarget& m : targets) {
    TargetDetection t;
    t.target_id = m.id;
    if (n == 1) t.tilt_deg = 0.0;
    out.targets.push_back(std::move(t));
  }
  // The detector's first stage in both images; in a cluttered pair (more target-like
  // candidates than declared targets) the stereo screen keeps the distractors it can tell from
  // their coarse ellipses out of the refinement.
  const TargetCandidateSearch left_candidates(left, &rig.left, options.detector);
  const int left_like = CountAccepted(left_candidates.candidates());
  std::unique_ptr<TargetCandidateSearch> right_candidates;
  if (left_like > 0 || n == 1) {
    right_candidates = std::make_unique<TargetCandidateSearch>(right, &rig.right, options.detector);
  }
  const int right_like = right_candidates ? CountAccepted(right_candidates->candidates()) : 0;
  std::optional<CandidateScreen> screen;
  if (options.screen_candidates && left_like > 0 && right_like > 0 &&
      (left_like != static_cast<int>(n) || right_like != static_cast<int>(n))) {
    screen = ScreenCandidates(rig, targets, left_candidates.candidates(),
                              right_candidates->candidates(), options);
    if (screen->left.count == 0 && screen->right.count == 0) screen.reset();
  }
  ImageSearch ls{"left/" + image_name, left_candidates.Refine(screen ? screen->left.reasons
                                                                     : std::vector<std::string>{})};
  ImageSearch rs{"right/" + image_name, {}};
  if (screen) {
    // The screen chose among the candidates (an image may have none left): identification
    // accounts for every candidate and says by which evidence.
    rs.search = right_candidates->Refine(screen->right.reasons);
    IdentifyByEvidence(rig, targets, ls, rs, options, &*screen, &out);
    CropsForReport(left, right, options, &out);
    return out;
  }
  if (right_candidates && (ls.search.status.ok() || n == 1)) rs.search = right_candidates->Refine();
  const bool left_ok = ls.search.status.ok();
  if (!left_ok || !rs.search.status.ok()) {
    const ImageSearch& failed = left_ok ? rs : ls;
    const std::string reason = failed.name + ": " + failed.search.status.message();
    for (TargetDetection& t : out.targets) {
      t.skip_reason = reason;
      t.left.message = left_ok ? "" : reason;
      t.right.message = left_ok ? reason : "";
      SetCandidateCounts(ls, &t.left);
      SetCandidateCounts(rs, &t.right);
      t.left.identification = PlainAccount(ls);
      t.right.identification = PlainAccount(rs);
    }
    out.skip_reason = reason;
    CropsForReport(left, right, options, &out);
    return out;
  }
  const size_t nl = ls.search.targets.size(), nr = rs.search.targets.size();
  if (n == 1 && nl == 1 && nr == 1) {
    out = MeasureOnlyCandidates(rig, targets[0], ls, rs, options);
  } else if (n > 1 && nl == n && nr == n) {
    NameBySizeOrder(rig, targets, ls, rs, options, &out);
  } else {
    IdentifyByEvidence(rig, targets, ls, rs, options, nullptr, &out);
    CropsForReport(left, right, options, &out);
    return out;
  }
  for (TargetDetection& t : out.targets) {
    SetCandidateCounts(ls, &t.left);
    SetCandidateCounts(rs, &t.right);
    t.left.identification = PlainAccount(ls);
    t.right.identification = PlainAccount(rs);
  }
  CropsForReport(left, right, options, &out);
  return out;
}

}  // namespace tcpcal
