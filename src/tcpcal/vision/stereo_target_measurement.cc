#include "tcpcal/vision/stereo_target_measurement.h"

#include <algorithm>
#include <cmath>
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

// A found target as a CameraDetection: covariance in image pixels, the crop for the report.
CameraDetection FromTarget(const CircularTarget& target, const cv::Mat& image, const Camera& camera,
                           const StereoTargetOptions& options) {
  CameraDetection d;
  d.found = true;
  d.target = target;
  d.raw_center_px = target.center_px;
  d.center_px = target.center_px;
  const Eigen::Matrix2d j = camera.DistortionJacobianPx(target.ellipse.center);
  d.covariance_px2 = j * target.center_covariance_px2 * j.transpose();
  d.covariance_px2 += Eigen::Matrix2d::Identity() * kMinCenterSigmaPx * kMinCenterSigmaPx;
  const double r = target.ellipse.semi_major + options.crop_margin_px;
  const cv::Rect box(static_cast<int>(std::floor(target.center_px.x() - r)),
                     static_cast<int>(std::floor(target.center_px.y() - r)),
                     static_cast<int>(std::ceil(2 * r)) + 1,
                     static_cast<int>(std::ceil(2 * r)) + 1);
  const cv::Rect clipped = box & cv::Rect(0, 0, image.cols, image.rows);
  d.crop = image(clipped).clone();
  d.crop_origin = clipped.tl();
  return d;
}

CameraDetection Detect(const cv::Mat& image, const Camera& camera,
                       const StereoTargetOptions& options, const std::string& name) {
  auto target = DetectCircularTarget(image, &camera, options.detector);
  if (!target.ok()) {
    CameraDetection d;
    d.message = name + ": " + target.status().message();
    return d;
  }
  return FromTarget(*target, image, camera, options);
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

// The diameter (mm) a target of `type` must have for its left ellipse to lie at the distance
// of p_in_sensor: the conic's pose for a radius r is at a distance proportional to r.
std::optional<double> StereoDiameterMm(const StereoRig& rig, const CircularTarget& left,
                                       TargetType type, const Eigen::Vector3d& p_in_sensor) {
  const Eigen::Matrix3d ql = NormalizedConic(left.conic, rig.left);
  constexpr double kUnitRadiusMm = 0.5;  // a 1 mm target
  std::optional<Eigen::Vector3d> center_in_cam;
  if (type == TargetType::kSphere) {
    auto sphere = SphereCentreFromConic(ql, kUnitRadiusMm);
    if (sphere.ok()) center_in_cam = sphere->center_in_cam;
  } else {
    auto disk = DiskPosesFromConic(ql, kUnitRadiusMm);
    // Both candidates have the same distance to first order.
    if (disk.ok()) center_in_cam = (*disk)[0].center_in_cam;
  }
  if (!center_in_cam || !(center_in_cam->norm() > 0.0)) return std::nullopt;
  return p_in_sensor.norm() / center_in_cam->norm();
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

// When an image shows another count of targets than declared (one hidden, a reflection), size
// order means nothing. Each declared target is then the one left/right pair of ellipses that
// triangulates (raw centres, max_pair_residual_px) to a point whose stereo diameter is its
// declared one (max_diameter_mismatch); -1 when no pair or several pairs qualify.
constexpr double kMaxPairResidualPx = 2.0;  // raw centres carry up to ~0.4 px of bias
std::vector<std::pair<int, int>> NameByStereo(const StereoRig& rig,
                                              const std::vector<CircularTarget>& left,
                                              const std::vector<CircularTarget>& right,
                                              const std::vector<ToolTarget>& targets,
                                              const StereoTargetOptions& options) {
  std::vector<std::pair<int, int>> named(targets.size(), {-1, -1});
  for (size_t k = 0; k < targets.size(); ++k) {
    int matches = 0;
    for (size_t i = 0; i < left.size(); ++i) {
      for (size_t j = 0; j < right.size(); ++j) {
        auto point = TriangulateLinear(rig, left[i].center_px, right[j].center_px);
        if (!point.ok() || point->residual_px.maxCoeff() > kMaxPairResidualPx) continue;
        const auto d = StereoDiameterMm(rig, left[i], targets[k].type, point->p_in_sensor);
        if (!d || std::abs(*d / targets[k].diameter_mm - 1.0) > options.max_diameter_mismatch) {
          continue;
        }
        ++matches;
        named[k] = {static_cast<int>(i), static_cast<int>(j)};
      }
    }
    if (matches != 1) named[k] = {-1, -1};
  }
  return named;
}

// One declared target: the path of one-target datasets, which reports the TCP target's
// detection and correction failures as the pair's.
StereoTargetMeasurement MeasureOneTarget(const cv::Mat& left, const cv::Mat& right,
                                         const StereoRig& rig, const ToolTarget& target,
                                         const StereoTargetOptions& options,
                                         const std::string& name) {
  TargetDetection t;
  t.target_id = target.id;
  t.tilt_deg = 0.0;
  t.left = Detect(left, rig.left, options, "left/" + name);
  t.right = Detect(right, rig.right, options, "right/" + name);
  if (!t.left.found) {
    t.skip_reason = t.left.message;
  } else if (!t.right.found) {
    t.skip_reason = t.right.message;
  } else if (options.correct_bias) {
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

StereoTargetMeasurement MeasureSeveralTargets(const cv::Mat& left, const cv::Mat& right,
                                              const StereoRig& rig,
                                              const std::vector<ToolTarget>& targets,
                                              const StereoTargetOptions& options,
                                              const std::string& name) {
  const size_t n = targets.size();
  StereoTargetMeasurement out;
  for (const ToolTarget& m : targets) {
    TargetDetection t;
    t.target_id = m.id;
    out.targets.push_back(std::move(t));
  }
  auto found_left = DetectCircularTargets(left, &rig.left, options.detector);
  auto found_right = found_left.ok() ? DetectCircularTargets(right, &rig.right, options.detector)
                                     : StatusOr<std::vector<CircularTarget>>(found_left.status());
  if (!found_left.ok() || !found_right.ok()) {
    out.skip_reason = (found_left.ok() ? "right/" : "left/") + name + ": " +
                      (found_left.ok() ? found_right : found_left).status().message();
    for (TargetDetection& t : out.targets) t.skip_reason = out.skip_reason;
    return out;
  }
  // (left index, right index) of each declared target, -1 when not named.
  std::vector<std::pair<int, int>> named(n, {-1, -1});
  std::string unnamed_reason;
  if (found_left->size() == n && found_right->size() == n) {
    const std::vector<int> l = NameBySize(*found_left, targets);
    const std::vector<int> r = NameBySize(*found_right, targets);
    for (size_t k = 0; k < n; ++k) named[k] = {l[k], r[k]};
  } else {
    named = NameByStereo(rig, *found_left, *found_right, targets, options);
    std::ostringstream m;
    m << "not found in both images (left/" << name << ": " << found_left->size() << ", right/"
      << name << ": " << found_right->size() << " targets, " << n
      << " declared: " << DescribeTargets(targets)
      << "; named by stereo size, this one matched no single left/right pair)";
    unnamed_reason = m.str();
  }
  bool any = false;
  for (size_t k = 0; k < n; ++k) {
    TargetDetection& t = out.targets[k];
    if (named[k].first < 0) {
      t.skip_reason = "target " + t.target_id + ": " + unnamed_reason;
      continue;
    }
    t.left = FromTarget((*found_left)[named[k].first], left, rig.left, options);
    t.right = FromTarget((*found_right)[named[k].second], right, rig.right, options);
    if (options.correct_bias) CorrectBias(rig, targets[k], &t);
    if (t.used()) CheckAcrossCameras(rig, targets[k], options, &t);
    any = any || t.used();
  }
  if (!any) out.skip_reason = "no target usable: " + out.targets[0].skip_reason;
  return out;
}

}  // namespace

void StereoTargetOptions::Check() const {
  TCPCAL_CHECK(crop_margin_px >= 0);
  TCPCAL_CHECK(min_diameter_difference >= 0.0 && min_diameter_difference < 1.0);
  TCPCAL_CHECK(max_diameter_mismatch > 0.0);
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

StereoTargetMeasurement MeasureStereoTargets(const cv::Mat& left, const cv::Mat& right,
                                             const StereoRig& rig,
                                             const std::vector<ToolTarget>& targets,
                                             const StereoTargetOptions& options,
                                             const std::string& image_name) {
  TCPCAL_CHECK(!targets.empty());
  if (targets.size() == 1) {
    return MeasureOneTarget(left, right, rig, targets[0], options, image_name);
  }
  return MeasureSeveralTargets(left, right, rig, targets, options, image_name);
}

}  // namespace tcpcal
