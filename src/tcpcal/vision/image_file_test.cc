#include "tcpcal/vision/image_file.h"

#include <gtest/gtest.h>
#include <spng.h>
#include <turbojpeg.h>

#include <cstdlib>
#include <fstream>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

namespace fs = std::filesystem;

// JPEG at quality 95 of a smooth image (a blurred disk on a gradient): libjpeg-turbo's error is
// quantisation noise of a few DN; a broken decode (wrong plane, stride or byte order) is off by
// tens of DN. Measured here with libjpeg-turbo 2.1.5: at most 4 DN (grey and 4:2:0 colour files
// of 128x96 px), 5 DN (64x48 px); the margin is for other IDCT rounding in other versions.
constexpr double kJpegToleranceDn = 8.0;

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "tcpcal-image-file-test-XXXXXX").string();
    TCPCAL_CHECK(mkdtemp(tmpl.data()) != nullptr);
    path_ = tmpl;
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void WriteBytes(const fs::path& path, std::span<const uint8_t> bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

cv::Mat RandomImage(int rows, int cols, int type, uint64_t seed) {
  cv::Mat image(rows, cols, type);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, 0, image.depth() == CV_16U ? 65536 : 256);
  return image;
}

// A smooth grey scene: a horizontal ramp with a bright blurred disk, like a target image.
cv::Mat SmoothScene(int rows, int cols) {
  cv::Mat image(rows, cols, CV_8UC1);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) image.at<uint8_t>(r, c) = static_cast<uint8_t>(40 + c / 4);
  }
  cv::circle(image, cv::Point(cols / 2, rows / 2), rows / 4, cv::Scalar(220), cv::FILLED,
             cv::LINE_AA);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.5);
  return image;
}

std::string ProblemOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const ImageFileError& e) {
    EXPECT_NE(std::string(e.what()).find(": " + e.problem()), std::string::npos);
    return e.what();
  }
  ADD_FAILURE() << "no ImageFileError thrown";
  return "";
}

// A JPEG by libturbojpeg's compressor: grey (TJPF_GRAY) or BGR (TJPF_BGR, 4:2:0).
std::vector<uint8_t> EncodeJpeg(const cv::Mat& image, int quality) {
  tjhandle tj = tjInitCompress();
  TCPCAL_CHECK(tj != nullptr);
  const bool grey = image.channels() == 1;
  unsigned char* jpeg = nullptr;
  unsigned long size = 0;
  const int rc = tjCompress2(tj, image.data, image.cols, static_cast<int>(image.step[0]),
                             image.rows, grey ? TJPF_GRAY : TJPF_BGR, &jpeg, &size,
                             grey ? TJSAMP_GRAY : TJSAMP_420, quality, 0);
  TCPCAL_CHECK_MSG(rc == 0, tjGetErrorStr2(tj));
  std::vector<uint8_t> bytes(jpeg, jpeg + size);
  tjFree(jpeg);
  tjDestroy(tj);
  return bytes;
}

// A PNG in any colour type and bit depth, straight from libspng, for the formats EncodePng does
// not write. `samples` are the rows as PNG stores them (big-endian 16-bit, packed sub-byte).
std::vector<uint8_t> RawPng(uint32_t width, uint32_t height, uint8_t bit_depth, uint8_t color_type,
                            const std::vector<uint8_t>& samples, const spng_plte* plte = nullptr,
                            bool interlaced = false) {
  spng_ctx* ctx = spng_ctx_new(SPNG_CTX_ENCODER);
  spng_ihdr ihdr{};
  ihdr.width = width;
  ihdr.height = height;
  ihdr.bit_depth = bit_depth;
  ihdr.color_type = color_type;
  ihdr.interlace_method = interlaced ? 1 : 0;
  TCPCAL_CHECK(spng_set_ihdr(ctx, &ihdr) == 0);
  if (plte != nullptr) TCPCAL_CHECK(spng_set_plte(ctx, const_cast<spng_plte*>(plte)) == 0);
  TCPCAL_CHECK(spng_set_option(ctx, SPNG_ENCODE_TO_BUFFER, 1) == 0);
  const int e =
      spng_encode_image(ctx, samples.data(), samples.size(), SPNG_FMT_RAW, SPNG_ENCODE_FINALIZE);
  TCPCAL_CHECK_MSG(e == 0, spng_strerror(e));
  size_t size = 0;
  int error = 0;
  uint8_t* png = static_cast<uint8_t*>(spng_get_png_buffer(ctx, &size, &error));
  TCPCAL_CHECK(png != nullptr);
  std::vector<uint8_t> bytes(png, png + size);
  std::free(png);
  spng_ctx_free(ctx);
  return bytes;
}

// The samples of a PNG exactly as stored (libspng's RAW output: big-endian 16-bit).
std::vector<uint8_t> StoredSamples(const std::vector<uint8_t>& png) {
  spng_ctx* ctx = spng_ctx_new(0);
  spng_set_png_buffer(ctx, png.data(), png.size());
  size_t size = 0;
  TCPCAL_CHECK(spng_decoded_image_size(ctx, SPNG_FMT_RAW, &size) == 0);
  std::vector<uint8_t> samples(size);
  TCPCAL_CHECK(spng_decode_image(ctx, samples.data(), size, SPNG_FMT_RAW, 0) == 0);
  spng_ctx_free(ctx);
  return samples;
}

uint32_t Crc32(const uint8_t* data, size_t n) {
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

TEST(ImageFileTest, EightBitGreyRoundTripIsExact) {
  const cv::Mat image = RandomImage(37, 53, CV_8UC1, 1);
  const cv::Mat decoded = DecodeImage(EncodePng(image), "random.png");
  ASSERT_EQ(decoded.type(), CV_8UC1);
  ASSERT_EQ(decoded.size(), image.size());
  EXPECT_EQ(cv::norm(decoded, image, cv::NORM_INF), 0.0);
}

TEST(ImageFileTest, SixteenBitRoundTripKeepsValuesAbove255AndIsBigEndianInTheFile) {
  cv::Mat image = RandomImage(29, 31, CV_16UC1, 2);
  image.at<uint16_t>(0, 0) = 0x0102;
  image.at<uint16_t>(0, 1) = 0xFFFE;
  const std::vector<uint8_t> png = EncodePng(image);
  const cv::Mat decoded = DecodeImage(png, "random16.png");
  ASSERT_EQ(decoded.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(decoded, image, cv::NORM_INF), 0.0);
  double max = 0.0;
  cv::minMaxLoc(decoded, nullptr, &max);
  EXPECT_GT(max, 255.0);
  // The file itself, undecoded: most significant byte first (PNG spec, sec. 7.1).
  const std::vector<uint8_t> stored = StoredSamples(png);
  ASSERT_GE(stored.size(), 4u);
  EXPECT_EQ(stored[0], 0x01);
  EXPECT_EQ(stored[1], 0x02);
  EXPECT_EQ(stored[2], 0xFF);
  EXPECT_EQ(stored[3], 0xFE);
  // Eight-bit reading keeps the high byte.
  const cv::Mat high = DecodeImage(png, "random16.png", ImageDepth::kEightBit);
  ASSERT_EQ(high.type(), CV_8UC1);
  EXPECT_EQ(high.at<uint8_t>(0, 0), 0x01);
  EXPECT_EQ(high.at<uint8_t>(0, 1), 0xFF);
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      ASSERT_EQ(high.at<uint8_t>(r, c), image.at<uint16_t>(r, c) >> 8) << r << "," << c;
    }
  }
}

TEST(ImageFileTest, ReadsAHandWritten16BitPng) {
  // 3x1 grey, 16 bits: 0x0102, 0xFFFE, 0x1234, written with Python's zlib and struct, not by
  // the code under test.
  const std::vector<uint8_t> png = {
      0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44,
      0x52, 0x00, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00, 0x01, 0x10, 0x00, 0x00, 0x00, 0x00, 0x6e,
      0x1b, 0x97, 0x2b, 0x00, 0x00, 0x00, 0x0f, 0x49, 0x44, 0x41, 0x54, 0x78, 0xda, 0x63, 0x60,
      0x64, 0xfa, 0xff, 0x4f, 0xc8, 0x04, 0x00, 0x07, 0x65, 0x02, 0x47, 0x29, 0xa8, 0x36, 0x26,
      0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
  const cv::Mat image = DecodeImage(png, "hand.png");
  ASSERT_EQ(image.type(), CV_16UC1);
  ASSERT_EQ(image.size(), cv::Size(3, 1));
  EXPECT_EQ(image.at<uint16_t>(0, 0), 258);
  EXPECT_EQ(image.at<uint16_t>(0, 1), 65534);
  EXPECT_EQ(image.at<uint16_t>(0, 2), 0x1234);
}

TEST(ImageFileTest, EncodingIsDeterministicAndKeepsARoiIntact) {
  const cv::Mat big = RandomImage(40, 60, CV_8UC1, 3);
  const cv::Mat roi = big(cv::Rect(5, 7, 21, 13));  // not continuous
  ASSERT_FALSE(roi.isContinuous());
  EXPECT_EQ(EncodePng(roi), EncodePng(roi.clone()));
  EXPECT_EQ(cv::norm(DecodeImage(EncodePng(roi), "roi.png"), roi, cv::NORM_INF), 0.0);
}

TEST(ImageFileTest, ColourPngReadsAsOpenCvsGrey) {
  const cv::Mat bgr = RandomImage(19, 23, CV_8UC3, 4);
  cv::Mat expected;
  cv::cvtColor(bgr, expected, cv::COLOR_BGR2GRAY);
  const cv::Mat grey = DecodeImage(EncodePng(bgr), "colour.png");
  ASSERT_EQ(grey.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(grey, expected, cv::NORM_INF), 0.0);

  // BGRA: the alpha is ignored, not composited.
  cv::Mat bgra;
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  bgra.forEach<cv::Vec4b>([](cv::Vec4b& p, const int*) { p[3] = 17; });
  EXPECT_EQ(cv::norm(DecodeImage(EncodePng(bgra), "alpha.png"), expected, cv::NORM_INF), 0.0);
}

TEST(ImageFileTest, PaletteGreyAlphaSubByteInterlacedAnd16BitColourPngs) {
  // Palette: indices 0, 1, 2 -> pure red, green, blue.
  spng_plte plte{};
  plte.n_entries = 3;
  plte.entries[0] = {255, 0, 0, 255};
  plte.entries[1] = {0, 255, 0, 255};
  plte.entries[2] = {0, 0, 255, 255};
  const cv::Mat palette =
      DecodeImage(RawPng(3, 1, 8, SPNG_COLOR_TYPE_INDEXED, {0, 1, 2}, &plte), "palette.png");
  ASSERT_EQ(palette.type(), CV_8UC1);
  EXPECT_EQ(palette.at<uint8_t>(0, 0), 76);   // round(0.299 * 255)
  EXPECT_EQ(palette.at<uint8_t>(0, 1), 150);  // round(0.587 * 255)
  EXPECT_EQ(palette.at<uint8_t>(0, 2), 29);   // round(0.114 * 255)

  const cv::Mat grey_alpha =
      DecodeImage(RawPng(2, 1, 8, SPNG_COLOR_TYPE_GRAYSCALE_ALPHA, {10, 0, 200, 255}), "ga.png");
  ASSERT_EQ(grey_alpha.type(), CV_8UC1);
  EXPECT_EQ(grey_alpha.at<uint8_t>(0, 0), 10);
  EXPECT_EQ(grey_alpha.at<uint8_t>(0, 1), 200);

  const cv::Mat grey_alpha16 = DecodeImage(
      RawPng(1, 1, 16, SPNG_COLOR_TYPE_GRAYSCALE_ALPHA, {0x03, 0xE8, 0x00, 0x00}), "ga16.png");
  ASSERT_EQ(grey_alpha16.type(), CV_16UC1);
  EXPECT_EQ(grey_alpha16.at<uint16_t>(0, 0), 1000);

  // 1-bit grey: 1 becomes 255, as libpng's expansion gives.
  const cv::Mat one_bit =
      DecodeImage(RawPng(4, 1, 1, SPNG_COLOR_TYPE_GRAYSCALE, {0b10100000}), "bits.png");
  ASSERT_EQ(one_bit.type(), CV_8UC1);
  EXPECT_EQ(one_bit.at<uint8_t>(0, 0), 255);
  EXPECT_EQ(one_bit.at<uint8_t>(0, 1), 0);
  EXPECT_EQ(one_bit.at<uint8_t>(0, 2), 255);
  EXPECT_EQ(one_bit.at<uint8_t>(0, 3), 0);

  // Interlaced (Adam7) 8-bit grey.
  const cv::Mat original = RandomImage(9, 11, CV_8UC1, 5);
  const std::vector<uint8_t> samples(original.datastart, original.dataend);
  const cv::Mat interlaced =
      DecodeImage(RawPng(11, 9, 8, SPNG_COLOR_TYPE_GRAYSCALE, samples, nullptr, true), "adam7.png");
  EXPECT_EQ(cv::norm(interlaced, original, cv::NORM_INF), 0.0);

  // 16-bit RGB: a 16-bit grey luma. 1000 * (4899 + 9617 + 1868) / 2^14 = 1000 exactly.
  const cv::Mat rgb16 =
      DecodeImage(RawPng(1, 1, 16, SPNG_COLOR_TYPE_TRUECOLOR, {0x03, 0xE8, 0x03, 0xE8, 0x03, 0xE8}),
                  "rgb16.png");
  ASSERT_EQ(rgb16.type(), CV_16UC1);
  EXPECT_EQ(rgb16.at<uint16_t>(0, 0), 1000);
}

TEST(ImageFileTest, JpegReadsWithinJpegTolerance) {
  const cv::Mat scene = SmoothScene(96, 128);
  const cv::Mat grey = DecodeImage(EncodeJpeg(scene, 95), "scene.jpg");
  ASSERT_EQ(grey.type(), CV_8UC1);
  ASSERT_EQ(grey.size(), scene.size());
  EXPECT_LE(cv::norm(grey, scene, cv::NORM_INF), kJpegToleranceDn);

  // A colour JPEG (4:2:0) reads as its luma.
  cv::Mat bgr;
  cv::cvtColor(scene, bgr, cv::COLOR_GRAY2BGR);
  bgr.forEach<cv::Vec3b>([](cv::Vec3b& p, const int*) { p[0] = static_cast<uint8_t>(p[0] / 2); });
  cv::Mat expected;
  cv::cvtColor(bgr, expected, cv::COLOR_BGR2GRAY);
  const cv::Mat luma = DecodeImage(EncodeJpeg(bgr, 95), "colour.jpg");
  ASSERT_EQ(luma.type(), CV_8UC1);
  EXPECT_LE(cv::norm(luma, expected, cv::NORM_INF), kJpegToleranceDn);
}

TEST(ImageFileTest, FormatIsChosenByMagicBytesNotByExtension) {
  TempDir tmp;
  const cv::Mat scene = SmoothScene(48, 64);
  WritePng(tmp.path() / "really_a_png.jpg", scene);
  WriteBytes(tmp.path() / "really_a_jpeg.png", EncodeJpeg(scene, 95));
  WritePng(tmp.path() / "no_extension", scene);
  EXPECT_EQ(cv::norm(ReadImage(tmp.path() / "really_a_png.jpg"), scene, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(ReadImage(tmp.path() / "no_extension"), scene, cv::NORM_INF), 0.0);
  EXPECT_LE(cv::norm(ReadImage(tmp.path() / "really_a_jpeg.png"), scene, cv::NORM_INF),
            kJpegToleranceDn);
}

TEST(ImageFileTest, TruncatedFilesAreRefusedByName) {
  TempDir tmp;
  const cv::Mat image = RandomImage(64, 64, CV_8UC1, 6);
  std::vector<uint8_t> png = EncodePng(image);
  png.resize(png.size() / 2);
  WriteBytes(tmp.path() / "cut.png", png);
  const std::string png_message = ProblemOf([&] { ReadImage(tmp.path() / "cut.png"); });
  EXPECT_NE(png_message.find("cut.png: truncated or corrupt PNG"), std::string::npos)
      << png_message;

  // Only the signature and part of the header.
  const std::vector<uint8_t> header_only(png.begin(), png.begin() + 12);
  EXPECT_NE(ProblemOf([&] { DecodeImage(header_only, "stub.png"); }).find("stub.png: corrupt PNG"),
            std::string::npos);

  std::vector<uint8_t> jpeg = EncodeJpeg(SmoothScene(64, 64), 90);
  jpeg.resize(jpeg.size() * 2 / 3);
  WriteBytes(tmp.path() / "cut.jpg", jpeg);
  const std::string jpeg_message = ProblemOf([&] { ReadImage(tmp.path() / "cut.jpg"); });
  EXPECT_NE(jpeg_message.find("cut.jpg: truncated or corrupt JPEG"), std::string::npos)
      << jpeg_message;
}

TEST(ImageFileTest, MissingEmptyAndNonImageFilesAreRefusedByName) {
  TempDir tmp;
  EXPECT_EQ(ProblemOf([&] { ReadImage(tmp.path() / "absent.png"); }),
            (tmp.path() / "absent.png").string() + ": missing");
  EXPECT_EQ(ProblemOf([&] { ReadImage(tmp.path()); }),
            tmp.path().string() + ": not a regular file");
  WriteBytes(tmp.path() / "empty.png", {});
  EXPECT_EQ(ProblemOf([&] { ReadImage(tmp.path() / "empty.png"); }),
            (tmp.path() / "empty.png").string() + ": empty file, not a PNG or JPEG image");
  WriteFileAtomically(tmp.path() / "text.png", "not a PNG");
  EXPECT_EQ(ProblemOf([&] { ReadImage(tmp.path() / "text.png"); }),
            (tmp.path() / "text.png").string() + ": not a PNG or JPEG image");
  // An ImageFileError is an InputError (the CLI's exit status 2).
  EXPECT_THROW(ReadImage(tmp.path() / "text.png"), InputError);
}

TEST(ImageFileTest, AHeaderAnnouncingAHugeImageIsRefusedBeforeAllocating) {
  std::vector<uint8_t> png = EncodePng(cv::Mat(1, 1, CV_8UC1, cv::Scalar(0)));
  // IHDR's data (width, height) is at bytes 16-23, its CRC over type + data at 29-32.
  const uint32_t side = 1u << 20;
  for (int k = 0; k < 2; ++k) {
    for (int b = 0; b < 4; ++b) png[16 + 4 * k + b] = static_cast<uint8_t>(side >> (24 - 8 * b));
  }
  const uint32_t crc = Crc32(png.data() + 12, 17);
  for (int b = 0; b < 4; ++b) png[29 + b] = static_cast<uint8_t>(crc >> (24 - 8 * b));
  const std::string message = ProblemOf([&] { DecodeImage(png, "huge.png"); });
  EXPECT_NE(message.find("huge.png: image of 1048576x1048576 px is larger than"), std::string::npos)
      << message;
}

TEST(ImageFileTest, WritePngReplacesAtomicallyAndNamesAnUnwritablePath) {
  TempDir tmp;
  const fs::path path = tmp.path() / "image.png";
  WritePng(path, RandomImage(8, 8, CV_8UC1, 7));
  const cv::Mat second = RandomImage(8, 8, CV_8UC1, 8);
  WritePng(path, second);
  EXPECT_EQ(cv::norm(ReadImage(path), second, cv::NORM_INF), 0.0);
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(tmp.path())) ++files;
  EXPECT_EQ(files, 1);  // no temporary file left beside it
  const fs::path unwritable = tmp.path() / "no" / "such" / "folder.png";
  try {
    WritePng(unwritable, second);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(unwritable.string()), std::string::npos) << e.what();
  }
}

TEST(ImageFileTest, DecodesOnManyThreadsAtOnce) {
  constexpr int kThreads = 8;
  std::vector<cv::Mat> images;
  std::vector<std::vector<uint8_t>> files;
  for (int t = 0; t < kThreads; ++t) {
    images.push_back(RandomImage(120, 160, t % 2 ? CV_16UC1 : CV_8UC1, 100 + t));
    files.push_back(t % 3 == 2 ? EncodeJpeg(SmoothScene(120, 160), 95) : EncodePng(images.back()));
    if (t % 3 == 2) images.back() = SmoothScene(120, 160);
  }
  std::vector<double> errors(kThreads, -1.0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      double worst = 0.0;
      for (int repeat = 0; repeat < 20; ++repeat) {
        worst = std::max(worst, cv::norm(DecodeImage(files[t], "t.png"), images[t], cv::NORM_INF));
      }
      errors[t] = worst;
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_LE(errors[t], t % 3 == 2 ? kJpegToleranceDn : 0.0) << t;
  }
}

}  // namespace
}  // namespace tcpcal
