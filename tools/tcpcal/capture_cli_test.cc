// `tcpcal capture --poses` as a user runs it, against two Aravis fake GigE Vision cameras on
// loopback (src/tcpcal/capture/testing/fake_gige_cell.h). The cameras live in this test process
// (their getifaddrs needs the loopback aliases linked in here); the built tcpcal runs as a child
// process with the same aliases preloaded (the tcpcal_loopback_aliases module), so that its
// device discovery sees them as any camera on the network. Its own binary, not cli_test: it
// links the capture layer and holds the fake cameras' resource lock.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "cli_test_support.h"
#include "tcpcal/capture/testing/fake_gige_cell.h"
#include "tcpcal/vision/image_file.h"

namespace tcpcal::cli {
namespace {

namespace fs = std::filesystem;
using namespace tcpcal::cli::testing;  // NOLINT: the shared harness

constexpr int kWidth = 320, kHeight = 240;

// An image the two cameras tell apart: a ramp across, offset by `level`.
cv::Mat Pattern(int level) {
  cv::Mat image(kHeight, kWidth, CV_8UC1);
  for (int v = 0; v < kHeight; ++v)
    for (int u = 0; u < kWidth; ++u) image.at<unsigned char>(v, u) = (u / 2 + level) % 200;
  return image;
}

class CaptureCli : public ::testing::Test {
 protected:
  void SetUp() override {
    // tcpcal, and the shell that starts it, see the aliases too.
    ::setenv("LD_PRELOAD", TCPCAL_LOOPBACK_ALIASES, 1);
    // In a sanitizer build the preloaded module comes before the sanitizer's runtime, which
    // AddressSanitizer refuses unless told that the order is intended.
    const char* asan = std::getenv("ASAN_OPTIONS");
    ::setenv("ASAN_OPTIONS",
             (std::string(asan != nullptr ? asan : "") + ":verify_asan_link_order=0").c_str(), 1);
    // A free pair of loopback addresses (another test process may hold one).
    cell_ = tcpcal::testing::StartFakeGigePair(kWidth, kHeight, kWidth, kHeight);
    ASSERT_NE(cell_, nullptr) << "no free pair of loopback addresses for the fake cameras";
    cell_->left->SetImage(Pattern(0));
    cell_->right->SetImage(Pattern(50));
    dir_ = ScratchDir("capture_cli");
  }

  // `tcpcal capture ARGS` with the cameras of SetUp (left by address, right by serial number).
  Result Capture(const std::string& args) {
    return Tcpcal("capture --left " + cell_->left_address + " --right " + cell_->right_serial +
                  " --packet-size 8192 --timeout-s 1 --interval-s 0.05 " + args + " </dev/null");
  }

  std::unique_ptr<tcpcal::testing::FakeGigePair> cell_;
  fs::path dir_;
};

// The pairs are named by the pose file's ids, as a dataset folder needs them; a second run
// grabs only the poses whose images are missing and leaves the others as they are.
TEST_F(CaptureCli, PosesNameThePairsByIdAndASecondRunGrabsOnlyTheMissingOnes) {
  const fs::path poses = dir_ / "poses.csv";
  WriteAll(poses,
           "id,x_mm,y_mm,z_mm,q1,q2,q3,q4,kind\n"
           "t01,1052.5,0,1384.2,0.382683,0,0.923880,0,translation\n"
           "t02,1037.5,15,1384.2,0.382683,0,0.923880,0,translation\n"
           "o01,1037.5,0,1384.2,0.5,0.5,0.5,0.5,orientation\n");
  const fs::path out = dir_ / "run";
  const Result first = Capture("--poses " + poses.string() + " --out " + out.string());
  ASSERT_EQ(first.exit_code, 0) << Describe(first);
  for (const char* id : {"t01", "t02", "o01"}) {
    for (const char* side : {"left", "right"}) {
      const fs::path file = out / side / (std::string(id) + ".png");
      ASSERT_TRUE(fs::exists(file)) << file << "\n" << Describe(first);
    }
    EXPECT_NE(first.out.find(std::string(id) + ".png  left: "), std::string::npos) << first.out;
  }
  EXPECT_FALSE(fs::exists(out / "left" / "001.png"));
  // What each camera served is what its file holds.
  EXPECT_EQ(cv::norm(ReadImage(out / "left" / "t02.png"), Pattern(0), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(ReadImage(out / "right" / "t02.png"), Pattern(50), cv::NORM_INF), 0.0);

  // t02's pair lost, the cameras now see something else: only t02 is grabbed again.
  fs::remove(out / "left" / "t02.png");
  fs::remove(out / "right" / "t02.png");
  cell_->left->SetImage(Pattern(100));
  cell_->right->SetImage(Pattern(150));
  const Result second = Capture("--poses " + poses.string() + " --out " + out.string());
  ASSERT_EQ(second.exit_code, 0) << Describe(second);
  EXPECT_NE(second.out.find("t02.png  left: "), std::string::npos) << second.out;
  EXPECT_EQ(second.out.find("t01.png"), std::string::npos) << second.out;
  EXPECT_EQ(second.out.find("o01.png"), std::string::npos) << second.out;
  EXPECT_EQ(cv::norm(ReadImage(out / "left" / "t02.png"), Pattern(100), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(ReadImage(out / "right" / "t02.png"), Pattern(150), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(ReadImage(out / "left" / "t01.png"), Pattern(0), cv::NORM_INF), 0.0);

  // Every pose captured: nothing to grab, and the cameras are not opened.
  const Result third = Capture("--poses " + poses.string() + " --out " + out.string());
  EXPECT_EQ(third.exit_code, 0) << Describe(third);
  EXPECT_NE(third.out.find("every pose of " + poses.string() + " has its images in"),
            std::string::npos)
      << third.out;
}

// Without --poses the pairs are numbered, continuing after the files already there.
TEST_F(CaptureCli, CountNumbersThePairsAfterTheFilesThere) {
  const fs::path out = dir_ / "stills";
  const Result first = Capture("--count 2 --out " + out.string());
  ASSERT_EQ(first.exit_code, 0) << Describe(first);
  const Result second = Capture("--count 1 --out " + out.string());
  ASSERT_EQ(second.exit_code, 0) << Describe(second);
  for (const char* name : {"001.png", "002.png", "003.png"}) {
    EXPECT_TRUE(fs::exists(out / "left" / name)) << name;
    EXPECT_TRUE(fs::exists(out / "right" / name)) << name;
  }
  EXPECT_NE(second.out.find("003.png  left: "), std::string::npos) << second.out;
}

}  // namespace
}  // namespace tcpcal::cli
