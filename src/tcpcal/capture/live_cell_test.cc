// The live cell end to end on loopback, with real protocol peers: two Aravis fake GigE Vision
// cameras (testing/fake_gige_cell.h) serving the simulator's images for the pose the simulated
// robot is at, the capture session and robot link server of `tcpcal serve`, and a simulated
// controller that sends exactly the lines the generated RAPID program sends
// (FormatRobotLinkPose, which robot_program_test.cc checks against the program text).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "gtest/gtest.h"
#include "tcpcal/calib/tip_wander.h"
#include "tcpcal/capture/capture_session.h"
#include "tcpcal/capture/gige_camera.h"
#include "tcpcal/capture/robot_link_server.h"
#include "tcpcal/capture/testing/fake_gige_cell.h"
#include "tcpcal/capture/testing/robot_link_client.h"
#include "tcpcal/controller/robot_link.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/vision/image_file.h"

namespace tcpcal {
namespace {

namespace fs = std::filesystem;
using testing::FakeGigeCamera;

// The paper's design (6 translations + 6 tilts), rendered once per test process.
const SimulatedDataset& Cell() {
  static const SimulatedDataset dataset = [] {
    SimulationOptions options;
    options.seed = 1;
    StatusOr<SimulatedDataset> d = Simulate(options);
    TCPCAL_CHECK_MSG(d.ok(), d.status().ToString());
    return std::move(d).value();
  }();
  return dataset;
}

// A verification run on the same cell (`simulate --verify`): 8 reorientations about the TCP,
// ids v01..v08, rendered once per test process.
const SimulatedDataset& VerificationCell() {
  static const SimulatedDataset dataset = [] {
    SimulationOptions options;
    options.seed = 1;
    options.verification = VerificationTrajectoryOptions{};
    StatusOr<SimulatedDataset> d = Simulate(options);
    TCPCAL_CHECK_MSG(d.ok(), d.status().ToString());
    return std::move(d).value();
  }();
  return dataset;
}

using SimulatedController = testing::RobotLinkClient;

class LiveCellTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("tcpcal_live_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    const StereoRig& rig = Cell().cell.rig;
    // A free pair of loopback addresses (another test process may hold one).
    std::unique_ptr<testing::FakeGigePair> pair = testing::StartFakeGigePair(
        rig.left.width, rig.left.height, rig.right.width, rig.right.height);
    ASSERT_NE(pair, nullptr) << "no free pair of loopback addresses for the fake cameras";
    left_address_ = pair->left_address;
    right_address_ = pair->right_address;
    right_serial_ = pair->right_serial;
    left_ = std::move(pair->left);
    right_ = std::move(pair->right);
    claims_[0] = std::move(pair->claims[0]);
    claims_[1] = std::move(pair->claims[1]);
    MoveRobotTo(0);
  }

  void TearDown() override {
    StopServer();
    cameras_.reset();
    left_.reset();
    right_.reset();
    fs::remove_all(dir_);
  }

  // The simulated robot stands at pose i of `run`: the cameras see its rendering.
  void MoveRobotTo(size_t i, const SimulatedDataset& run = Cell()) {
    left_->SetImage(run.poses[i].left_image);
    right_->SetImage(run.poses[i].right_image);
  }

  GigeStereoOptions CameraOptions() const {
    GigeStereoOptions o;
    o.left.id = left_address_;
    o.right.id = right_serial_;  // one by IP address, one by serial number
    o.left.packet_size_bytes = o.right.packet_size_bytes = 8192;  // loopback MTU is 64 KiB
    o.timeout_s = 1.0;
    return o;
  }

  void StartServer(const GigeStereoOptions& camera_options = {}) {
    StatusOr<std::unique_ptr<GigeStereoCamera>> cameras =
        GigeStereoCamera::Open(camera_options.left.id.empty() ? CameraOptions() : camera_options);
    ASSERT_TRUE(cameras.ok()) << cameras.status().ToString();
    cameras_ = std::move(cameras).value();
    CaptureSessionOptions o;
    o.out_dir = dir_;
    o.rig = Cell().cell.rig;
    o.marker_diameter_mm = Cell().cell.markers.front().diameter_mm;
    o.calibration.noise.robot_sigma_mm = 0.02;
    o.calibration.noise.robot_sigma_deg = 0.002;
    session_ = std::make_unique<CaptureSession>(o, cameras_.get());
    RobotLinkServerOptions so;
    so.host = "127.0.0.1";
    so.port = 0;
    so.log = [this](const std::string& line) {
      std::lock_guard<std::mutex> lock(log_mutex_);
      log_ += line + "\n";
    };
    server_ = std::make_unique<RobotLinkServer>(so, session_.get());
    thread_ = std::thread([this] { server_->Serve(); });
  }

  void StopServer() {
    if (!server_) return;
    server_->Stop();
    thread_.join();
    server_.reset();
  }

  std::string Log() {
    std::lock_guard<std::mutex> lock(log_mutex_);
    return log_;
  }

  // Poses [first, last) of `run` as the RAPID program sends them, each answered OK.
  void RunPoses(SimulatedController* robot, size_t first, size_t last,
                const SimulatedDataset& run = Cell()) {
    for (size_t i = first; i < last; ++i) {
      const SimulatedPose& p = run.poses[i];
      MoveRobotTo(i, run);
      const int index = static_cast<int>(i) + 1;
      EXPECT_EQ(robot->Request(
                    FormatRobotLinkPose(index, p.id, p.base_from_flange, PoseConvention::kAbb)),
                "OK " + std::to_string(index) + " " + p.id)
          << Log();
    }
  }

  int PosesOnDisk() const {
    if (!fs::exists(dir_ / "poses.csv")) return 0;
    return static_cast<int>(ReadPoseFile(dir_ / "poses.csv", PoseFileFormat{}).size());
  }

  fs::path dir_;
  std::string left_address_, right_address_, right_serial_;
  std::unique_ptr<testing::LoopbackAddressClaim> claims_[2];
  std::unique_ptr<FakeGigeCamera> left_, right_;
  std::unique_ptr<GigeStereoCamera> cameras_;
  std::unique_ptr<CaptureSession> session_;
  std::unique_ptr<RobotLinkServer> server_;
  std::thread thread_;
  std::mutex log_mutex_;
  std::string log_;
};

// "TCP [x,y,z] SIGMA [sx,sy,sz]" -> the six numbers.
bool ParseToolReply(const std::string& reply, Eigen::Vector3d* tcp, Eigen::Vector3d* sigma) {
  return std::sscanf(reply.c_str(), "TCP [%lf,%lf,%lf] SIGMA [%lf,%lf,%lf]", &tcp->x(), &tcp->y(),
                     &tcp->z(), &sigma->x(), &sigma->y(), &sigma->z()) == 6;
}

TEST_F(LiveCellTest, CalibratesAutomaticallyOverTheSocketWithinThreeSigmaOfTheTruth) {
  ASSERT_NO_FATAL_FAILURE(StartServer());
  SimulatedController robot(server_->port());
  ASSERT_TRUE(robot.connected());
  const int n = static_cast<int>(Cell().poses.size());
  ASSERT_EQ(robot.Request(FormatRobotLinkHello(n, PoseConvention::kAbb)), "OK HELLO 1");
  RunPoses(&robot, 0, Cell().poses.size());
  const std::string reply = robot.Request("DONE\n");
  Eigen::Vector3d tcp, sigma;
  ASSERT_TRUE(ParseToolReply(reply, &tcp, &sigma)) << reply << "\n" << Log();
  EXPECT_LE(reply.size(), kRobotLinkMaxReplyChars);
  const Eigen::Vector3d truth = Cell().cell.gt_flange_from_tool.translation;
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(sigma[k], 0.0);
    EXPECT_LT(std::abs(tcp[k] - truth[k]), 3.0 * sigma[k])
        << "component " << k << ": " << tcp[k] << " vs truth " << truth[k] << ", sigma " << sigma[k]
        << "\n"
        << Log();
  }
  // The folder is a dataset `tcpcal calibrate DIR` reads: the same answer from it again.
  ASSERT_TRUE(server_->calibration().has_value());
  EXPECT_EQ(static_cast<int>(server_->calibration()->dataset.poses.size()), n);
  StatusOr<DatasetCalibration> again = CalibrateDataset(dir_, session_->options().calibration);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_NEAR((again->Result().tcp_in_flange - tcp).norm(), 0.0, 1e-4);
  // The images stored are the frames the cameras sent, bit for bit.
  const cv::Mat stored = ReadImage(dir_ / "left" / "o03.png");
  ASSERT_EQ(stored.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(stored, Cell().poses[8].left_image, cv::NORM_INF), 0.0);
}

TEST_F(LiveCellTest, AResultCalibrateWouldMarkFailedIsNotSentAsATcp) {
  // The program sends its quaternions in the order x, y, z, w (a common slip when the pose is
  // assembled by hand): the misfit is gross, and the reply is an error, so the program leaves
  // the tool data as they were.
  ASSERT_NO_FATAL_FAILURE(StartServer());
  SimulatedController robot(server_->port());
  ASSERT_TRUE(robot.connected());
  const int n = static_cast<int>(Cell().poses.size());
  ASSERT_EQ(robot.Request(FormatRobotLinkHello(n, PoseConvention::kAbb)), "OK HELLO 1");
  for (int i = 0; i < n; ++i) {
    const SimulatedPose& p = Cell().poses[i];
    MoveRobotTo(i);
    const Eigen::Quaterniond& q = p.base_from_flange.rotation;
    const Rigid3 misread(Eigen::Quaterniond(q.x(), q.y(), q.z(), q.w()),
                         p.base_from_flange.translation);
    EXPECT_EQ(robot.Request(FormatRobotLinkPose(i + 1, p.id, misread, PoseConvention::kAbb)),
              "OK " + std::to_string(i + 1) + " " + p.id)
        << Log();
  }
  const std::string reply = robot.Request("DONE\n");
  EXPECT_TRUE(reply.starts_with("ERR 0 calibration failed: residuals ")) << reply << "\n" << Log();
  EXPECT_LE(reply.size(), kRobotLinkMaxReplyChars);
  const std::string log = Log();
  EXPECT_NE(log.find("the result is wrong"), std::string::npos) << log;
  EXPECT_NE(log.find("with the quaternion read as x, y, z, w"), std::string::npos) << log;
}

TEST_F(LiveCellTest, AVerificationRunIsMeasuredAsTcpcalVerifyDoesInsteadOfCalibrated) {
  // The poses of `plan --verify` (v01..): at DONE the server measures the tip's wander, which
  // the tilts-only design could not calibrate from, and answers PASS or FAIL with it.
  ASSERT_NO_FATAL_FAILURE(StartServer());
  SimulatedController robot(server_->port());
  ASSERT_TRUE(robot.connected());
  const SimulatedDataset& run = VerificationCell();
  const int n = static_cast<int>(run.poses.size());
  ASSERT_EQ(robot.Request(FormatRobotLinkHello(n, PoseConvention::kAbb)), "OK HELLO 1");
  RunPoses(&robot, 0, run.poses.size(), run);
  EXPECT_TRUE(session_->IsVerification());
  const std::string reply = robot.Request("DONE\n");
  // The simulator tells the controller its nominal TCP, 0.3 mm from the true one: the tip
  // wanders about 0.2 mm, beyond the 0.1 mm tolerance.
  char verdict[8] = {};
  double rms = 0.0, max = 0.0, tolerance = 0.0;
  ASSERT_EQ(std::sscanf(reply.c_str(), "VERIFY %4s RMS %lf MAX %lf TOL %lf", verdict, &rms, &max,
                        &tolerance),
            4)
      << reply << "\n"
      << Log();
  EXPECT_LE(reply.size(), kRobotLinkMaxReplyChars);
  ASSERT_TRUE(server_->verification().has_value());
  EXPECT_FALSE(server_->calibration().has_value());
  EXPECT_EQ(std::string(verdict), server_->verification()->passed ? "PASS" : "FAIL");
  EXPECT_EQ(server_->verification()->passed, max <= tolerance);
  // The same figures as `tcpcal verify DIR` on the folder, and the wander the simulator made
  // within 10 %.
  const TipWander& w = server_->verification()->work_points.front().wander;
  EXPECT_NEAR(rms, w.rms_mm, 1e-4);
  EXPECT_NEAR(max, w.max_mm, 1e-4);
  EXPECT_DOUBLE_EQ(tolerance, 0.1);
  std::vector<TipPosition> gt_tips;
  for (const SimulatedPose& p : run.poses)
    gt_tips.push_back(
        {p.id, p.gt_base_from_flange * run.cell.gt_flange_from_tool.translation, std::nullopt});
  const double gt_rms_mm = MeasureTipWander(gt_tips).value().rms_mm;
  EXPECT_NEAR(w.rms_mm, gt_rms_mm, 0.1 * gt_rms_mm) << Log();
  EXPECT_NE(Log().find("verification run"), std::string::npos) << Log();
}

TEST_F(LiveCellTest, MalformedLinesAndOutOfOrderPosesAreAnsweredAndTheServerKeepsServing) {
  ASSERT_NO_FATAL_FAILURE(StartServer());
  SimulatedController robot(server_->port());
  ASSERT_TRUE(robot.connected());
  EXPECT_EQ(robot.Request("HELLO 12 abb\n"), "OK HELLO 1");
  EXPECT_EQ(robot.Request("FOO bar\n"),
            "ERR 0 unknown request 'FOO' (expected HELLO, POSE or DONE)");
  EXPECT_EQ(robot.Request("POSE 1 t01 1052.5 0 1384.2 0.38 0 0.92\n"),
            "ERR 0 POSE: expected 7 numbers (abb: x y z q1 q2 q3 q4), got 6");
  EXPECT_EQ(robot.Request("POSE 1 t01 1052.5 0 1384.2 0.38 0 zero 0\n"),
            "ERR 0 POSE: field q3: 'zero' is not a number");
  EXPECT_EQ(robot.Request("POSE x t01 1 2 3 1 0 0 0\n").rfind("ERR 0 POSE: index 'x'", 0), 0u);
  const std::string not_unit = robot.Request("POSE 1 t01 1052.5 0 1384.2 0.5 0 0.5 0\n");
  EXPECT_EQ(not_unit.rfind("ERR 0 POSE", 0), 0u) << not_unit;
  const std::string long_line = robot.Request(std::string(600, 'x') + "\n");
  EXPECT_EQ(long_line, "ERR 0 line longer than 512 characters");
  // Out of order: pose 2 before pose 1.
  const SimulatedPose& p2 = Cell().poses[1];
  EXPECT_EQ(robot.Request(FormatRobotLinkPose(2, p2.id, p2.base_from_flange, PoseConvention::kAbb)),
            "ERR 2 out of order: got pose 2, expected 1");
  EXPECT_EQ(PosesOnDisk(), 0);
  // Still serving, on the same connection.
  RunPoses(&robot, 0, 2);
  // Pose 1 again with another id; pose 1 again with its id is passed through.
  EXPECT_EQ(robot.Request(FormatRobotLinkPose(1, "o01", p2.base_from_flange, PoseConvention::kAbb)),
            "ERR 1 pose 1 is already t01, not o01; next is 3");
  EXPECT_EQ(robot.Request(FormatRobotLinkPose(1, "t01", p2.base_from_flange, PoseConvention::kAbb)),
            "OK 1 t01");
  EXPECT_EQ(robot.Request("DONE now\n"), "ERR 0 DONE takes no fields");
  EXPECT_EQ(PosesOnDisk(), 2);
  EXPECT_NE(Log().find("malformed request 'FOO bar'"), std::string::npos) << Log();
}

TEST_F(LiveCellTest, ACameraThatStopsAnsweringIsReportedAndTheServerStaysUp) {
  ASSERT_NO_FATAL_FAILURE(StartServer());
  SimulatedController robot(server_->port());
  ASSERT_TRUE(robot.connected());
  ASSERT_EQ(robot.Request("HELLO 12 abb\n"), "OK HELLO 1");
  RunPoses(&robot, 0, 2);
  right_->Stop();  // the right camera's cable is pulled
  const SimulatedPose& p = Cell().poses[2];
  MoveRobotTo(2);
  const std::string reply =
      robot.Request(FormatRobotLinkPose(3, p.id, p.base_from_flange, PoseConvention::kAbb));
  EXPECT_EQ(reply.rfind("ERR 3 right camera " + right_address_, 0), 0u) << reply;
  EXPECT_LE(reply.size(), kRobotLinkMaxReplyChars);
  EXPECT_NE(Log().find("right camera " + right_address_), std::string::npos) << Log();
  EXPECT_EQ(PosesOnDisk(), 2);
  // The server still answers, and the poses so far are kept.
  EXPECT_EQ(robot.Request("HELLO 12 abb\n"), "OK HELLO 3");
  // The camera comes back (power-cycled: its settings are gone); the server opens both
  // cameras again and the same pose goes through.
  right_ = std::make_unique<FakeGigeCamera>(
      right_address_, right_serial_, Cell().cell.rig.right.width, Cell().cell.rig.right.height);
  ASSERT_TRUE(right_->running());
  MoveRobotTo(2);
  EXPECT_EQ(robot.Request(FormatRobotLinkPose(3, p.id, p.base_from_flange, PoseConvention::kAbb)),
            "OK 3 " + p.id)
      << Log();
  EXPECT_EQ(PosesOnDisk(), 3);
  EXPECT_NE(Log().find("cameras opened again after a failure"), std::string::npos) << Log();
}

TEST_F(LiveCellTest, AClientThatDisconnectsMidRunLosesNoAcceptedPoseAndANewClientFinishes) {
  ASSERT_NO_FATAL_FAILURE(StartServer());
  const size_t n = Cell().poses.size();
  {
    SimulatedController robot(server_->port());
    ASSERT_TRUE(robot.connected());
    ASSERT_EQ(robot.Request(FormatRobotLinkHello(static_cast<int>(n), PoseConvention::kAbb)),
              "OK HELLO 1");
    RunPoses(&robot, 0, 5);
    robot.SendRaw("POSE 6 o0");  // the connection drops in the middle of a line
  }
  // Every pose answered OK is on disk, images included, and nothing else.
  for (int attempt = 0; attempt < 200 && Log().find("disconnected") == std::string::npos;
       ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_NE(Log().find("disconnected in the middle of a line (dropped); 5 accepted poses kept"),
            std::string::npos)
      << Log();
  EXPECT_EQ(PosesOnDisk(), 5);
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_TRUE(fs::exists(dir_ / "left" / (Cell().poses[i].id + ".png")));
    EXPECT_TRUE(fs::exists(dir_ / "right" / (Cell().poses[i].id + ".png")));
  }
  // A new connection (the program restarted from the top) continues where the first stopped.
  SimulatedController robot(server_->port());
  ASSERT_TRUE(robot.connected());
  ASSERT_EQ(robot.Request(FormatRobotLinkHello(static_cast<int>(n), PoseConvention::kAbb)),
            "OK HELLO 6");
  RunPoses(&robot, 0, n);  // poses 1-5 pass through (kept), 6-12 are captured
  EXPECT_NE(Log().find("pose 3 t03: accepted before, kept"), std::string::npos) << Log();
  Eigen::Vector3d tcp, sigma;
  const std::string reply = robot.Request("DONE\n");
  ASSERT_TRUE(ParseToolReply(reply, &tcp, &sigma)) << reply << "\n" << Log();
  EXPECT_EQ(PosesOnDisk(), static_cast<int>(n));
  // A server restarted on the folder continues it too.
  StopServer();
  session_.reset();
  CaptureSessionOptions o;
  o.out_dir = dir_;
  o.rig = Cell().cell.rig;
  CaptureSession reopened(o, cameras_.get());
  EXPECT_EQ(reopened.NextIndex(), static_cast<int>(n) + 1);
}

TEST_F(LiveCellTest, IncompleteFramesFromPacketLossAreDroppedReportedAndRetried) {
  // 2 % of the right camera's GVSP packets are lost, and the fake camera does not resend: a
  // 1280x1024 frame in 32 KiB packets (about 42 with leader and trailer) arrives complete
  // with probability 0.98^42 = 0.43, so most grabs need several triggers.
  GigeStereoOptions o = CameraOptions();
  o.left.packet_size_bytes = o.right.packet_size_bytes = 32768;
  o.retries = 40;
  o.timeout_s = 0.5;
  right_->SetLostPacketRatio(0.02);
  ASSERT_NO_FATAL_FAILURE(StartServer(o));
  SimulatedController robot(server_->port());
  ASSERT_TRUE(robot.connected());
  ASSERT_EQ(robot.Request("HELLO 12 abb\n"), "OK HELLO 1");
  RunPoses(&robot, 0, 8);
  EXPECT_EQ(PosesOnDisk(), 8);
  // P(no frame of 8 incomplete) = 0.44^8 < 0.2 %.
  EXPECT_GT(cameras_->counters().incomplete_frames, 0) << Log();
  EXPECT_NE(Log().find("right: frame"), std::string::npos) << Log();
  EXPECT_NE(Log().find("incomplete"), std::string::npos) << Log();
  // What was stored is the complete frame, never a partial one.
  for (size_t i = 0; i < 8; ++i) {
    const cv::Mat stored = ReadImage(dir_ / "right" / (Cell().poses[i].id + ".png"));
    ASSERT_EQ(stored.type(), CV_8UC1);
    EXPECT_EQ(cv::norm(stored, Cell().poses[i].right_image, cv::NORM_INF), 0.0) << i;
  }
}

TEST_F(LiveCellTest, OpeningAnUnknownCameraNamesItAndListsTheCamerasSeen) {
  GigeStereoOptions o = CameraOptions();
  o.right.id = "no-such-serial";
  StatusOr<std::unique_ptr<GigeStereoCamera>> cameras = GigeStereoCamera::Open(o);
  ASSERT_FALSE(cameras.ok());
  EXPECT_EQ(cameras.status().code(), StatusCode::kNotFound);
  EXPECT_NE(cameras.status().message().find("right camera 'no-such-serial' not found"),
            std::string::npos)
      << cameras.status().message();
  EXPECT_NE(cameras.status().message().find(right_serial_), std::string::npos)
      << cameras.status().message();
}

TEST_F(LiveCellTest, ANonDatasetFolderIsRefused) {
  fs::create_directories(dir_);
  WriteFileAtomically(dir_ / "notes.txt", "mine");
  StatusOr<std::unique_ptr<GigeStereoCamera>> cameras = GigeStereoCamera::Open(CameraOptions());
  ASSERT_TRUE(cameras.ok()) << cameras.status().ToString();
  CaptureSessionOptions o;
  o.out_dir = dir_;
  o.rig = Cell().cell.rig;
  EXPECT_THROW(CaptureSession(o, cameras.value().get()), InputError);
}

}  // namespace
}  // namespace tcpcal
