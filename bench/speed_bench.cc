// Speed of the measurement pipeline, one core per benchmark:
//  - target detection in one 1280x1024 image of the default simulated dataset (pose t01, left
//    camera: 6 mm disk, blur 0.7 px, 2 DN), full frame and with an ROI hint around where the
//    target is expected, beside OpenCV's SimpleBlobDetector and cv::fitEllipse on the Otsu
//    contour over the full frame (the centre_accuracy program compares their accuracy);
//  - target detection in one cluttered 1280x1024 image (sim/testing/cluttered_view.h: the
//    6 mm disk on an 18 mm dark plate with four 2.5 mm screws, textured background with round
//    parts, lighting gradient, glints; paper-2015 left camera, 165 mm, tilt 20 deg), full frame:
//    the detector as it is (nested blobs, two Otsu levels), with one level, and the outermost
//    blobs of one level only (the detector before; it does not find the disk there); and every
//    image of a cluttered simulated calibration (seed 1, 24 images), per image;
//  - triangulation of one stereo pair (linear and optimal);
//  - the `ml` solve on pixel samples (sim/synthetic_scene.h: copies of the paper's 6 + 6
//    design, 0.05 px centre noise, 0.02 mm robot noise) for 12 to 10,000 poses, with and
//    without outlier rejection: the cost must grow linearly;
//  - end to end: CalibrateDataset (pipeline/dataset_calibration.h) on the default 12-pair
//    dataset, written once by WriteDataset into a temporary folder: PNG decoding, detection,
//    bias correction and the `ml` solve.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>
#include <vector>

#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/camera/triangulation.h"
#include "tcpcal/dataset/dataset_writer.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/pipeline/dataset_calibration.h"
#include "tcpcal/sim/scene.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/sim/synthetic_scene.h"
#include "tcpcal/sim/testing/cluttered_view.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/units.h"
#include "tcpcal/vision/stereo_target_measurement.h"
#include "tcpcal/vision/target_detector.h"

namespace tcpcal {
namespace {

namespace fs = std::filesystem;

// The default simulated dataset, rendered once.
const SimulatedDataset& DefaultDataset() {
  static const SimulatedDataset* dataset = [] {
    StatusOr<SimulatedDataset> ds = Simulate(SimulationOptions{});
    TCPCAL_CHECK_MSG(ds.ok(), ds.status().ToString());
    return new SimulatedDataset(std::move(ds).value());
  }();
  return *dataset;
}

void BM_DetectFullFrame(benchmark::State& state) {
  const SimulatedDataset& ds = DefaultDataset();
  const SimulatedPose& pose = ds.poses.front();
  const TargetDetectorOptions options;
  for (auto _ : state) {
    auto target = DetectCircularTarget(pose.left_image, &ds.cell.rig.left, options);
    if (!target.ok()) state.SkipWithError(target.status().ToString().c_str());
    benchmark::DoNotOptimize(target);
  }
}
BENCHMARK(BM_DetectFullFrame)->Unit(benchmark::kMillisecond);

// The ROI a caller with a prediction (the previous pose, the planned trajectory) would give:
// 128 px square around the expected centre, about four target diameters.
void BM_DetectRoi(benchmark::State& state) {
  const SimulatedDataset& ds = DefaultDataset();
  const SimulatedPose& pose = ds.poses.front();
  TargetDetectorOptions options;
  options.expected_center_px = pose.gt_uv_left;
  options.roi = cv::Rect(static_cast<int>(pose.gt_uv_left.x()) - 64,
                         static_cast<int>(pose.gt_uv_left.y()) - 64, 128, 128);
  for (auto _ : state) {
    auto target = DetectCircularTarget(pose.left_image, &ds.cell.rig.left, options);
    if (!target.ok()) state.SkipWithError(target.status().ToString().c_str());
    benchmark::DoNotOptimize(target);
  }
}
BENCHMARK(BM_DetectRoi)->Unit(benchmark::kMillisecond);

// One cluttered full-frame image, rendered once.
const cv::Mat& ClutteredImage() {
  static const cv::Mat* image = [] {
    const Camera camera = StereoRigPreset("paper-2015")->left;
    const Eigen::Vector3d p(20.0, -10.0, 165.0);
    const Eigen::Quaterniond q =
        RotationBetween(Eigen::Vector3d::UnitZ(), -p.normalized()) *
        Eigen::Quaterniond(Eigen::AngleAxisd(20.0 * kDegToRad, Eigen::Vector3d::UnitX()));
    return new cv::Mat(
        tcpcal::testing::RenderClutteredView(camera, Rigid3(q, p), {ToolTarget{}}, {}, 1));
  }();
  return *image;
}

// Arg: 0 = as it is, 1 = one Otsu level, 2 = outermost blobs of one level (before).
void BM_DetectClutteredFullFrame(benchmark::State& state) {
  const cv::Mat& image = ClutteredImage();
  const Camera camera = StereoRigPreset("paper-2015")->left;
  TargetDetectorOptions options;
  if (state.range(0) >= 1) options.threshold_levels = 1;
  if (state.range(0) >= 2) options.nested_blobs = false;
  size_t candidates = 0, targets = 0;
  for (auto _ : state) {
    TargetSearch search = SearchCircularTargets(image, &camera, options);
    candidates = search.candidates.size();
    targets = search.targets.size();
    benchmark::DoNotOptimize(search);
  }
  state.counters["candidates"] = static_cast<double>(candidates);
  state.counters["accepted"] = static_cast<double>(targets);
}
BENCHMARK(BM_DetectClutteredFullFrame)
    ->ArgName("variant")
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);

// Every image of a cluttered simulated calibration (`tcpcal simulate --scene cluttered`, seed 1:
// 12 poses x 2 cameras, each its own view of the cell, glints and screws), full frame: the time
// per image, averaged over the 24, so that one lucky frame does not decide.
const SimulatedDataset& ClutteredDataset(int seed = 1) {
  static std::map<int, const SimulatedDataset*> datasets;
  const SimulatedDataset*& dataset = datasets[seed];
  if (dataset == nullptr) {
    SimulationOptions o;
    o.seed = seed;
    o.scene.kind = SceneKind::kCluttered;
    StatusOr<SimulatedDataset> ds = Simulate(o);
    TCPCAL_CHECK_MSG(ds.ok(), ds.status().ToString());
    dataset = new SimulatedDataset(std::move(ds).value());
  }
  return *dataset;
}

void BM_DetectClutteredDatasetPerImage(benchmark::State& state) {
  const SimulatedDataset& ds = ClutteredDataset();
  const TargetDetectorOptions options;
  std::vector<std::pair<const cv::Mat*, const Camera*>> images;
  for (const SimulatedPose& pose : ds.poses) {
    images.push_back({&pose.left_image, &ds.cell.rig.left});
    images.push_back({&pose.right_image, &ds.cell.rig.right});
  }
  size_t candidates = 0;
  for (auto _ : state) {
    for (const auto& [image, camera] : images) {
      TargetSearch search = SearchCircularTargets(*image, camera, options);
      candidates += search.candidates.size();
      benchmark::DoNotOptimize(search);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(images.size()));
  state.counters["images"] = static_cast<double>(images.size());
  state.counters["ms_per_image"] =
      benchmark::Counter(static_cast<double>(state.iterations() * images.size()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["candidates_per_image"] =
      static_cast<double>(candidates) / static_cast<double>(state.iterations() * images.size());
}
BENCHMARK(BM_DetectClutteredDatasetPerImage)->Unit(benchmark::kMillisecond);

// The same 12 stereo pairs as calibrate measures them (MeasureStereoTargets: both images'
// detection, the stereo screen, the refinement of what it keeps, identification by evidence,
// the centres' bias correction), per image. screen:0 refines every target-like candidate, the
// detector before the screen, side by side; seed: the simulated cell (each its own view of the
// clutter).
void BM_MeasureClutteredDatasetPerImage(benchmark::State& state) {
  const SimulatedDataset& ds = ClutteredDataset(static_cast<int>(state.range(1)));
  StereoTargetOptions options;
  options.screen_candidates = state.range(0) != 0;
  const std::vector<ToolTarget>& targets = ds.cell.markers;
  size_t used = 0;
  for (auto _ : state) {
    for (size_t k = 0; k < ds.poses.size(); ++k) {
      const StereoTargetMeasurement m = MeasureStereoTargets(
          ds.poses[k].left_image, ds.poses[k].right_image, ds.cell.rig, targets, options, "o.png");
      used += m.used();
      benchmark::DoNotOptimize(m);
    }
  }
  const double images = 2.0 * static_cast<double>(state.iterations() * ds.poses.size());
  state.counters["ms_per_image"] =
      benchmark::Counter(images, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["pairs_used"] = 2.0 * static_cast<double>(used) / images;
}
BENCHMARK(BM_MeasureClutteredDatasetPerImage)
    ->ArgNames({"screen", "seed"})
    ->ArgsProduct({{0, 1}, {1, 2, 3}})
    ->Unit(benchmark::kMillisecond);

// The same parameters as bench/centre_accuracy.cc.
void BM_OpenCvSimpleBlobDetector(benchmark::State& state) {
  const cv::Mat& image = DefaultDataset().poses.front().left_image;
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
  cv::Ptr<cv::SimpleBlobDetector> detector = cv::SimpleBlobDetector::create(params);
  for (auto _ : state) {
    std::vector<cv::KeyPoint> keypoints;
    detector->detect(image, keypoints);
    if (keypoints.empty()) state.SkipWithError("no blob");
    benchmark::DoNotOptimize(keypoints);
  }
}
BENCHMARK(BM_OpenCvSimpleBlobDetector)->Unit(benchmark::kMillisecond);

void BM_OpenCvFitEllipseOtsu(benchmark::State& state) {
  const cv::Mat& image = DefaultDataset().poses.front().left_image;
  for (auto _ : state) {
    cv::Mat binary;
    cv::threshold(image, binary, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(binary, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    size_t largest = 0;
    for (size_t i = 1; i < contours.size(); ++i) {
      if (contours[i].size() > contours[largest].size()) largest = i;
    }
    if (contours.empty() || contours[largest].size() < 5) {
      state.SkipWithError("no contour");
      break;
    }
    cv::RotatedRect e = cv::fitEllipse(contours[largest]);
    benchmark::DoNotOptimize(e);
  }
}
BENCHMARK(BM_OpenCvFitEllipseOtsu)->Unit(benchmark::kMillisecond);

void BM_Triangulate(benchmark::State& state) {
  const SimulatedDataset& ds = DefaultDataset();
  const SimulatedPose& pose = ds.poses.front();
  const bool optimal = state.range(0) != 0;
  for (auto _ : state) {
    auto t = optimal ? TriangulateOptimal(ds.cell.rig, pose.gt_uv_left, pose.gt_uv_right)
                     : TriangulateLinear(ds.cell.rig, pose.gt_uv_left, pose.gt_uv_right);
    if (!t.ok()) state.SkipWithError(t.status().ToString().c_str());
    benchmark::DoNotOptimize(t);
  }
}
BENCHMARK(BM_Triangulate)->ArgName("optimal")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// n poses: copies of the paper's design whose tilt angle cycles through 15..35 deg, so that
// copies are not identical; each pose gets its own noise draw.
struct MlProblem {
  StereoRig rig;
  NoiseModel noise;
  std::vector<PixelSample> pixels;
};

MlProblem MakeMlProblem(int num_poses) {
  MlProblem p;
  StatusOr<StereoRig> rig = StereoRigPreset("paper-2015");
  TCPCAL_CHECK(rig.ok());
  p.rig = *rig;
  TcpDesign design;
  for (int copy = 0; static_cast<int>(design.base_from_flange.size()) < num_poses; ++copy) {
    PaperDesignOptions o;
    o.tilt_deg = 15.0 + 5.0 * (copy % 5);
    const TcpDesign d = PaperDesign(o);
    design.base_from_flange.insert(design.base_from_flange.end(), d.base_from_flange.begin(),
                                   d.base_from_flange.end());
    design.kinds.insert(design.kinds.end(), d.kinds.begin(), d.kinds.end());
  }
  design.base_from_flange.resize(num_poses);
  design.kinds.resize(num_poses);
  SyntheticSceneOptions scene;
  scene.noise.sigma_px = 0.05;
  scene.noise.robot_sigma_mm = 0.02;
  scene.noise.robot_sigma_deg = 0.002;
  p.noise = scene.noise;
  p.pixels = SimulateTcpScene(design, scene, &p.rig).pixels;
  return p;
}

void BM_MlSolve(benchmark::State& state) {
  const MlProblem problem = MakeMlProblem(static_cast<int>(state.range(0)));
  MaximumLikelihoodOptions options;
  options.reject_outliers = state.range(1) != 0;
  int rejected = 0;
  for (auto _ : state) {
    auto estimate =
        EstimateTcpMaximumLikelihood(problem.rig, problem.pixels, problem.noise, options);
    if (!estimate.ok()) {
      state.SkipWithError(estimate.status().ToString().c_str());
      break;
    }
    rejected = static_cast<int>(estimate->rejected_poses.size());
    benchmark::DoNotOptimize(estimate);
  }
  state.counters["rejected"] = rejected;
  state.counters["s_per_pose"] = benchmark::Counter(
      static_cast<double>(state.range(0)),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_MlSolve)
    ->ArgNames({"poses", "reject"})
    ->ArgsProduct({{12, 100, 1000, 10000}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// The folder of the default dataset, written once (removed by main).
fs::path DatasetDir() {
  static const fs::path dir = [] {
    const fs::path d =
        fs::temp_directory_path() / ("tcpcal_speed_bench_" + std::to_string(::getpid()));
    WriteDataset(DefaultDataset(), d);
    return d;
  }();
  return dir;
}
bool dataset_written = false;

void BM_CalibrateDataset(benchmark::State& state) {
  const fs::path dir = DatasetDir();
  dataset_written = true;
  DatasetCalibrationOptions options;  // ml, the detector's covariances, default robot noise
  options.noise.robot_sigma_mm = 0.02;
  options.noise.robot_sigma_deg = 0.002;
  for (auto _ : state) {
    StatusOr<DatasetCalibration> c = CalibrateDataset(dir, options);
    if (!c.ok()) {
      state.SkipWithError(c.status().ToString().c_str());
      break;
    }
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_CalibrateDataset)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace tcpcal

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (tcpcal::dataset_written) std::filesystem::remove_all(tcpcal::DatasetDir());
  return 0;
}
