// bench/centre_accuracy: accuracy of the image of a disk's centre, our detector
// against the two OpenCV ways of finding a blob's centre. A plain program printing a markdown
// table (BENCHMARKS.md holds a full run with its command).
//
// Each sample: a 6 mm disk at a random place near where the paper-2015 rig's optical axes meet
// (+-8 mm across, +-10 mm in depth, ~165 mm away), its normal tilted by the setting's angle
// from the left camera's line of sight about a random axis (redrawn until the disk faces the
// right camera within 75 deg), rendered in both cameras by the simulator's renderer
// (sim/renderer.h: exact area coverage, the simulator's 0.7 px defocus, the setting's read
// noise). Errors are the left camera's, against the exact projection of the disk's centre
// (Camera::Project), as the 2-D RMS over the samples:
//   ours raw        DetectCircularTarget's ellipse centre (vision/target_detector.h);
//   ours corrected  the image of the true centre from the conic, the candidate chosen by
//                   stereo (vision/circle_pose.h, as pipeline/image_dataset.cc does);
//   SimpleBlobDetector  cv::SimpleBlobDetector's keypoint (the blob centroid, averaged over its
//                   threshold steps), shape filters off so that tilted disks pass;
//   fitEllipse      cv::fitEllipse on the largest external contour of the Otsu-thresholded
//                   image.
// Two more columns explain the rest: the perspective bias in theory (DiskBiasPx: the exact
// image ellipse's centre minus the projected centre), which every raw estimate shares, and our
// raw centre minus (projection + that bias), the detector's own error on the ellipse centre.
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tcpcal/camera/stereo_geometry.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/sim/renderer.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/util/number_format.h"
#include "tcpcal/util/units.h"
#include "tcpcal/vision/circle_pose.h"
#include "tcpcal/vision/target_detector.h"

namespace tcpcal {
namespace {

constexpr double kDiskDiameterMm = 6.0;
// A disk seen more obliquely than this by the right camera is redrawn: at 50 deg tilt from the
// left camera some azimuths would show the right camera an edge-on disk.
constexpr double kMaxRightFacingDeg = 75.0;

enum Method {
  kOursRaw,
  kOursCorrected,
  kBlobDetector,
  kFitEllipse,
  // Not methods: the theoretical perspective bias (DiskBiasPx, the centre of the exact image
  // ellipse minus the projected centre), and our raw centre against that ellipse centre (the
  // detector's own error, bias removed).
  kTheoryBias,
  kOursRawMinusBias,
  kNumMethods
};

std::optional<Eigen::Vector2d> BlobDetectorCentre(const cv::Mat& image,
                                                  const Eigen::Vector2d& near_px) {
  cv::SimpleBlobDetector::Params params;
  params.blobColor = 255;
  params.minThreshold = 20;
  params.maxThreshold = 220;
  params.thresholdStep = 10;
  params.minArea = 20;
  params.maxArea = 1e6;
  params.filterByCircularity = false;
  params.filterByInertia = false;
  params.filterByConvexity = false;
  static thread_local cv::Ptr<cv::SimpleBlobDetector> detector =
      cv::SimpleBlobDetector::create(params);
  std::vector<cv::KeyPoint> keypoints;
  detector->detect(image, keypoints);
  std::optional<Eigen::Vector2d> best;
  for (const cv::KeyPoint& k : keypoints) {
    const Eigen::Vector2d c(k.pt.x, k.pt.y);
    if (!best || (c - near_px).norm() < (*best - near_px).norm()) best = c;
  }
  return best;
}

std::optional<Eigen::Vector2d> FitEllipseCentre(const cv::Mat& image) {
  cv::Mat binary;
  cv::threshold(image, binary, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(binary, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const std::vector<cv::Point>* largest = nullptr;
  double largest_area = 0.0;
  for (const auto& c : contours) {
    const double a = cv::contourArea(c);
    if (c.size() >= 5 && a > largest_area) {
      largest_area = a;
      largest = &c;
    }
  }
  if (largest == nullptr) return std::nullopt;
  const cv::RotatedRect e = cv::fitEllipse(*largest);
  return Eigen::Vector2d(e.center.x, e.center.y);
}

// camera_from_tool of a disk (normal = tool z) centred at p_in_camera with that normal.
Rigid3 DiskPose(const Eigen::Vector3d& p_in_camera, const Eigen::Vector3d& normal_in_camera) {
  return Rigid3(RotationBetween(Eigen::Vector3d::UnitZ(), normal_in_camera), p_in_camera);
}

struct Errors {
  std::vector<double> squared[kNumMethods];
  int failed[kNumMethods] = {};
};

Errors RunSetting(const StereoRig& rig, const Eigen::Vector3d& centre_in_sensor, double tilt_deg,
                  double noise_dn, int samples, std::uint64_t seed) {
  Errors out;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  RenderOptions render = DefaultSimulationRenderOptions();
  render.read_noise_dn = noise_dn;
  ToolTarget disk;
  disk.diameter_mm = kDiskDiameterMm;
  const Eigen::Vector3d right_centre_in_sensor = rig.right_from_left.Inverse().translation;
  const TargetDetectorOptions detector;
  for (int i = 0; i < samples; ++i) {
    const Eigen::Vector3d p =
        centre_in_sensor + Eigen::Vector3d(8.0 * unit(rng), 8.0 * unit(rng), 10.0 * unit(rng));
    const Eigen::Vector3d towards_left = -p.normalized();
    Eigen::Vector3d normal = towards_left;
    for (int attempt = 0; attempt < 100; ++attempt) {
      // A random axis perpendicular to the line of sight.
      const Eigen::Vector3d a =
          towards_left.cross(Eigen::Vector3d(unit(rng), unit(rng), unit(rng))).normalized();
      normal = Eigen::AngleAxisd(tilt_deg * kDegToRad, a) * towards_left;
      const Eigen::Vector3d towards_right = (right_centre_in_sensor - p).normalized();
      if (std::acos(std::clamp(normal.dot(towards_right), -1.0, 1.0)) <
          kMaxRightFacingDeg * kDegToRad) {
        break;
      }
    }
    const Rigid3 left_from_tool = DiskPose(p, normal);
    const cv::Mat left =
        RenderMarkers(rig.left, {TargetInCamera{disk, left_from_tool}}, render, rng);
    const cv::Mat right = RenderMarkers(
        rig.right, {TargetInCamera{disk, rig.right_from_left * left_from_tool}}, render, rng);
    const std::optional<Eigen::Vector2d> truth = rig.left.Project(p);
    if (!truth) continue;
    auto record = [&](int m, const std::optional<Eigen::Vector2d>& c) {
      if (c) {
        out.squared[m].push_back((*c - *truth).squaredNorm());
      } else {
        ++out.failed[m];
      }
    };
    const StatusOr<Eigen::Vector2d> bias = DiskBiasPx(rig.left, p, normal, 0.5 * kDiskDiameterMm);
    if (bias.ok()) out.squared[kTheoryBias].push_back(bias->squaredNorm());
    auto l = DetectCircularTarget(left, &rig.left, detector);
    if (l.ok() && bias.ok()) {
      out.squared[kOursRawMinusBias].push_back((l->center_px - *truth - *bias).squaredNorm());
    }
    auto r = DetectCircularTarget(right, &rig.right, detector);
    record(kOursRaw, l.ok() ? std::optional<Eigen::Vector2d>(l->center_px) : std::nullopt);
    std::optional<Eigen::Vector2d> corrected;
    if (l.ok() && r.ok()) {
      const double radius_mm = 0.5 * kDiskDiameterMm;
      auto dl = DiskPosesFromConic(NormalizedConic(l->conic, rig.left), radius_mm);
      auto dr = DiskPosesFromConic(NormalizedConic(r->conic, rig.right), radius_mm);
      if (dl.ok() && dr.ok()) {
        const StereoDiskChoice choice = ChooseDiskPosesByStereo(*dl, *dr, rig.right_from_left);
        corrected = PixelFromNormalized(rig.left, (*dl)[choice.left].center_xn);
      }
    }
    record(kOursCorrected, corrected);
    record(kBlobDetector, BlobDetectorCentre(left, *truth));
    record(kFitEllipse, FitEllipseCentre(left));
  }
  return out;
}

double Rms(const std::vector<double>& squared) {
  if (squared.empty()) return NAN;
  double sum = 0.0;
  for (double v : squared) sum += v;
  return std::sqrt(sum / static_cast<double>(squared.size()));
}

int Usage(const char* argv0) {
  std::cerr << "usage: " << argv0
            << " [--samples N] [--quick] [--seed S]\n"
               "  --samples: renders per tilt and noise setting (default 100; --quick: 10)\n";
  return 2;
}

int Main(int argc, char** argv) {
  int samples = 100;
  bool samples_given = false, quick = false;
  std::uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") {
      quick = true;
    } else if (a == "--samples" && i + 1 < argc) {
      samples = std::atoi(argv[++i]);
      samples_given = true;
    } else if (a == "--seed" && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else {
      return Usage(argv[0]);
    }
  }
  if (quick && !samples_given) samples = 10;
  if (samples < 1) return Usage(argv[0]);
  StatusOr<StereoRig> rig = StereoRigPreset("paper-2015");
  if (!rig.ok()) {
    std::cerr << rig.status().message() << "\n";
    return 1;
  }
  const StereoGeometry geometry = DescribeStereoRig(*rig);
  if (!geometry.closest_approach) {
    std::cerr << "paper-2015 rig: optical axes do not converge\n";
    return 1;
  }
  const Eigen::Vector3d centre = geometry.closest_approach->midpoint_in_sensor;
  const auto start = std::chrono::steady_clock::now();
  std::cout << "## bench/centre_accuracy: " << samples << " samples per row, seed " << seed
            << "\n\n6 mm disk at " << FormatFixed(centre.norm(), 0)
            << " mm, blur 0.7 px; 2-D RMS error (px) of the left camera's centre against the "
               "exact projection of the disk centre; failures in brackets.\n\n"
            << "| tilt | read noise | ours raw | ours corrected | SimpleBlobDetector | "
               "fitEllipse (Otsu) | perspective bias (theory) | ours raw - bias | raw / "
               "corrected | SimpleBlobDetector / corrected |\n"
            << "|---|---|---|---|---|---|---|---|---|---|\n";
  std::uint64_t setting_seed = seed;
  for (double tilt : {0.0, 30.0, 50.0}) {
    for (double dn : {1.0, 2.0, 4.0}) {
      const Errors e = RunSetting(*rig, centre, tilt, dn, samples, setting_seed++);
      std::cout << "| " << FormatFixed(tilt, 0) << " deg | " << FormatFixed(dn, 0) << " DN |";
      double rms[kNumMethods];
      for (int m = 0; m < kNumMethods; ++m) {
        rms[m] = Rms(e.squared[m]);
        std::cout << " " << FormatFixed(rms[m], 4);
        if (e.failed[m] > 0) std::cout << " (" << e.failed[m] << ")";
        std::cout << " |";
      }
      std::cout << " " << FormatFixed(rms[kOursRaw] / rms[kOursCorrected], 1) << "x | "
                << FormatFixed(rms[kBlobDetector] / rms[kOursCorrected], 1) << "x |\n";
    }
  }
  std::cout << "\nTotal wall time: "
            << FormatFixed(
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                   0)
            << " s\n";
  return 0;
}

}  // namespace
}  // namespace tcpcal

int main(int argc, char** argv) { return tcpcal::Main(argc, argv); }
