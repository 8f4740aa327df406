// Speed of the renderer on the paper's cell: a 1280x1024 stereo pair with one 6 mm disk at
// about 165 mm (f ~ 2370 px, so ~86 px across), blur 0.7 px, read noise 2 DN.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <random>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/sim/renderer.h"

namespace tcpcal {
namespace {

// Liu et al. 2015, section 3.1.
const Camera kLeft = StereoRigPreset("paper-2015").value().left;
const Camera kRight = StereoRigPreset("paper-2015").value().right;

TargetInCamera DiskFacing(const Eigen::Vector3d& center_in_camera, double tilt_rad) {
  TargetInCamera view;
  view.camera_from_tool = Rigid3::FromRotationVector(Eigen::Vector3d(M_PI, 0, 0), center_in_camera);
  view.camera_from_tool.rotation =
      view.camera_from_tool.rotation *
      Eigen::Quaterniond(Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitY()));
  return view;
}

RenderOptions PaperOptions(bool shot_noise) {
  RenderOptions options;
  options.blur_sigma_px = 0.7;
  options.read_noise_dn = 2.0;
  options.shot_noise = shot_noise;
  return options;
}

void BM_RenderStereoPair(benchmark::State& state) {
  const RenderOptions options = PaperOptions(state.range(0) != 0);
  std::mt19937_64 rng(1);
  const std::vector<TargetInCamera> left = {DiskFacing(Eigen::Vector3d(2.0, -1.0, 165.0), 0.2)};
  const std::vector<TargetInCamera> right = {DiskFacing(Eigen::Vector3d(-3.0, 1.5, 167.0), -0.3)};
  for (auto _ : state) {
    cv::Mat l = RenderMarkers(kLeft, left, options, rng);
    cv::Mat r = RenderMarkers(kRight, right, options, rng);
    benchmark::DoNotOptimize(l.data);
    benchmark::DoNotOptimize(r.data);
  }
}
BENCHMARK(BM_RenderStereoPair)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The parts: the target alone (no noise, no blur) and the noise alone (no target).
void BM_RenderDiskNoiseFree(benchmark::State& state) {
  const RenderOptions options;
  std::mt19937_64 rng(1);
  const std::vector<TargetInCamera> left = {DiskFacing(Eigen::Vector3d(2.0, -1.0, 165.0), 0.2)};
  for (auto _ : state) benchmark::DoNotOptimize(RenderMarkers(kLeft, left, options, rng).data);
}
BENCHMARK(BM_RenderDiskNoiseFree)->Unit(benchmark::kMillisecond);

void BM_RenderNoiseOnly(benchmark::State& state) {
  const RenderOptions options = PaperOptions(state.range(0) != 0);
  std::mt19937_64 rng(1);
  for (auto _ : state) benchmark::DoNotOptimize(RenderMarkers(kLeft, {}, options, rng).data);
}
BENCHMARK(BM_RenderNoiseOnly)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace tcpcal

BENCHMARK_MAIN();
