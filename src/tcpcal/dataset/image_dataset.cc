#include "tcpcal/dataset/image_dataset.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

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
  Marker marker;
  bool has_marker = false;
};

MarkerType ParseMarkerType(const std::string& name, const std::string& where) {
  if (name == "disk") return MarkerType::kDisk;
  if (name == "sphere") return MarkerType::kSphere;
  throw InputError(where + ": unknown marker type '" + name + "' (expected disk or sphere)");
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
    if (j.contains("markers")) {
      const json& markers = j.at("markers");
      if (!markers.is_array() || markers.empty()) {
        throw InputError(file + ": key markers: expected a non-empty array");
      }
      const json& m = markers.at(0);
      out.marker.type = ParseMarkerType(m.at("type").get<std::string>(), file + ": key markers");
      out.marker.diameter_mm = m.at("diameter_mm").get<double>();
      if (m.contains("center_in_tool_mm")) {
        const auto c = m.at("center_in_tool_mm").get<std::vector<double>>();
        if (c.size() != 3) throw InputError(file + ": key center_in_tool_mm: expected 3 numbers");
        out.marker.center_in_tool = Eigen::Vector3d(c[0], c[1], c[2]);
      }
      out.has_marker = true;
    }
  } catch (const json::exception& e) {
    throw InputError(file + ": " + e.what());
  }
  if (out.has_marker && !(out.marker.diameter_mm > 0.0)) {
    throw InputError(file + ": key markers: diameter_mm must be positive");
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

CameraDetection Detect(const cv::Mat& image, const Camera& camera,
                       const ImageDatasetOptions& options, const std::string& name) {
  CameraDetection d;
  auto target = DetectCircularTarget(image, &camera, options.detector);
  if (!target.ok()) {
    d.message = name + ": " + target.status().message();
    return d;
  }
  d.found = true;
  d.target = *target;
  d.raw_center_px = target->center_px;
  d.center_px = target->center_px;
  const Eigen::Matrix2d j = DistortionJacobianPx(camera, target->ellipse.center);
  d.covariance_px2 = j * target->center_covariance_px2 * j.transpose();
  d.covariance_px2 += Eigen::Matrix2d::Identity() * kMinCenterSigmaPx * kMinCenterSigmaPx;
  const double r = target->ellipse.semi_major + options.crop_margin_px;
  const cv::Rect box(static_cast<int>(std::floor(target->center_px.x() - r)),
                     static_cast<int>(std::floor(target->center_px.y() - r)),
                     static_cast<int>(std::ceil(2 * r)) + 1,
                     static_cast<int>(std::ceil(2 * r)) + 1);
  const cv::Rect clipped = box & cv::Rect(0, 0, image.cols, image.rows);
  d.crop = image(clipped).clone();
  d.crop_origin = clipped.tl();
  return d;
}

// Replaces both cameras' centres by the images of the marker's true centre.
void CorrectBias(const StereoRig& rig, const Marker& marker, DatasetPose* pose) {
  const Eigen::Matrix3d ql = NormalizedConic(pose->left.target.conic, rig.left);
  const Eigen::Matrix3d qr = NormalizedConic(pose->right.target.conic, rig.right);
  const double radius_mm = 0.5 * marker.diameter_mm;
  if (marker.type == MarkerType::kSphere) {
    auto l = SphereCentreFromConic(ql, radius_mm);
    auto r = SphereCentreFromConic(qr, radius_mm);
    if (!l.ok() || !r.ok()) {
      pose->skip_reason =
          "sphere centre correction failed: " + (l.ok() ? r.status() : l.status()).message();
      return;
    }
    pose->left.center_px = PixelFromNormalized(rig.left, l->center_xn);
    pose->right.center_px = PixelFromNormalized(rig.right, r->center_xn);
    pose->tilt_deg = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  auto l = DiskPosesFromConic(ql, radius_mm);
  auto r = DiskPosesFromConic(qr, radius_mm);
  if (!l.ok() || !r.ok()) {
    pose->skip_reason =
        "disk centre correction failed: " + (l.ok() ? r.status() : l.status()).message();
    return;
  }
  const StereoDiskChoice choice = ChooseDiskPosesByStereo(*l, *r, rig.right_from_left);
  const DiskPoseCandidate& cl = (*l)[choice.left];
  const DiskPoseCandidate& cr = (*r)[choice.right];
  pose->left.center_px = PixelFromNormalized(rig.left, cl.center_xn);
  pose->right.center_px = PixelFromNormalized(rig.right, cr.center_xn);
  const double c = std::clamp(cl.normal_in_cam.dot(-cl.center_dir_in_cam), -1.0, 1.0);
  pose->tilt_deg = std::acos(std::abs(c)) * kRadToDeg;
}

}  // namespace

void ImageDatasetOptions::Check() const {
  TCPCAL_CHECK(!marker_diameter_mm || *marker_diameter_mm > 0.0);
  TCPCAL_CHECK(crop_margin_px >= 0);
  detector.Check();
}

std::vector<PixelSample> ImageDataset::Samples() const {
  std::vector<PixelSample> samples;
  for (const DatasetPose& p : poses) {
    if (!p.used()) continue;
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

std::vector<std::string> ImageDataset::SkippedPoses() const {
  std::vector<std::string> out;
  for (const DatasetPose& p : poses) {
    if (!p.used()) out.push_back(p.pose.id + ": " + p.skip_reason);
  }
  return out;
}

ImageDataset LoadImageDataset(const fs::path& dir, const ImageDatasetOptions& options) {
  options.Check();
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": no such dataset folder");
  ImageDataset ds;
  ds.dir = dir;
  const DatasetJson meta = ReadDatasetJson(dir / "dataset.json");
  ds.pose_format = options.pose_format.value_or(meta.pose_format);
  ds.marker = meta.marker;
  if (options.marker_type) ds.marker.type = *options.marker_type;
  if (options.marker_diameter_mm) ds.marker.diameter_mm = *options.marker_diameter_mm;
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
        pose.left = Detect(left, ds.rig.left, options, "left/" + name);
        pose.right = Detect(right, ds.rig.right, options, "right/" + name);
        if (!pose.left.found) {
          pose.skip_reason = pose.left.message;
        } else if (!pose.right.found) {
          pose.skip_reason = pose.right.message;
        } else if (options.correct_bias) {
          CorrectBias(ds.rig, ds.marker, &pose);
        }
      }
    }
    ds.poses.push_back(std::move(pose));
    if (options.progress) options.progress(i + 1, total);
  }
  return ds;
}

}  // namespace tcpcal
