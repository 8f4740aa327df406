// Two GigE Vision (GenICam) cameras through Aravis 0.8 (libaravis-dev), triggered together by
// software: the stereo rig of a real cell (the paper's two PointGrey BFLY-PGE-13E4M).
//
// A camera is named by its IP address ("192.168.1.20"), its serial number ("14234567") or its
// Aravis device id ("PointGrey-14234567", as `arv-tool-0.8` lists them). Opening sets, per
// GigeCameraOptions, the pixel format (Mono8), exposure, gain, the GVSP packet size, software
// triggering (TriggerMode On, TriggerSource Software) and continuous acquisition, and queues
// stream buffers. Grab() drains frames left over from before, fires TriggerSoftware on both
// cameras back to back, and waits for one complete frame from each: a frame that arrives
// incomplete (missing packets, the GVSP frame-retention timeout) is dropped, reported in the
// frame's notes and the cameras are triggered again, up to `retries` times; a camera that
// does not answer the trigger command or sends nothing within `timeout_s` fails the grab with
// its name. Software triggering leaves the two exposures a few hundred microseconds apart,
// which a robot standing still (an exact stop) does not notice.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tcpcal/capture/stereo_frame_source.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct GigeCameraOptions {
  // IP address, serial number or Aravis device id (file comment).
  std::string id;
  // Exposure time, microseconds; 0 leaves the camera's setting.
  double exposure_us = 0.0;
  // Analogue gain in the camera's unit (dB for most GigE cameras); negative leaves it.
  double gain = -1.0;
  // GenICam PixelFormat. Only Mono8 images are returned (the detector reads 8-bit grey).
  std::string pixel_format = "Mono8";
  // GVSP packet size, bytes; 0 leaves the camera's (usually 1400 or 1500). Larger packets
  // (jumbo frames, 9000 on a NIC with MTU 9000) need fewer packets per frame.
  int packet_size_bytes = 0;
  void Check() const;
};

struct GigeStereoOptions {
  GigeCameraOptions left;
  GigeCameraOptions right;
  // Wait for each camera's frame after a trigger, s.
  double timeout_s = 2.0;
  // Triggers after the first when a frame is incomplete or late.
  int retries = 3;
  // Stream buffers queued per camera.
  int num_buffers = 4;
  void Check() const;
};

// What Aravis sees on the network, for "no camera found" messages and `tcpcal capture --list`.
struct GigeCameraInfo {
  std::string device_id;  // "PointGrey-14234567"
  std::string address;    // "192.168.1.20"
  std::string serial;
  std::string model;
  std::string protocol;  // "GigEVision", "USB3Vision", "Fake"
};
std::vector<GigeCameraInfo> ListGigeCameras();

// Statistics since Open(), for the logs.
struct GigeGrabCounters {
  int grabs = 0;              // successful Grab() calls
  int incomplete_frames = 0;  // frames dropped as incomplete, both cameras
  int late_frames = 0;        // triggers that brought no frame within timeout_s
};

class GigeStereoCamera : public StereoFrameSource {
 public:
  // Opens both cameras (ids must differ). kNotFound naming the id and listing the cameras
  // Aravis sees when one is not found; kFailedCheck when a setting is refused (e.g. a pixel
  // format the camera lacks), naming the camera and the feature. CHECKs options.Check().
  static StatusOr<std::unique_ptr<GigeStereoCamera>> Open(const GigeStereoOptions& options);
  ~GigeStereoCamera() override;
  GigeStereoCamera(const GigeStereoCamera&) = delete;
  GigeStereoCamera& operator=(const GigeStereoCamera&) = delete;

  StatusOr<StereoFrame> Grab() override;
  std::string Describe() const override;
  const GigeGrabCounters& counters() const { return counters_; }

 private:
  struct Impl;
  explicit GigeStereoCamera(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  GigeGrabCounters counters_;
};

}  // namespace tcpcal
