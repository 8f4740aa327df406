#include "tcpcal/capture/gige_camera.h"

#include <arpa/inet.h>
#include <arv.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

// The message of a GError, which is then freed.
std::string TakeError(GError** error) {
  std::string message = *error != nullptr ? (*error)->message : "unknown error";
  g_clear_error(error);
  return message;
}

bool IsIpv4Address(const std::string& id) {
  in_addr address{};
  return inet_pton(AF_INET, id.c_str(), &address) == 1;
}

const char* BufferStatusName(ArvBufferStatus status) {
  switch (status) {
    case ARV_BUFFER_STATUS_SUCCESS:
      return "complete";
    case ARV_BUFFER_STATUS_CLEARED:
      return "cleared";
    case ARV_BUFFER_STATUS_TIMEOUT:
      return "frame-retention timeout: packets lost";
    case ARV_BUFFER_STATUS_MISSING_PACKETS:
      return "missing packets";
    case ARV_BUFFER_STATUS_WRONG_PACKET_ID:
      return "wrong packet id";
    case ARV_BUFFER_STATUS_SIZE_MISMATCH:
      return "size mismatch: the frame does not fit";
    case ARV_BUFFER_STATUS_FILLING:
      return "still filling";
    case ARV_BUFFER_STATUS_ABORTED:
      return "aborted";
    default:
      return "unknown status";
  }
}

std::string CameraList() {
  const std::vector<GigeCameraInfo> cameras = ListGigeCameras();
  if (cameras.empty()) return "Aravis sees no camera";
  std::string out = "Aravis sees:";
  for (const GigeCameraInfo& c : cameras) {
    out += " " + c.device_id + " (" + c.protocol + ", address " + c.address + ", serial " +
           c.serial + ")";
    if (&c != &cameras.back()) out += ",";
  }
  return out;
}

// One opened camera with its stream.
struct AravisCamera {
  std::string side;  // "left", "right"
  std::string id;    // as given
  std::string description;
  ArvCamera* camera = nullptr;
  ArvStream* stream = nullptr;
  bool answering = true;  // false after a command timed out: no AcquisitionStop on close

  AravisCamera() = default;
  AravisCamera(const AravisCamera&) = delete;
  AravisCamera& operator=(const AravisCamera&) = delete;
  ~AravisCamera() {
    if (camera != nullptr && answering) arv_camera_stop_acquisition(camera, nullptr);
    if (stream != nullptr) g_object_unref(stream);
    if (camera != nullptr) g_object_unref(camera);
  }

  // Frames from before the trigger (a late one of a previous try) are not this pose's.
  void Drain() {
    while (ArvBuffer* buffer = arv_stream_try_pop_buffer(stream)) {
      arv_stream_push_buffer(stream, buffer);
    }
  }
};

Status Open(const GigeCameraOptions& o, const std::string& side, int num_buffers,
            std::unique_ptr<AravisCamera>* out) {
  auto cam = std::make_unique<AravisCamera>();
  cam->side = side;
  cam->id = o.id;
  GError* error = nullptr;
  std::string device = o.id;
  if (!IsIpv4Address(o.id)) {
    // A serial number or a device id: find it in Aravis's list of devices.
    arv_update_device_list();
    device.clear();
    const unsigned n = arv_get_n_devices();
    for (unsigned i = 0; i < n && device.empty(); ++i) {
      const char* serial = arv_get_device_serial_nbr(i);
      const char* device_id = arv_get_device_id(i);
      if ((serial != nullptr && o.id == serial) || (device_id != nullptr && o.id == device_id)) {
        device = device_id != nullptr ? device_id : "";
      }
    }
    if (device.empty()) {
      return NotFound(side + " camera '" + o.id +
                      "' not found (no such IP address, serial or "
                      "device id); " +
                      CameraList());
    }
  }
  cam->camera = arv_camera_new(device.c_str(), &error);
  if (cam->camera == nullptr) {
    return NotFound(side + " camera '" + o.id + "' not found: " + TakeError(&error) + "; " +
                    CameraList());
  }
  const char* serial = arv_camera_get_device_serial_number(cam->camera, nullptr);
  std::string address = o.id;
  if (ArvDevice* d = arv_camera_get_device(cam->camera); ARV_IS_GV_DEVICE(d)) {
    GInetAddress* inet = g_inet_socket_address_get_address(
        G_INET_SOCKET_ADDRESS(arv_gv_device_get_device_address(ARV_GV_DEVICE(d))));
    char* text = g_inet_address_to_string(inet);
    address = text;
    g_free(text);
  }
  cam->description =
      side + " camera " + address + " (serial " + (serial != nullptr ? serial : "?") + ")";

  auto feature = [&](const std::string& what, bool ok) -> Status {
    if (ok) return Status::Ok();
    return FailedCheck(cam->description + ": cannot set " + what + ": " + TakeError(&error));
  };
  arv_camera_set_pixel_format_from_string(cam->camera, o.pixel_format.c_str(), &error);
  if (Status s = feature("PixelFormat " + o.pixel_format, error == nullptr); !s.ok()) return s;
  if (o.exposure_us > 0.0) {
    arv_camera_set_exposure_time(cam->camera, o.exposure_us, &error);
    if (Status s = feature("ExposureTime", error == nullptr); !s.ok()) return s;
  }
  if (o.gain >= 0.0) {
    arv_camera_set_gain(cam->camera, o.gain, &error);
    if (Status s = feature("Gain", error == nullptr); !s.ok()) return s;
  }
  if (o.packet_size_bytes > 0 && arv_camera_is_gv_device(cam->camera)) {
    arv_camera_gv_set_packet_size(cam->camera, o.packet_size_bytes, &error);
    if (Status s = feature("GevSCPSPacketSize", error == nullptr); !s.ok()) return s;
  }
  arv_camera_set_acquisition_mode(cam->camera, ARV_ACQUISITION_MODE_CONTINUOUS, &error);
  if (Status s = feature("AcquisitionMode Continuous", error == nullptr); !s.ok()) return s;
  arv_camera_set_trigger(cam->camera, "Software", &error);
  if (Status s = feature("TriggerMode On / TriggerSource Software", error == nullptr); !s.ok())
    return s;

  const guint payload = arv_camera_get_payload(cam->camera, &error);
  if (Status s = feature("(read) PayloadSize", error == nullptr); !s.ok()) return s;
  cam->stream = arv_camera_create_stream(cam->camera, nullptr, nullptr, &error);
  if (cam->stream == nullptr) {
    return FailedCheck(cam->description + ": cannot open the stream: " + TakeError(&error));
  }
  for (int i = 0; i < num_buffers; ++i)
    arv_stream_push_buffer(cam->stream, arv_buffer_new(payload, nullptr));
  arv_camera_start_acquisition(cam->camera, &error);
  if (Status s = feature("AcquisitionStart", error == nullptr); !s.ok()) return s;
  *out = std::move(cam);
  return Status::Ok();
}

}  // namespace

void GigeCameraOptions::Check() const {
  TCPCAL_CHECK_MSG(!id.empty(), "a camera id is needed");
  TCPCAL_CHECK_MSG(std::isfinite(exposure_us) && exposure_us >= 0.0, "exposure_us=" << exposure_us);
  TCPCAL_CHECK_MSG(std::isfinite(gain), "gain=" << gain);
  TCPCAL_CHECK_MSG(pixel_format == "Mono8", "pixel_format=" << pixel_format << " (Mono8 only)");
  TCPCAL_CHECK_MSG(packet_size_bytes >= 0, "packet_size_bytes=" << packet_size_bytes);
}

void GigeStereoOptions::Check() const {
  left.Check();
  right.Check();
  TCPCAL_CHECK_MSG(left.id != right.id, "left and right are the same camera: " << left.id);
  TCPCAL_CHECK_MSG(std::isfinite(timeout_s) && timeout_s > 0.0, "timeout_s=" << timeout_s);
  TCPCAL_CHECK_MSG(retries >= 0, "retries=" << retries);
  TCPCAL_CHECK_MSG(num_buffers >= 1, "num_buffers=" << num_buffers);
}

std::vector<GigeCameraInfo> ListGigeCameras() {
  arv_update_device_list();
  std::vector<GigeCameraInfo> out;
  const unsigned n = arv_get_n_devices();
  auto text = [](const char* s) { return std::string(s != nullptr ? s : ""); };
  for (unsigned i = 0; i < n; ++i) {
    out.push_back({text(arv_get_device_id(i)), text(arv_get_device_address(i)),
                   text(arv_get_device_serial_nbr(i)), text(arv_get_device_model(i)),
                   text(arv_get_device_protocol(i))});
  }
  return out;
}

struct GigeStereoCamera::Impl {
  GigeStereoOptions options;
  std::unique_ptr<AravisCamera> cameras[2];
  // A camera stopped answering: close both and open them again at the next grab (a camera
  // that was power-cycled has lost its settings and its stream destination).
  bool reopen = false;

  Status OpenBoth() {
    cameras[0].reset();
    cameras[1].reset();
    if (Status s = tcpcal::Open(options.left, "left", options.num_buffers, &cameras[0]); !s.ok())
      return s;
    return tcpcal::Open(options.right, "right", options.num_buffers, &cameras[1]);
  }
};

GigeStereoCamera::GigeStereoCamera(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GigeStereoCamera::~GigeStereoCamera() = default;

StatusOr<std::unique_ptr<GigeStereoCamera>> GigeStereoCamera::Open(
    const GigeStereoOptions& options) {
  options.Check();
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  if (Status s = impl->OpenBoth(); !s.ok()) return s;
  return std::unique_ptr<GigeStereoCamera>(new GigeStereoCamera(std::move(impl)));
}

std::string GigeStereoCamera::Describe() const {
  if (!impl_->cameras[0] || !impl_->cameras[1]) return "cameras closed";
  return impl_->cameras[0]->description + ", " + impl_->cameras[1]->description;
}

StatusOr<StereoFrame> GigeStereoCamera::Grab() {
  const GigeStereoOptions& o = impl_->options;
  StereoFrame frame;
  if (impl_->reopen) {
    if (Status s = impl_->OpenBoth(); !s.ok()) return s;
    impl_->reopen = false;
    frame.notes.push_back("cameras opened again after a failure");
  }
  const auto timeout_us = static_cast<guint64>(o.timeout_s * 1e6);
  for (int attempt = 0; attempt <= o.retries; ++attempt) {
    for (auto& cam : impl_->cameras) cam->Drain();
    for (auto& cam : impl_->cameras) {
      GError* error = nullptr;
      arv_camera_software_trigger(cam->camera, &error);
      if (error != nullptr) {
        cam->answering = false;
        impl_->reopen = true;
        return NotFound(cam->description +
                        " does not answer (TriggerSoftware): " + TakeError(&error));
      }
    }
    cv::Mat images[2];
    bool complete = true;
    for (int c = 0; c < 2; ++c) {
      AravisCamera& cam = *impl_->cameras[c];
      ArvBuffer* buffer = arv_stream_timeout_pop_buffer(cam.stream, timeout_us);
      if (buffer == nullptr) {
        ++counters_.late_frames;
        char seconds[32];
        std::snprintf(seconds, sizeof(seconds), "%g", o.timeout_s);
        frame.notes.push_back(cam.side + ": no frame within " + seconds + " s of the trigger");
        complete = false;
        continue;
      }
      const ArvBufferStatus status = arv_buffer_get_status(buffer);
      if (status != ARV_BUFFER_STATUS_SUCCESS) {
        ++counters_.incomplete_frames;
        frame.notes.push_back(cam.side + ": frame " +
                              std::to_string(arv_buffer_get_frame_id(buffer)) + " incomplete (" +
                              BufferStatusName(status) + "), dropped");
        complete = false;
      } else if (arv_buffer_get_image_pixel_format(buffer) != ARV_PIXEL_FORMAT_MONO_8) {
        arv_stream_push_buffer(cam.stream, buffer);
        return FailedCheck(cam.description + ": the frame is not Mono8");
      } else {
        size_t size = 0;
        const void* data = arv_buffer_get_image_data(buffer, &size);
        const int width = arv_buffer_get_image_width(buffer);
        const int height = arv_buffer_get_image_height(buffer);
        if (data == nullptr || size < static_cast<size_t>(width) * height) {
          ++counters_.incomplete_frames;
          frame.notes.push_back(cam.side + ": frame without image data, dropped");
          complete = false;
        } else {
          images[c] = cv::Mat(height, width, CV_8UC1, const_cast<void*>(data)).clone();
        }
      }
      arv_stream_push_buffer(cam.stream, buffer);
    }
    if (complete) {
      frame.left = images[0];
      frame.right = images[1];
      ++counters_.grabs;
      return frame;
    }
    if (attempt < o.retries) frame.notes.back() += "; triggered again";
  }
  std::string why;
  for (const std::string& n : frame.notes) why += (why.empty() ? "" : "; ") + n;
  return NotConverged("no complete pair of frames after " + std::to_string(o.retries + 1) +
                      " triggers: " + why);
}

}  // namespace tcpcal
