// Test support: a stereo cell on loopback made of two Aravis fake GigE Vision cameras
// (arv_gv_fake_camera_new, in this process, real GVCP/GVSP over UDP), each serving the image
// the test sets (e.g. the simulator's rendering for the pose the simulated robot is at).
// Needs loopback_aliases.cc linked into the test executable for addresses other than
// 127.0.0.1.
#pragma once

#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>

namespace tcpcal::testing {

// An exclusive claim on one loopback address for this process's fake cameras, shared by all
// test processes of the machine through a lock file in the temp folder (flock, released when
// the process ends, however it ends). Aravis's fake camera does not fail when another process
// already serves GVCP on the same address, so parallel test processes (ctest -j) must agree
// on who uses which address before starting one.
class LoopbackAddressClaim {
 public:
  explicit LoopbackAddressClaim(const std::string& address);
  ~LoopbackAddressClaim();
  LoopbackAddressClaim(const LoopbackAddressClaim&) = delete;
  LoopbackAddressClaim& operator=(const LoopbackAddressClaim&) = delete;
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

class FakeGigeCamera {
 public:
  // Starts a fake camera answering GVCP on `address`:3956 with serial `serial`, its image size
  // set to width x height (Mono8). running() tells whether it could bind.
  FakeGigeCamera(const std::string& address, const std::string& serial, int width, int height);
  ~FakeGigeCamera();
  FakeGigeCamera(const FakeGigeCamera&) = delete;
  FakeGigeCamera& operator=(const FakeGigeCamera&) = delete;

  bool running() const;
  // The image of every following frame (CV_8UC1 of the camera's size; black until set).
  void SetImage(const cv::Mat& image);
  // Fraction of GVSP packets the camera drops (its "gvsp-lost-ratio" property), 0..1.
  void SetLostPacketRatio(double ratio);
  // Stops answering: the camera is destroyed (its thread ends, its sockets close), as if its
  // cable were pulled.
  void Stop();

  struct Shared {
    std::mutex mutex;
    cv::Mat image;
  };

 private:
  void* camera_ = nullptr;  // ArvGvFakeCamera*
  std::shared_ptr<Shared> shared_;
};

// Two fake cameras on the first pair of loopback addresses (127.0.0.2 and .3, .4 and .5, ... up
// to .16 and .17) that no other process has claimed and on which both could start, with serial
// numbers "L<pid>-<host>" and "R<pid>-<host>" (host: the left address's last number). The claims
// are held as long as the pair lives.
struct FakeGigePair {
  std::string left_address, right_address;
  std::string left_serial, right_serial;
  std::unique_ptr<LoopbackAddressClaim> claims[2];
  std::unique_ptr<FakeGigeCamera> left, right;
};

// nullptr when no pair of addresses is free.
std::unique_ptr<FakeGigePair> StartFakeGigePair(int left_width, int left_height, int right_width,
                                                int right_height);

}  // namespace tcpcal::testing
