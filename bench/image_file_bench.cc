// PNG files of the simulator's images (vision/image_file.h): EncodePng and DecodeImage, against
// other libspng settings on the same image: cv::imwrite's default (zlib level 1, the Sub filter,
// run-length strategy; the image files were written through OpenCV before), libspng's own
// defaults (zlib level 6, adaptive filters, Z_FILTERED) and adaptive filters with run-length.
// The image is the paper's cell: 1280x1024, one 6 mm disk at ~165 mm, blur 0.7 px, read noise
// 2 DN, as `tcpcal simulate` writes them. Counter `bytes`: the file's size.
#include <benchmark/benchmark.h>
#include <spng.h>
#include <zlib.h>

#include <Eigen/Geometry>
#include <cstdlib>
#include <random>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/sim/renderer.h"
#include "tcpcal/util/check.h"
#include "tcpcal/vision/image_file.h"

namespace tcpcal {
namespace {

cv::Mat SimulatorImage() {
  const Camera left = StereoRigPreset("paper-2015").value().left;
  TargetInCamera view;
  view.camera_from_tool =
      Rigid3::FromRotationVector(Eigen::Vector3d(M_PI, 0, 0), Eigen::Vector3d(2.0, -1.0, 165.0));
  view.camera_from_tool.rotation =
      view.camera_from_tool.rotation *
      Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()));
  RenderOptions options;
  options.blur_sigma_px = 0.7;
  options.read_noise_dn = 2.0;
  std::mt19937_64 rng(1);
  return RenderMarkers(left, {view}, options, rng);
}

const cv::Mat& Image() {
  static const cv::Mat image = SimulatorImage();
  return image;
}

struct Setting {
  int level, filter, strategy;  // -1: libspng's default
};
// Indexed by the benchmarks' argument.
const Setting kSettings[] = {
    {1, SPNG_FILTER_CHOICE_SUB, Z_RLE},  // 0: cv::imwrite's default
    {-1, -1, -1},                        // 1: libspng's defaults
    {1, SPNG_FILTER_CHOICE_ALL, Z_RLE},  // 2: adaptive filters, run-length
};

// An 8-bit grey PNG with one setting, through libspng directly.
std::vector<uint8_t> EncodeWith(const cv::Mat& image, const Setting& s) {
  spng_ctx* ctx = spng_ctx_new(SPNG_CTX_ENCODER);
  spng_ihdr ihdr{};
  ihdr.width = static_cast<uint32_t>(image.cols);
  ihdr.height = static_cast<uint32_t>(image.rows);
  ihdr.bit_depth = 8;
  ihdr.color_type = SPNG_COLOR_TYPE_GRAYSCALE;
  TCPCAL_CHECK(spng_set_ihdr(ctx, &ihdr) == 0);
  TCPCAL_CHECK(spng_set_option(ctx, SPNG_ENCODE_TO_BUFFER, 1) == 0);
  if (s.level >= 0) TCPCAL_CHECK(spng_set_option(ctx, SPNG_IMG_COMPRESSION_LEVEL, s.level) == 0);
  if (s.filter >= 0) TCPCAL_CHECK(spng_set_option(ctx, SPNG_FILTER_CHOICE, s.filter) == 0);
  if (s.strategy >= 0) {
    TCPCAL_CHECK(spng_set_option(ctx, SPNG_IMG_COMPRESSION_STRATEGY, s.strategy) == 0);
  }
  TCPCAL_CHECK(
      spng_encode_image(ctx, image.data, image.total(), SPNG_FMT_PNG, SPNG_ENCODE_FINALIZE) == 0);
  size_t size = 0;
  int error = 0;
  uint8_t* png = static_cast<uint8_t*>(spng_get_png_buffer(ctx, &size, &error));
  TCPCAL_CHECK(png != nullptr);
  std::vector<uint8_t> bytes(png, png + size);
  std::free(png);
  spng_ctx_free(ctx);
  return bytes;
}

void BM_EncodePng(benchmark::State& state) {
  size_t bytes = 0;
  for (auto _ : state) bytes = EncodePng(Image()).size();
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_EncodePng)->Unit(benchmark::kMillisecond);

void BM_EncodeOtherSetting(benchmark::State& state) {
  const Setting& setting = kSettings[state.range(0)];
  size_t bytes = 0;
  for (auto _ : state) bytes = EncodeWith(Image(), setting).size();
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_EncodeOtherSetting)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_DecodeImage(benchmark::State& state) {
  const std::vector<uint8_t> png = EncodePng(Image());
  for (auto _ : state) benchmark::DoNotOptimize(DecodeImage(png, "image.png").data);
}
BENCHMARK(BM_DecodeImage)->Unit(benchmark::kMillisecond);

void BM_DecodeOtherSetting(benchmark::State& state) {
  const std::vector<uint8_t> png = EncodeWith(Image(), kSettings[state.range(0)]);
  for (auto _ : state) benchmark::DoNotOptimize(DecodeImage(png, "image.png").data);
}
BENCHMARK(BM_DecodeOtherSetting)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace tcpcal

BENCHMARK_MAIN();
