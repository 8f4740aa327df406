#include "tcpcal/dataset/image_dataset.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>

#include "tcpcal/camera/triangulation.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/vision/circle_pose.h"

namespace tcpcal {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr double kRadToDeg = 180.0 / M_PI;
// A centre covariance below this (px, per axis) is not believed: the fit's own figure ignores
// what it cannot see (renderer-like model errors, residual lens-model error), and the ML
// solver's outlier test would reject good poses on a too-small sigma.
constexpr double kMinCenterSigmaPx = 0.01;

struct DatasetJson {
  std::string pose_format = "abb";
  std::string poses_file = "poses.csv";
  std::vector<Marker> targets = {Marker{}};
  bool has_marker = false;
  std::vector<std::string> notes;
};

MarkerType ParseMarkerType(const std::string& name, const std::string& where) {
  if (name == "disk") return MarkerType::kDisk;
  if (name == "sphere") return MarkerType::kSphere;
  throw InputError(where + ": unknown marker type '" + name + "' (expected disk or sphere)");
}

Eigen::Vector3d Vector3(const json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 3) throw InputError(where + ": expected 3 numbers");
  const auto c = value.get<std::vector<double>>();
  const Eigen::Vector3d v(c[0], c[1], c[2]);
  if (!v.allFinite()) throw InputError(where + ": expected finite numbers");
  return v;
}

const json& RequiredKey(const json& object, const std::string& key, const std::string& where) {
  if (!object.contains(key)) throw InputError(where + ": missing key " + key);
  return object.at(key);
}

// One entry of `targets` (new_format) or of the legacy `markers`. where = "FILE: key targets[i]".
Marker ParseTarget(const json& m, bool new_format, const std::string& where) {
  if (!m.is_object()) throw InputError(where + ": expected an object");
  Marker marker;
  if (new_format) {
    marker.id = RequiredKey(m, "id", where).get<std::string>();
    if (marker.id.empty()) throw InputError(where + ".id: must not be empty");
  }
  marker.type = ParseMarkerType(RequiredKey(m, "type", where).get<std::string>(), where + ".type");
  marker.diameter_mm = RequiredKey(m, "diameter_mm", where).get<double>();
  if (!(marker.diameter_mm > 0.0) || !std::isfinite(marker.diameter_mm)) {
    throw InputError(where + ".diameter_mm: must be positive, got " +
                     std::to_string(marker.diameter_mm));
  }
  const std::string position_key = new_format ? "position_in_tool_mm" : "center_in_tool_mm";
  if (new_format || m.contains(position_key)) {
    marker.center_in_tool =
        Vector3(RequiredKey(m, position_key, where), where + "." + position_key);
  }
  if (m.contains("normal_in_tool")) {
    const Eigen::Vector3d n = Vector3(m.at("normal_in_tool"), where + ".normal_in_tool");
    if (n.norm() < 1e-9) throw InputError(where + ".normal_in_tool: must not be zero");
    marker.normal_in_tool = n.normalized();
  }
  return marker;
}

DatasetJson ReadDatasetJson(const fs::path& path) {
  DatasetJson out;
  if (!fs::exists(path)) return out;
  const std::string file = path.string();
  json j;
  try {
    j = json::parse(ReadFileToString(path));
  } catch (const json::parse_error& e) {
    throw InputError(file + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw InputError(file + ": expected a JSON object");
  try {
    if (j.contains("pose_format")) out.pose_format = j.at("pose_format").get<std::string>();
    if (j.contains("poses")) out.poses_file = j.at("poses").get<std::string>();
    if (j.contains("targets") && j.contains("markers")) {
      throw InputError(file + ": keys targets and markers: give one (markers is the older name)");
    }
    if (j.contains("targets")) {
      const json& targets = j.at("targets");
      if (!targets.is_array() || targets.empty()) {
        throw InputError(file + ": key targets: expected a non-empty array");
      }
      out.targets.clear();
      for (size_t i = 0; i < targets.size(); ++i) {
        const std::string where = file + ": key targets[" + std::to_string(i) + "]";
        Marker marker = ParseTarget(targets[i], /*new_format=*/true, where);
        for (const Marker& previous : out.targets) {
          if (previous.id == marker.id) {
            throw InputError(where + ".id: duplicate id '" + marker.id + "'");
          }
        }
        out.targets.push_back(std::move(marker));
      }
      out.has_marker = true;
    } else if (j.contains("markers")) {
      // The older key: its first marker is the TCP target, as before `targets` existed.
      const json& markers = j.at("markers");
      if (!markers.is_array() || markers.empty()) {
        throw InputError(file + ": key markers: expected a non-empty array");
      }
      out.targets = {ParseTarget(markers.at(0), /*new_format=*/false, file + ": key markers[0]")};
      if (markers.size() > 1) {
        out.notes.push_back("dataset.json: key markers: only the first of " +
                            std::to_string(markers.size()) +
                            " markers is used (declare several targets with the key targets)");
      }
      out.has_marker = true;
    }
  } catch (const json::exception& e) {
    throw InputError(file + ": " + e.what());
  }
  return out;
}

// Reads an 8-bit grey image; colour is converted, 16-bit refused. Empty Mat + reason on error.
cv::Mat ReadGreyImage(const fs::path& path, std::string* reason) {
  if (!fs::exists(path)) {
    *reason = path.string() + ": missing";
    return {};
  }
  cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (image.empty()) {
    *reason = path.string() + ": unreadable (not an image OpenCV can decode)";
    return {};
  }
  if (image.depth() != CV_8U) {
    *reason = path.string() + ": not an 8-bit image";
    return {};
  }
  if (image.channels() == 3) cv::cvtColor(image, image, cv::COLOR_BGR2GRAY);
  if (image.channels() == 4) cv::cvtColor(image, image, cv::COLOR_BGRA2GRAY);
  return image;
}

// d(distorted pixel) / d(undistorted pixel) at an undistorted pixel, for mapping the fit's
// covariance (undistorted coordinates) into the image.
Eigen::Matrix2d DistortionJacobianPx(const Camera& camera, const Eigen::Vector2d& undistorted_px) {
  const Eigen::Vector2d xn((undistorted_px.x() - camera.cx) / camera.fx,
                           (undistorted_px.y() - camera.cy) / camera.fy);
  Eigen::Matrix2d dxd_dxn;
  camera.Distort(xn, &dxd_dxn);
  const Eigen::Matrix2d f = Eigen::Vector2d(camera.fx, camera.fy).asDiagonal();
  return f * dxd_dxn * f.inverse();
}

// A found target as a CameraDetection: covariance in image pixels, the crop for the report.
CameraDetection FromTarget(const CircularTarget& target, const cv::Mat& image, const Camera& camera,
                           const ImageDatasetOptions& options) {
  CameraDetection d;
  d.found = true;
  d.target = target;
  d.raw_center_px = target.center_px;
  d.center_px = target.center_px;
  const Eigen::Matrix2d j = DistortionJacobianPx(camera, target.ellipse.center);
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
                       const ImageDatasetOptions& options, const std::string& name) {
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
void CorrectBias(const StereoRig& rig, const Marker& marker, TargetDetection* t) {
  const Eigen::Matrix3d ql = NormalizedConic(t->left.target.conic, rig.left);
  const Eigen::Matrix3d qr = NormalizedConic(t->right.target.conic, rig.right);
  const double radius_mm = 0.5 * marker.diameter_mm;
  if (marker.type == MarkerType::kSphere) {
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
                                       MarkerType type, const Eigen::Vector3d& p_in_sensor) {
  const Eigen::Matrix3d ql = NormalizedConic(left.conic, rig.left);
  constexpr double kUnitRadiusMm = 0.5;  // a 1 mm target
  std::optional<Eigen::Vector3d> center_in_cam;
  if (type == MarkerType::kSphere) {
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
void CheckAcrossCameras(const StereoRig& rig, const Marker& marker,
                        const ImageDatasetOptions& options, TargetDetection* t) {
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
std::string DescribeTargets(const std::vector<Marker>& targets) {
  std::ostringstream out;
  for (size_t i = 0; i < targets.size(); ++i) {
    out << (i ? ", " : "") << targets[i].id << " (" << targets[i].diameter_mm << " mm)";
  }
  return out.str();
}

// Empty when every pair of declared diameters differs by at least min_difference (of the
// larger); else the pair that does not.
std::string TooSimilarDiameters(const std::vector<Marker>& targets, double min_difference) {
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

// The k-th largest ellipse (semi-major axis, undistorted px) is the target with the k-th
// largest diameter. found.size() == targets.size().
std::vector<int> NameBySize(const std::vector<CircularTarget>& found,
                            const std::vector<Marker>& targets) {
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
                                              const std::vector<Marker>& targets,
                                              const ImageDatasetOptions& options) {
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

// The one-target path, as before targets had names; the pose's single entry mirrors it.
void LoadSingleTarget(const ImageDataset& ds, const cv::Mat& left, const cv::Mat& right,
                      const std::string& name, const ImageDatasetOptions& options,
                      DatasetPose* pose) {
  pose->left = Detect(left, ds.rig.left, options, "left/" + name);
  pose->right = Detect(right, ds.rig.right, options, "right/" + name);
  if (!pose->left.found) {
    pose->skip_reason = pose->left.message;
  } else if (!pose->right.found) {
    pose->skip_reason = pose->right.message;
  } else if (options.correct_bias) {
    TargetDetection t;
    t.left = pose->left;
    t.right = pose->right;
    CorrectBias(ds.rig, ds.marker, &t);
    pose->skip_reason = t.skip_reason;
    if (t.skip_reason.empty()) {
      pose->left.center_px = t.left.center_px;
      pose->right.center_px = t.right.center_px;
      pose->tilt_deg = t.tilt_deg;
      pose->normal_in_sensor = t.normal_in_sensor;
    }
  }
  TargetDetection t;
  t.target_id = ds.marker.id;
  t.left = pose->left;
  t.right = pose->right;
  t.tilt_deg = pose->tilt_deg;
  t.normal_in_sensor = pose->normal_in_sensor;
  t.skip_reason = pose->skip_reason;
  pose->targets = {std::move(t)};
}

void LoadSeveralTargets(const ImageDataset& ds, const cv::Mat& left, const cv::Mat& right,
                        const std::string& name, const ImageDatasetOptions& options,
                        DatasetPose* pose) {
  const size_t n = ds.targets.size();
  pose->targets.clear();
  for (const Marker& m : ds.targets) {
    TargetDetection t;
    t.target_id = m.id;
    pose->targets.push_back(std::move(t));
  }
  auto found_left = DetectCircularTargets(left, &ds.rig.left, options.detector);
  auto found_right = found_left.ok() ? DetectCircularTargets(right, &ds.rig.right, options.detector)
                                     : StatusOr<std::vector<CircularTarget>>(found_left.status());
  if (!found_left.ok() || !found_right.ok()) {
    pose->skip_reason = (found_left.ok() ? "right/" : "left/") + name + ": " +
                        (found_left.ok() ? found_right : found_left).status().message();
    for (TargetDetection& t : pose->targets) t.skip_reason = pose->skip_reason;
    return;
  }
  // (left index, right index) of each declared target, -1 when not named.
  std::vector<std::pair<int, int>> named(n, {-1, -1});
  std::string unnamed_reason;
  if (found_left->size() == n && found_right->size() == n) {
    const std::vector<int> l = NameBySize(*found_left, ds.targets);
    const std::vector<int> r = NameBySize(*found_right, ds.targets);
    for (size_t k = 0; k < n; ++k) named[k] = {l[k], r[k]};
  } else {
    named = NameByStereo(ds.rig, *found_left, *found_right, ds.targets, options);
    std::ostringstream m;
    m << "not found in both images (left/" << name << ": " << found_left->size() << ", right/"
      << name << ": " << found_right->size() << " targets, " << n
      << " declared: " << DescribeTargets(ds.targets)
      << "; named by stereo size, this one matched no single left/right pair)";
    unnamed_reason = m.str();
  }
  bool any = false;
  for (size_t k = 0; k < n; ++k) {
    TargetDetection& t = pose->targets[k];
    if (named[k].first < 0) {
      t.skip_reason = "target " + t.target_id + ": " + unnamed_reason;
      continue;
    }
    t.left = FromTarget((*found_left)[named[k].first], left, ds.rig.left, options);
    t.right = FromTarget((*found_right)[named[k].second], right, ds.rig.right, options);
    if (options.correct_bias) CorrectBias(ds.rig, ds.targets[k], &t);
    if (t.used()) CheckAcrossCameras(ds.rig, ds.targets[k], options, &t);
    any = any || t.used();
  }
  const TargetDetection& tcp = pose->targets[0];
  pose->left = tcp.left;
  pose->right = tcp.right;
  pose->tilt_deg = tcp.tilt_deg;
  pose->normal_in_sensor = tcp.normal_in_sensor;
  if (!any) pose->skip_reason = "no target usable: " + tcp.skip_reason;
}

}  // namespace

void ImageDatasetOptions::Check() const {
  TCPCAL_CHECK(!marker_diameter_mm || *marker_diameter_mm > 0.0);
  TCPCAL_CHECK(crop_margin_px >= 0);
  TCPCAL_CHECK(min_diameter_difference >= 0.0 && min_diameter_difference < 1.0);
  TCPCAL_CHECK(max_diameter_mismatch > 0.0);
  detector.Check();
}

std::vector<PixelSample> ImageDataset::Samples() const {
  std::vector<PixelSample> samples;
  for (const DatasetPose& p : poses) {
    if (!p.used()) continue;
    if (!p.targets.empty() && !p.targets[0].used()) continue;  // the TCP target is not
    PixelSample s;
    s.id = p.pose.id;
    s.base_from_flange = p.pose.base_from_flange;
    s.kind = p.pose.kind;
    s.uv_left = p.left.center_px;
    s.uv_right = p.right.center_px;
    Eigen::Matrix4d cov = Eigen::Matrix4d::Zero();
    cov.topLeftCorner<2, 2>() = p.left.covariance_px2;
    cov.bottomRightCorner<2, 2>() = p.right.covariance_px2;
    s.covariance_px2 = cov;
    samples.push_back(s);
  }
  return samples;
}

std::vector<ToolPixelSample> ImageDataset::ToolSamples() const {
  std::vector<ToolPixelSample> samples;
  for (const DatasetPose& p : poses) {
    if (!p.used()) continue;
    ToolPixelSample s;
    s.id = p.pose.id;
    s.base_from_flange = p.pose.base_from_flange;
    s.kind = p.pose.kind;
    for (const TargetDetection& t : p.targets) {
      if (!t.used()) continue;
      TargetPixels pixels;
      pixels.target_id = t.target_id;
      pixels.uv_left = t.left.center_px;
      pixels.uv_right = t.right.center_px;
      Eigen::Matrix4d cov = Eigen::Matrix4d::Zero();
      cov.topLeftCorner<2, 2>() = t.left.covariance_px2;
      cov.bottomRightCorner<2, 2>() = t.right.covariance_px2;
      pixels.covariance_px2 = cov;
      s.targets.push_back(pixels);
    }
    if (!s.targets.empty()) samples.push_back(std::move(s));
  }
  return samples;
}

std::vector<ToolTarget> ImageDataset::ToolTargets() const {
  std::vector<ToolTarget> out;
  for (const Marker& m : targets) out.push_back({.id = m.id, .p_in_tool = m.center_in_tool});
  return out;
}

std::vector<std::string> ImageDataset::SkippedPoses() const {
  std::vector<std::string> out;
  for (const DatasetPose& p : poses) {
    if (!p.used()) out.push_back(p.pose.id + ": " + p.skip_reason);
  }
  return out;
}

std::vector<Marker> DeclaredTargets(const fs::path& dir) {
  return ReadDatasetJson(dir / "dataset.json").targets;
}

ImageDataset LoadImageDataset(const fs::path& dir, const ImageDatasetOptions& options) {
  options.Check();
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": no such dataset folder");
  ImageDataset ds;
  ds.dir = dir;
  const DatasetJson meta = ReadDatasetJson(dir / "dataset.json");
  ds.pose_format = options.pose_format.value_or(meta.pose_format);
  ds.targets = meta.targets;
  if (options.marker_type) ds.targets[0].type = *options.marker_type;
  if (options.marker_diameter_mm) ds.targets[0].diameter_mm = *options.marker_diameter_mm;
  ds.marker = ds.targets[0];
  for (const std::string& n : meta.notes) ds.notes.push_back(n);
  const std::string too_similar =
      ds.targets.size() > 1 ? TooSimilarDiameters(ds.targets, options.min_diameter_difference)
                            : std::string();
  if (!too_similar.empty()) ds.notes.push_back("dataset.json: " + too_similar);
  if (!meta.has_marker && !options.marker_diameter_mm) {
    ds.notes.push_back("no marker given (dataset.json or --marker-diameter-mm): assuming a " +
                       std::to_string(ds.marker.diameter_mm) + " mm disk");
  }

  const fs::path rig_path = dir / "rig.yaml";
  if (!fs::exists(rig_path)) throw InputError(rig_path.string() + ": missing (the stereo rig)");
  ds.rig = LoadStereoRig(rig_path);
  for (const std::string& n : ds.rig.notes) ds.notes.push_back("rig.yaml: " + n);

  const PoseFileFormat format =
      ParsePoseFileFormat(ds.pose_format, (dir / "dataset.json").string());
  PoseFileOptions pose_options;
  pose_options.robot = options.robot;
  const std::vector<RobotPose> robot_poses =
      ReadPoseFile(dir / meta.poses_file, format, pose_options);

  const int total = static_cast<int>(robot_poses.size());
  for (int i = 0; i < total; ++i) {
    DatasetPose pose;
    pose.pose = robot_poses[i];
    const std::string name = pose.pose.id + ".png";
    std::string reason;
    const cv::Mat left = ReadGreyImage(dir / "left" / name, &reason);
    const cv::Mat right = left.empty() ? cv::Mat() : ReadGreyImage(dir / "right" / name, &reason);
    if (left.empty() || right.empty()) {
      pose.skip_reason = reason;
    } else {
      if (!ds.rig.left.HasImageSize()) {
        ds.rig.left.width = left.cols;
        ds.rig.left.height = left.rows;
        ds.rig.right.width = right.cols;
        ds.rig.right.height = right.rows;
        ds.notes.push_back("image size taken from the images: " + std::to_string(left.cols) + "x" +
                           std::to_string(left.rows));
      }
      if (left.cols != ds.rig.left.width || left.rows != ds.rig.left.height ||
          right.cols != ds.rig.right.width || right.rows != ds.rig.right.height) {
        pose.skip_reason = name + ": image size differs from the rig's";
      } else {
        if (!too_similar.empty()) {
          pose.skip_reason = too_similar;
        } else if (ds.targets.size() == 1) {
          LoadSingleTarget(ds, left, right, name, options, &pose);
        } else {
          LoadSeveralTargets(ds, left, right, name, options, &pose);
        }
      }
    }
    if (pose.targets.empty()) {
      for (const Marker& m : ds.targets) {
        TargetDetection t;
        t.target_id = m.id;
        t.skip_reason = pose.skip_reason;
        pose.targets.push_back(std::move(t));
      }
    }
    ds.poses.push_back(std::move(pose));
    if (options.progress) options.progress(i + 1, total);
  }
  return ds;
}

}  // namespace tcpcal
