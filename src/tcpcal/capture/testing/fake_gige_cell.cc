#include "tcpcal/capture/testing/fake_gige_cell.h"

#include <arv.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

namespace tcpcal::testing {
namespace {

// Aravis calls this from the fake camera's thread for every frame it sends.
void Fill(ArvBuffer* buffer, void* data, guint32 /*exposure_us*/, guint32 /*gain*/,
          ArvPixelFormat /*format*/) {
  auto* shared = static_cast<FakeGigeCamera::Shared*>(data);
  size_t size = 0;
  // The payload's size is set after the fill; the image part's pointer and size are valid.
  auto* pixels =
      static_cast<unsigned char*>(const_cast<void*>(arv_buffer_get_image_data(buffer, &size)));
  const int width = arv_buffer_get_image_width(buffer);
  const int height = arv_buffer_get_image_height(buffer);
  if (pixels == nullptr || width <= 0 || height <= 0) return;
  std::lock_guard<std::mutex> lock(shared->mutex);
  if (shared->image.cols == width && shared->image.rows == height &&
      shared->image.type() == CV_8UC1 && shared->image.isContinuous()) {
    std::memcpy(pixels, shared->image.data, static_cast<size_t>(width) * height);
  } else {
    std::memset(pixels, 0, static_cast<size_t>(width) * height);
  }
}

}  // namespace

LoopbackAddressClaim::LoopbackAddressClaim(const std::string& address) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("tcpcal-fake-gige-" + address + ".lock");
  fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ >= 0 && flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    close(fd_);
    fd_ = -1;
  }
}

LoopbackAddressClaim::~LoopbackAddressClaim() {
  if (fd_ >= 0) close(fd_);
}

FakeGigeCamera::FakeGigeCamera(const std::string& address, const std::string& serial, int width,
                               int height)
    : shared_(std::make_shared<Shared>()) {
  ArvGvFakeCamera* camera = arv_gv_fake_camera_new(address.c_str(), serial.c_str());
  camera_ = camera;
  ArvFakeCamera* fake = arv_gv_fake_camera_get_fake_camera(camera);
  arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_WIDTH, static_cast<guint32>(width));
  arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_HEIGHT,
                                 static_cast<guint32>(height));
  arv_fake_camera_set_fill_pattern(fake, Fill, shared_.get());
}

FakeGigeCamera::~FakeGigeCamera() { Stop(); }

bool FakeGigeCamera::running() const {
  return camera_ != nullptr &&
         arv_gv_fake_camera_is_running(static_cast<ArvGvFakeCamera*>(camera_));
}

void FakeGigeCamera::SetImage(const cv::Mat& image) {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  shared_->image = image.clone();
}

void FakeGigeCamera::SetLostPacketRatio(double ratio) {
  if (camera_ != nullptr) g_object_set(G_OBJECT(camera_), "gvsp-lost-ratio", ratio, nullptr);
}

void FakeGigeCamera::Stop() {
  if (camera_ == nullptr) return;
  g_object_unref(camera_);
  camera_ = nullptr;
}

std::unique_ptr<FakeGigePair> StartFakeGigePair(int left_width, int left_height, int right_width,
                                                int right_height) {
  for (int host = 2; host + 1 <= 17; host += 2) {
    auto pair = std::make_unique<FakeGigePair>();
    pair->left_address = "127.0.0." + std::to_string(host);
    pair->right_address = "127.0.0." + std::to_string(host + 1);
    pair->claims[0] = std::make_unique<LoopbackAddressClaim>(pair->left_address);
    pair->claims[1] = std::make_unique<LoopbackAddressClaim>(pair->right_address);
    if (!pair->claims[0]->held() || !pair->claims[1]->held()) continue;
    const std::string serial = std::to_string(getpid()) + "-" + std::to_string(host);
    pair->left_serial = "L" + serial;
    pair->right_serial = "R" + serial;
    pair->left = std::make_unique<FakeGigeCamera>(pair->left_address, pair->left_serial, left_width,
                                                  left_height);
    pair->right = std::make_unique<FakeGigeCamera>(pair->right_address, pair->right_serial,
                                                   right_width, right_height);
    if (pair->left->running() && pair->right->running()) return pair;
  }
  return nullptr;
}

}  // namespace tcpcal::testing
