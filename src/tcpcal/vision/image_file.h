// Image files: PNG and JPEG read into grey images, PNG written. PNG goes through libspng, JPEG
// through libturbojpeg (OpenCV's imgcodecs is not used: it pulls in some 140 shared libraries,
// GDAL and HDF5 among them, for two formats).
//
// Reading. The format is chosen by the file's first bytes (PNG's 8-byte signature, JPEG's
// FF D8 FF), never by its extension. Every image comes back as one grey channel, which is what
// the detectors take:
//  - grey PNG of 1, 2, 4 or 8 bits: CV_8UC1 (1-4-bit samples scaled to 0-255, as libpng's
//    expansion does); 16 bits: CV_16UC1, or its high byte with ImageDepth::kEightBit;
//  - grey + alpha PNG: the grey channel; the alpha is ignored, not composited;
//  - RGB, RGBA and palette PNG: Y = 0.299 R + 0.587 G + 0.114 B rounded (the weights and the
//    15-bit fixed-point rounding of OpenCV's 8-bit COLOR_RGB2GRAY, so an 8-bit colour file reads
//    as it did through cv::imread and cv::cvtColor); alpha and tRNS ignored; 16-bit colour
//    gives a 16-bit grey image (or its high byte);
//  - JPEG (baseline or progressive, 8-bit samples): its luma, CV_8UC1 (libjpeg's grey output, as
//    cv::IMREAD_GRAYSCALE gave). A JPEG that libjpeg decodes only with a warning (truncated
//    data, corrupt entropy segments) is refused: a calibration must not measure a grey patch
//    libjpeg filled in.
// Gamma (gAMA, sRGB, iCCP) is not applied: the values are the sensor's, as stored.
// Whatever goes wrong is an ImageFileError (an InputError): "NAME: PROBLEM". An empty cv::Mat is
// never returned.
//
// Threads: every call has its own libspng and libturbojpeg contexts and shares no state, so
// files may be read, decoded and encoded on many threads at once.
#pragma once

#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

#include "tcpcal/util/input_error.h"

namespace tcpcal {

// The sample depth ReadImage returns.
enum class ImageDepth {
  kAsStored,  // CV_8UC1 for files of up to 8 bits per sample, CV_16UC1 for 16-bit PNG
  kEightBit,  // always CV_8UC1: 16-bit samples keep their high byte (what cv::IMREAD_GRAYSCALE
              // did, through libpng's strip-16)
};

// Why an image file could not be read. what() is "NAME: PROBLEM"; problem() is PROBLEM alone,
// for callers that put it in a sentence of their own ("left/o03.png: unreadable (PROBLEM)").
class ImageFileError : public InputError {
 public:
  ImageFileError(const std::string& name, const std::string& problem)
      : InputError(name + ": " + problem), problem_(problem) {}
  const std::string& problem() const { return problem_; }

 private:
  std::string problem_;
};

// Reads a PNG or JPEG file as a grey image (see the file comment). Throws ImageFileError naming
// `path` when the file is missing, not a regular file, cannot be read, is empty, is neither PNG
// nor JPEG, is truncated or corrupt, or has more than kMaxImagePixels pixels.
cv::Mat ReadImage(const std::filesystem::path& path, ImageDepth depth = ImageDepth::kAsStored);

// A grey image as the detector takes it (CV_8UC1): an 8-bit image itself (no copy), a 16-bit
// one's high byte (what ImageDepth::kEightBit reads from a 16-bit PNG). Rows may be strided.
// CHECKs CV_8UC1 or CV_16UC1.
cv::Mat EightBitImage(const cv::Mat& image);

// The same for the bytes of a file already in memory; name_for_messages starts every message.
cv::Mat DecodeImage(std::span<const uint8_t> bytes, const std::string& name_for_messages,
                    ImageDepth depth = ImageDepth::kAsStored);

// Larger images are refused before anything is allocated (a corrupt or hostile header can
// announce 2^31 x 2^31 pixels): 2^28 = 268 million pixels, above any machine-vision sensor.
inline constexpr int64_t kMaxImagePixels = int64_t{1} << 28;

// The PNG file of an image: CV_8UC1 and CV_16UC1 as grey (8- and 16-bit; PNG stores 16-bit
// samples big-endian, which this takes care of), CV_8UC3 as BGR and CV_8UC4 as BGRA (OpenCV's
// channel order, written as PNG's RGB and RGBA). Not interlaced, no ancillary chunks, so the same
// image always gives the same bytes. Compression is tuned for speed, as cv::imwrite's default
// was (zlib level 1, the Sub filter, run-length strategy): the simulator writes 24 images of
// 1280x1024 px per dataset and every calibration reads them back. Here the Up filter with the
// run-length strategy: on the simulator's images it encodes about as fast as cv::imwrite's
// setting, into files of the same size, which decode faster (undoing Up adds the row above,
// which vectorises; Sub, Average and Paeth wait for the pixel to the left); libspng's default
// (zlib level 6, adaptive filters) takes over ten times as long for files 3 % smaller
// (BENCHMARKS.md, "PNG files"). CHECKs that the image is non-empty and of one of those types.
std::vector<uint8_t> EncodePng(const cv::Mat& image);

// Writes EncodePng(image) to `path` atomically (util/atomic_file.h): a reader never sees a
// half-written image. Throws InputError naming the path when it cannot be written.
void WritePng(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace tcpcal
