// The GigE Vision camera flags `tcpcal capture` and `tcpcal serve` share
// (capture/gige_camera.h): which two cameras, and how to set them up.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "cli_format.h"
#include "tcpcal/capture/gige_camera.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal::cli {

struct CameraFlags {
  std::string left, right;
  double exposure_us = 0.0;
  double gain = -1.0;
  int packet_size_bytes = 0;
  double timeout_s = GigeStereoOptions{}.timeout_s;
  int retries = GigeStereoOptions{}.retries;
};

inline void AddCameraFlags(CLI::App* cmd, CameraFlags& f, bool required) {
  auto* left = cmd->add_option("--left", f.left,
                               "left camera: IP address, serial number or Aravis device id");
  auto* right = cmd->add_option("--right", f.right, "right camera (as --left)");
  if (required) {
    left->required();
    right->required();
  }
  cmd->add_option("--exposure-us", f.exposure_us,
                  "exposure time, microseconds (0: leave the camera's)")
      ->capture_default_str();
  cmd->add_option("--gain", f.gain, "gain in the camera's unit, usually dB (negative: leave)")
      ->capture_default_str();
  cmd->add_option("--packet-size", f.packet_size_bytes,
                  "GVSP packet size, bytes (0: leave; 9000 needs jumbo frames on the NIC)")
      ->capture_default_str();
  cmd->add_option("--timeout-s", f.timeout_s, "wait for each frame after the trigger, s")
      ->capture_default_str();
  cmd->add_option("--retries", f.retries, "triggers again after an incomplete or late frame")
      ->capture_default_str();
}

inline GigeStereoOptions ToGigeStereoOptions(const CameraFlags& f) {
  if (f.left.empty() || f.right.empty()) throw InputError("--left and --right are required");
  if (f.left == f.right) throw InputError("--left and --right name the same camera: " + f.left);
  CheckPositive("--timeout-s", f.timeout_s, false);
  CheckPositive("--exposure-us", f.exposure_us, true);
  if (f.retries < 0) throw InputError("--retries: must be >= 0");
  if (f.packet_size_bytes < 0) throw InputError("--packet-size: must be >= 0");
  GigeStereoOptions o;
  o.left.id = f.left;
  o.right.id = f.right;
  for (GigeCameraOptions* c : {&o.left, &o.right}) {
    c->exposure_us = f.exposure_us;
    c->gain = f.gain;
    c->packet_size_bytes = f.packet_size_bytes;
  }
  o.timeout_s = f.timeout_s;
  o.retries = f.retries;
  return o;
}

}  // namespace tcpcal::cli
