// `tcpcal serve` stops within a second of SIGINT/SIGTERM whether its cameras answer or have
// gone away, with every accepted pose on disk. The server runs in a child process (this test
// binary again, in the server mode below), as the CLI runs it: capture session, robot link
// server and PromptStop; the parent holds two Aravis fake cameras on loopback addresses, plays
// the robot, stops the cameras, sends the signal and times the child's exit.
#include "tcpcal/capture/prompt_stop.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "gtest/gtest.h"
#include "tcpcal/capture/capture_session.h"
#include "tcpcal/capture/gige_camera.h"
#include "tcpcal/capture/robot_link_server.h"
#include "tcpcal/capture/testing/fake_gige_cell.h"
#include "tcpcal/capture/testing/robot_link_client.h"
#include "tcpcal/controller/robot_link.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/util/atomic_file.h"

extern char** environ;

namespace tcpcal {
namespace {

namespace fs = std::filesystem;

constexpr const char* kServerModeVariable = "TCPCAL_PROMPT_STOP_SERVER";

StereoRig Rig() { return StereoRigPreset("paper-2015").value(); }

// ---------------------------------------------------------------------------------------------
// The server process: "DIR LEFT_ADDRESS RIGHT_ADDRESS" in kServerModeVariable. Writes DIR/port
// when listening, then serves until a signal, as tools/tcpcal/serve.cc does.

RobotLinkServer* g_server = nullptr;
void StopServer() {
  if (g_server != nullptr) g_server->Stop();
}

int RunServer(const std::string& spec) {
  std::istringstream in(spec);
  std::string dir, left, right;
  in >> dir >> left >> right;
  GigeStereoOptions camera_options;
  camera_options.left.id = left;
  camera_options.right.id = right;
  camera_options.left.packet_size_bytes = camera_options.right.packet_size_bytes = 8192;
  camera_options.timeout_s = 1.0;
  StatusOr<std::unique_ptr<GigeStereoCamera>> cameras = GigeStereoCamera::Open(camera_options);
  if (!cameras.ok()) {
    std::fprintf(stderr, "server: %s\n", cameras.status().ToString().c_str());
    return 3;
  }
  CaptureSessionOptions options;
  options.out_dir = dir;
  options.rig = Rig();
  options.require_target = false;
  CaptureSession session(options, cameras.value().get());
  RobotLinkServerOptions server_options;
  server_options.host = "127.0.0.1";
  server_options.port = 0;
  RobotLinkServer server(server_options, &session);
  g_server = &server;
  PromptStop::SetExit(0, "server: ended by the stop deadline");
  PromptStop::Install(StopServer);
  WriteFileAtomically(fs::path(dir) / "port", std::to_string(server.port()));
  server.Serve();
  g_server = nullptr;
  std::printf("server: Serve() returned\n");
  std::fflush(stdout);
  return 0;  // the cameras are closed as this scope ends: slow when they have gone
}

// Before main: the server mode never reaches the tests.
[[maybe_unused]] const bool kServerMode = [] {
  const char* spec = std::getenv(kServerModeVariable);
  if (spec == nullptr) return false;
  std::exit(RunServer(spec));
}();

// ---------------------------------------------------------------------------------------------
// The parent: fake cameras, the robot, the signal.

using Robot = testing::RobotLinkClient;

std::string PoseLine(int index) {
  const Rigid3 base_from_flange(Eigen::Quaterniond::Identity(),
                                Eigen::Vector3d(1000.0 + index, 0.0, 1200.0));
  return FormatRobotLinkPose(index, "p" + std::to_string(index), base_from_flange,
                             PoseConvention::kAbb);
}

class PromptStopTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("tcpcal_stop_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const StereoRig rig = Rig();
    std::unique_ptr<testing::FakeGigePair> pair = testing::StartFakeGigePair(
        rig.left.width, rig.left.height, rig.right.width, rig.right.height);
    ASSERT_NE(pair, nullptr) << "no free pair of loopback addresses for the fake cameras";
    addresses_[0] = pair->left_address;
    addresses_[1] = pair->right_address;
    left_ = std::move(pair->left);
    right_ = std::move(pair->right);
    claims_[0] = std::move(pair->claims[0]);
    claims_[1] = std::move(pair->claims[1]);
  }

  void TearDown() override {
    if (child_ > 0) {
      kill(child_, SIGKILL);
      waitpid(child_, nullptr, 0);
    }
    fs::remove_all(dir_);
  }

  // Starts the server process and waits until it listens; its port.
  int StartServer() {
    const std::string spec = dir_.string() + " " + addresses_[0] + " " + addresses_[1];
    std::vector<std::string> env_strings = {std::string(kServerModeVariable) + "=" + spec};
    for (char** e = environ; *e != nullptr; ++e) env_strings.emplace_back(*e);
    std::vector<char*> env;
    for (std::string& s : env_strings) env.push_back(s.data());
    env.push_back(nullptr);
    std::string exe = fs::read_symlink("/proc/self/exe").string();
    char* argv[] = {exe.data(), nullptr};
    EXPECT_EQ(posix_spawn(&child_, exe.c_str(), nullptr, nullptr, argv, env.data()), 0);
    for (int attempt = 0; attempt < 1000 && !fs::exists(dir_ / "port"); ++attempt) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!fs::exists(dir_ / "port")) return 0;
    return std::stoi(ReadFileToString(dir_ / "port"));
  }

  // Sends `signal` and returns the seconds until the server process has exited, with its
  // status in *status.
  double StopServerWith(int signal, int* status) {
    const auto start = std::chrono::steady_clock::now();
    EXPECT_EQ(kill(child_, signal), 0);
    EXPECT_EQ(waitpid(child_, status, 0), child_);
    child_ = -1;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  // HELLO and two poses, both accepted.
  void TwoPoses(Robot* robot) {
    ASSERT_TRUE(robot->connected());
    ASSERT_EQ(robot->Request("HELLO 12 abb\n"), "OK HELLO 1");
    ASSERT_EQ(robot->Request(PoseLine(1)), "OK 1 p1");
    ASSERT_EQ(robot->Request(PoseLine(2)), "OK 2 p2");
  }

  int PosesOnDisk() const {
    return static_cast<int>(ReadPoseFile(dir_ / "poses.csv", PoseFileFormat{}).size());
  }

  void ExpectPromptCleanExit(double seconds, int status, const char* what) {
    std::printf("serve stop, %s: %.3f s\n", what, seconds);
    EXPECT_LT(seconds, 1.0) << what;
    ASSERT_TRUE(WIFEXITED(status)) << what << ": status " << status;
    EXPECT_EQ(WEXITSTATUS(status), 0) << what;
    EXPECT_EQ(PosesOnDisk(), 2) << what;
  }

  fs::path dir_;
  std::string addresses_[2];
  std::unique_ptr<testing::LoopbackAddressClaim> claims_[2];
  std::unique_ptr<testing::FakeGigeCamera> left_, right_;
  pid_t child_ = -1;
};

TEST_F(PromptStopTest, SigintWithTheCamerasAnswering) {
  const int port = StartServer();
  ASSERT_GT(port, 0);
  Robot robot(port);
  ASSERT_NO_FATAL_FAILURE(TwoPoses(&robot));
  int status = 0;
  const double seconds = StopServerWith(SIGINT, &status);
  ExpectPromptCleanExit(seconds, status, "SIGINT, cameras answering");
}

TEST_F(PromptStopTest, SigtermAfterTheCamerasHaveGone) {
  const int port = StartServer();
  ASSERT_GT(port, 0);
  Robot robot(port);
  ASSERT_NO_FATAL_FAILURE(TwoPoses(&robot));
  left_->Stop();
  right_->Stop();
  int status = 0;
  const double seconds = StopServerWith(SIGTERM, &status);
  ExpectPromptCleanExit(seconds, status, "SIGTERM, cameras gone");
}

TEST_F(PromptStopTest, SigintDuringAGrabFromCamerasThatHaveGone) {
  const int port = StartServer();
  ASSERT_GT(port, 0);
  Robot robot(port);
  ASSERT_NO_FATAL_FAILURE(TwoPoses(&robot));
  left_->Stop();
  right_->Stop();
  robot.SendRaw(PoseLine(3));  // the server is now waiting for the cameras' answer
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  int status = 0;
  const double seconds = StopServerWith(SIGINT, &status);
  ExpectPromptCleanExit(seconds, status, "SIGINT during a grab, cameras gone");
}

}  // namespace
}  // namespace tcpcal
