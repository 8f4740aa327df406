// The C++ side of the Python overhead benchmark (bench/python_overhead.py, BENCHMARKS.md
// "Python overhead"): the library call tcpcal.calibrate makes for poses and observations,
// CalibrateSamples (pipeline/calibration_methods.h) with ml and the CLI's default noise, timed
// on the samples of a dataset folder's poses.csv and observations.csv.
//   calibrate_call DIR REPS   prints "median_s S" (one call, the median of REPS) and "tcp_mm X Y Z"
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/dataset/measurement_file.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/pipeline/calibration_methods.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: calibrate_call DIR REPS\n");
    return 2;
  }
  namespace fs = std::filesystem;
  const fs::path dir = argv[1];
  const int reps = std::max(1, std::atoi(argv[2]));
  const tcpcal::StereoRig rig = tcpcal::LoadStereoRig(dir / "rig.yaml");
  const std::vector<tcpcal::RobotPose> poses =
      tcpcal::ReadPoseFile(dir / "poses.csv", tcpcal::ParsePoseFileFormat("abb"));
  const std::string observations = (dir / "observations.csv").string();
  const std::vector<tcpcal::PixelSample> pixels =
      tcpcal::JoinByPoseId(poses, tcpcal::ReadObservationsCsv(observations), observations);
  tcpcal::NoiseModel noise;  // tcpcal calibrate's (and tcpcal.calibrate's) defaults
  noise.robot_sigma_mm = 0.02;
  noise.robot_sigma_deg = 0.002;
  const std::vector<tcpcal::TcpMethod> methods = {tcpcal::TcpMethod::kMaximumLikelihood};
  std::vector<double> seconds;
  Eigen::Vector3d tcp = Eigen::Vector3d::Zero();
  for (int i = 0; i < reps; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const std::vector<tcpcal::MethodResult> results =
        tcpcal::CalibrateSamples(rig, pixels, methods, noise);
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    if (!results.front().estimate.ok()) return 1;
    tcp = results.front().estimate->tcp_in_flange;
  }
  std::nth_element(seconds.begin(), seconds.begin() + reps / 2, seconds.end());
  std::printf("median_s %.9f\ntcp_mm %.17g %.17g %.17g\n", seconds[reps / 2], tcp.x(), tcp.y(),
              tcp.z());
  return 0;
}
