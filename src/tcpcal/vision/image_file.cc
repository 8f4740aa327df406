#include "tcpcal/vision/image_file.h"

#include <spng.h>
#include <turbojpeg.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <string_view>
#include <system_error>

#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

namespace fs = std::filesystem;

constexpr uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
constexpr uint8_t kJpegSignature[3] = {0xFF, 0xD8, 0xFF};

// EncodePng's settings (image_file.h says why): every row filtered by Up, deflate's run-length
// strategy (which looks for matches at distance 1 only, so the level hardly matters).
constexpr int kPngCompressionLevel = 1;
constexpr int kPngFilter = SPNG_FILTER_CHOICE_UP;
constexpr int kPngStrategy = Z_RLE;

bool StartsWith(std::span<const uint8_t> bytes, std::span<const uint8_t> signature) {
  return bytes.size() >= signature.size() &&
         std::equal(signature.begin(), signature.end(), bytes.begin());
}

void CheckPixelCount(int64_t width, int64_t height, const std::string& name) {
  if (width * height > kMaxImagePixels) {
    throw ImageFileError(name, "image of " + std::to_string(width) + "x" + std::to_string(height) +
                                   " px is larger than the " + std::to_string(kMaxImagePixels) +
                                   " pixels accepted");
  }
}

// Y = 0.299 R + 0.587 G + 0.114 B in OpenCV's fixed point (cv::cvtColor's 8-bit RGB2GRAY:
// weights scaled by 2^15 and rounded, summing to 2^15). 65535 * 2^15 + 2^14 < 2^32, so 16-bit
// samples need no wider type.
template <typename T>
T Luma(uint32_t r, uint32_t g, uint32_t b) {
  return static_cast<T>((r * 9798u + g * 19235u + b * 3735u + (1u << 14)) >> 15);
}

// Keeps channel 0 of every `channels`-sample pixel.
template <typename T>
void FirstChannel(const std::vector<uint8_t>& decoded, int channels, cv::Mat* grey) {
  const T* in = reinterpret_cast<const T*>(decoded.data());
  T* out = grey->ptr<T>();
  for (size_t i = 0, n = grey->total(); i < n; ++i) out[i] = in[i * channels];
}

template <typename T>
void LumaOf(const std::vector<uint8_t>& decoded, int channels, cv::Mat* grey) {
  const T* in = reinterpret_cast<const T*>(decoded.data());
  T* out = grey->ptr<T>();
  for (size_t i = 0, n = grey->total(); i < n; ++i) {
    const T* p = in + i * channels;
    out[i] = Luma<T>(p[0], p[1], p[2]);
  }
}

struct SpngCtxFree {
  void operator()(spng_ctx* ctx) const { spng_ctx_free(ctx); }
};
using SpngCtx = std::unique_ptr<spng_ctx, SpngCtxFree>;

std::string SpngProblem(const char* what, int error) {
  return std::string(what) + " (libspng: " + spng_strerror(error) + ")";
}

cv::Mat DecodePng(std::span<const uint8_t> bytes, const std::string& name) {
  SpngCtx ctx(spng_ctx_new(0));
  TCPCAL_CHECK_MSG(ctx != nullptr, "spng_ctx_new failed (out of memory)");
  spng_set_png_buffer(ctx.get(), bytes.data(), bytes.size());
  spng_ihdr ihdr{};
  if (const int e = spng_get_ihdr(ctx.get(), &ihdr)) {
    throw ImageFileError(name, SpngProblem("corrupt PNG header", e));
  }
  CheckPixelCount(ihdr.width, ihdr.height, name);

  // The decoded format: as stored when it is already one grey channel of 8 or 16 bits, else
  // the smallest conversion libspng offers for the colour type, reduced to grey below.
  const bool sixteen = ihdr.bit_depth == 16;
  int fmt = 0;
  int channels = 1;
  bool luma = false;
  switch (ihdr.color_type) {
    case SPNG_COLOR_TYPE_GRAYSCALE:
      fmt = ihdr.bit_depth >= 8 ? SPNG_FMT_PNG : SPNG_FMT_G8;
      break;
    case SPNG_COLOR_TYPE_GRAYSCALE_ALPHA:
      // libspng's GA8 and GA16 outputs are for grey PNGs without alpha; as stored is the same.
      fmt = SPNG_FMT_PNG;
      channels = 2;
      break;
    case SPNG_COLOR_TYPE_TRUECOLOR:
    case SPNG_COLOR_TYPE_TRUECOLOR_ALPHA:
    case SPNG_COLOR_TYPE_INDEXED:
      fmt = sixteen ? SPNG_FMT_RGBA16 : SPNG_FMT_RGB8;
      channels = sixteen ? 4 : 3;
      luma = true;
      break;
    default:
      throw ImageFileError(name, "PNG of unknown colour type " + std::to_string(ihdr.color_type));
  }
  size_t size = 0;
  if (const int e = spng_decoded_image_size(ctx.get(), fmt, &size)) {
    throw ImageFileError(name, SpngProblem("unsupported PNG", e));
  }
  cv::Mat image(static_cast<int>(ihdr.height), static_cast<int>(ihdr.width),
                sixteen ? CV_16UC1 : CV_8UC1);
  int error = 0;
  if (channels == 1) {
    TCPCAL_CHECK(size == image.total() * image.elemSize());
    error = spng_decode_image(ctx.get(), image.data, size, fmt, 0);
  } else {
    std::vector<uint8_t> decoded(size);
    error = spng_decode_image(ctx.get(), decoded.data(), size, fmt, 0);
    if (error == 0) {
      if (luma && sixteen) LumaOf<uint16_t>(decoded, channels, &image);
      if (luma && !sixteen) LumaOf<uint8_t>(decoded, channels, &image);
      if (!luma && sixteen) FirstChannel<uint16_t>(decoded, channels, &image);
      if (!luma && !sixteen) FirstChannel<uint8_t>(decoded, channels, &image);
    }
  }
  if (error != 0) throw ImageFileError(name, SpngProblem("truncated or corrupt PNG", error));
  return image;
}

struct TjDestroy {
  void operator()(void* handle) const { tjDestroy(handle); }
};

cv::Mat DecodeJpeg(std::span<const uint8_t> bytes, const std::string& name) {
  std::unique_ptr<void, TjDestroy> tj(tjInitDecompress());
  TCPCAL_CHECK_MSG(tj != nullptr, "tjInitDecompress failed: " << tjGetErrorStr2(nullptr));
  const auto problem = [&](const char* what) {
    return std::string(what) + " (libjpeg: " + tjGetErrorStr2(tj.get()) + ")";
  };
  int width = 0, height = 0, subsampling = 0, colorspace = 0;
  if (tjDecompressHeader3(tj.get(), bytes.data(), bytes.size(), &width, &height, &subsampling,
                          &colorspace) != 0) {
    throw ImageFileError(name, problem("unsupported or corrupt JPEG header"));
  }
  CheckPixelCount(width, height, name);
  cv::Mat image(height, width, CV_8UC1);
  // LIMITSCANS: a progressive JPEG of thousands of scans (a known decompression bomb) fails
  // instead of taking minutes. A warning makes tjDecompress2 return -1 too, after filling the
  // rest of the image: that is refused (image_file.h).
  if (tjDecompress2(tj.get(), bytes.data(), bytes.size(), image.data, width,
                    static_cast<int>(image.step[0]), height, TJPF_GRAY, TJFLAG_LIMITSCANS) != 0) {
    throw ImageFileError(
        name, problem(tjGetErrorCode(tj.get()) == TJERR_WARNING ? "truncated or corrupt JPEG"
                                                                : "unsupported or corrupt JPEG"));
  }
  return image;
}

std::vector<uint8_t> ReadBytes(const fs::path& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) throw ImageFileError(path.string(), "missing");
  if (!fs::is_regular_file(status)) throw ImageFileError(path.string(), "not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ImageFileError(path.string(), std::string("cannot open: ") + std::strerror(errno));
  std::vector<uint8_t> bytes;
  const uintmax_t size = fs::file_size(path, ec);
  if (!ec) bytes.reserve(size);
  char buffer[1 << 16];
  while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) {
    bytes.insert(bytes.end(), buffer, buffer + in.gcount());
  }
  if (in.bad())
    throw ImageFileError(path.string(), std::string("read failed: ") + std::strerror(errno));
  return bytes;
}

}  // namespace

cv::Mat DecodeImage(std::span<const uint8_t> bytes, const std::string& name_for_messages,
                    ImageDepth depth) {
  if (bytes.empty()) throw ImageFileError(name_for_messages, "empty file, not a PNG or JPEG image");
  cv::Mat image;
  if (StartsWith(bytes, kPngSignature)) {
    image = DecodePng(bytes, name_for_messages);
  } else if (StartsWith(bytes, kJpegSignature)) {
    image = DecodeJpeg(bytes, name_for_messages);
  } else {
    throw ImageFileError(name_for_messages, "not a PNG or JPEG image");
  }
  TCPCAL_CHECK(!image.empty());
  if (depth == ImageDepth::kEightBit && image.depth() == CV_16U) return EightBitImage(image);
  return image;
}

cv::Mat ReadImage(const fs::path& path, ImageDepth depth) {
  const std::vector<uint8_t> bytes = ReadBytes(path);
  return DecodeImage(bytes, path.string(), depth);
}

std::vector<uint8_t> EncodePng(const cv::Mat& image) {
  TCPCAL_CHECK_MSG(!image.empty(), "EncodePng needs a non-empty image");
  uint8_t color_type = 0;
  uint8_t bit_depth = 8;
  cv::Mat rows;  // continuous, in PNG's sample order (RGB), host-endian
  switch (image.type()) {
    case CV_8UC1:
      color_type = SPNG_COLOR_TYPE_GRAYSCALE;
      rows = image;
      break;
    case CV_16UC1:
      color_type = SPNG_COLOR_TYPE_GRAYSCALE;
      bit_depth = 16;
      rows = image;
      break;
    case CV_8UC3:
      color_type = SPNG_COLOR_TYPE_TRUECOLOR;
      cv::cvtColor(image, rows, cv::COLOR_BGR2RGB);
      break;
    case CV_8UC4:
      color_type = SPNG_COLOR_TYPE_TRUECOLOR_ALPHA;
      cv::cvtColor(image, rows, cv::COLOR_BGRA2RGBA);
      break;
    default:
      TCPCAL_CHECK_MSG(false, "EncodePng takes CV_8UC1, CV_16UC1, CV_8UC3 or CV_8UC4, got type "
                                  << image.type());
  }
  if (!rows.isContinuous()) rows = rows.clone();

  SpngCtx ctx(spng_ctx_new(SPNG_CTX_ENCODER));
  TCPCAL_CHECK_MSG(ctx != nullptr, "spng_ctx_new failed (out of memory)");
  spng_ihdr ihdr{};
  ihdr.width = static_cast<uint32_t>(image.cols);
  ihdr.height = static_cast<uint32_t>(image.rows);
  ihdr.bit_depth = bit_depth;
  ihdr.color_type = color_type;
  // Any failure below is a bug (the header is valid by construction) or memory exhaustion.
  int e = spng_set_ihdr(ctx.get(), &ihdr);
  if (e == 0) e = spng_set_option(ctx.get(), SPNG_ENCODE_TO_BUFFER, 1);
  if (e == 0) e = spng_set_option(ctx.get(), SPNG_IMG_COMPRESSION_LEVEL, kPngCompressionLevel);
  if (e == 0) e = spng_set_option(ctx.get(), SPNG_FILTER_CHOICE, kPngFilter);
  if (e == 0) e = spng_set_option(ctx.get(), SPNG_IMG_COMPRESSION_STRATEGY, kPngStrategy);
  // SPNG_FMT_PNG: samples in host byte order; libspng writes 16-bit ones big-endian.
  if (e == 0) {
    e = spng_encode_image(ctx.get(), rows.data, rows.total() * rows.elemSize(), SPNG_FMT_PNG,
                          SPNG_ENCODE_FINALIZE);
  }
  TCPCAL_CHECK_MSG(e == 0, "PNG encoding failed: " << spng_strerror(e));
  size_t size = 0;
  void* png = spng_get_png_buffer(ctx.get(), &size, &e);
  TCPCAL_CHECK_MSG(png != nullptr && e == 0, "PNG encoding failed: " << spng_strerror(e));
  const uint8_t* begin = static_cast<const uint8_t*>(png);
  std::vector<uint8_t> bytes(begin, begin + size);
  std::free(png);  // allocated by libspng with malloc (its default allocator)
  return bytes;
}

void WritePng(const fs::path& path, const cv::Mat& image) {
  const std::vector<uint8_t> png = EncodePng(image);
  WriteFileAtomically(path,
                      std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

cv::Mat EightBitImage(const cv::Mat& image) {
  TCPCAL_CHECK(image.type() == CV_8UC1 || image.type() == CV_16UC1);
  if (image.type() == CV_8UC1) return image;
  cv::Mat image8(image.size(), CV_8UC1);
  for (int r = 0; r < image.rows; ++r) {
    const uint16_t* in = image.ptr<uint16_t>(r);
    uint8_t* out = image8.ptr<uint8_t>(r);
    for (int c = 0; c < image.cols; ++c) out[c] = static_cast<uint8_t>(in[c] >> 8);
  }
  return image8;
}

}  // namespace tcpcal
