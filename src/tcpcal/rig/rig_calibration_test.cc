#include "tcpcal/rig/rig_calibration.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/camera/testing/paper_rig.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/rig/board_detection.h"
#include "tcpcal/rig/board_spec.h"
#include "tcpcal/rig/stereo_board_views.h"
#include "tcpcal/sim/board.h"
#include "tcpcal/sim/board_views.h"
#include "tcpcal/sim/renderer.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/units.h"
#include "tcpcal/vision/image_file.h"

namespace tcpcal {
namespace {

using testing::PaperRig;

namespace fs = std::filesystem;

// The acceptance board (issue 4): 9x6 inner corners of 6 mm squares, small enough for the
// ~90 x 70 mm field of view of the paper's 12 mm lenses at 165 mm.
BoardSpec AcceptanceBoard() { return ParseBoardSpec("chessboard:9x6:6"); }

// The simulator's board for a spec (4 mm of paper around the pattern).
Board SimBoard(const BoardSpec& spec) { return BoardFromSpec(spec); }

// Board poses about 165 mm in front of the left camera, where the optical axes meet
// (sim/board_views.h: tilted 20-40 degrees, the whole sheet in both images).
std::vector<Rigid3> BoardPoses(const StereoRig& rig, const BoardSpec& board, int count,
                               std::mt19937_64& rng) {
  BoardPoseOptions options;
  options.num_views = count;
  options.distance_mm = 165.0;
  StatusOr<std::vector<Rigid3>> poses = GenerateBoardPoses(rig, SimBoard(board), options, rng);
  TCPCAL_CHECK_MSG(poses.ok(), poses.status().ToString());
  return *std::move(poses);
}

// Views of exact projections plus Gaussian noise of sigma_px per coordinate: the model the
// covariance assumes, for the statistical tests (rendering is for the acceptance test).
std::vector<StereoBoardView> SyntheticViews(const StereoRig& rig, const BoardSpec& board,
                                            const std::vector<Rigid3>& left_from_board,
                                            double sigma_px, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, sigma_px);
  std::vector<StereoBoardView> views;
  for (size_t i = 0; i < left_from_board.size(); ++i) {
    StereoBoardView view;
    view.name = "view" + std::to_string(i);
    for (const Eigen::Vector3d& p : board.ObjectPoints()) {
      const Eigen::Vector3d p_in_left = left_from_board[i] * p;
      view.left_px.push_back(*rig.left.Project(p_in_left) +
                             Eigen::Vector2d(noise(rng), noise(rng)));
      view.right_px.push_back(*rig.right.Project(rig.right_from_left * p_in_left) +
                              Eigen::Vector2d(noise(rng), noise(rng)));
    }
    views.push_back(std::move(view));
  }
  return views;
}

// [left params, right params, rotation vector, translation] minus the truth, as the summary's
// covariance orders them.
Eigen::Matrix<double, 24, 1> ErrorVector(const RigCalibrationSummary& summary,
                                         const StereoRig& gt) {
  Eigen::Matrix<double, 24, 1> error;
  error << summary.rig.left.GetParams() - gt.left.GetParams(),
      summary.rig.right.GetParams() - gt.right.GetParams(),
      summary.rotation_vector_rad - gt.right_from_left.RotationVector(),
      summary.rig.right_from_left.translation - gt.right_from_left.translation;
  return error;
}

const cv::Size kImageSize(1280, 1024);

TEST(RigCalibrationTest, ExactObservationsGiveTheTruthAndZeroResidual) {
  const StereoRig gt = PaperRig();
  const BoardSpec board = AcceptanceBoard();
  std::mt19937_64 rng(1);
  const std::vector<StereoBoardView> views =
      SyntheticViews(gt, board, BoardPoses(gt, board, 8, rng), 0.0, rng);
  const StatusOr<RigCalibrationSummary> result = CalibrateRig(views, board, kImageSize, kImageSize);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  const Eigen::Matrix<double, 24, 1> error = ErrorVector(*result, gt);
  EXPECT_LT(error.segment<4>(0).cwiseAbs().maxCoeff(), 1e-5);  // px
  EXPECT_LT(error.segment<4>(9).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT(error.segment<4>(4).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT(error.segment<4>(13).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT(error.tail<6>().cwiseAbs().maxCoeff(), 1e-7);  // rad and mm
  EXPECT_LT(result->rms_px, 1e-6);
  EXPECT_LT(result->epipolar_max_px, 1e-6);
  EXPECT_EQ(result->num_views_used, 8);
  // cv::calibrateCamera alone (the initialisation) fits each camera exactly too.
  EXPECT_LT(result->left_initial_rms_px, 1e-4);
}

// The report grades the RMS on the documented scale, and each grade says what to do.
TEST(RigCalibrationTest, RmsIsGradedOnTheDocumentedScale) {
  EXPECT_EQ(GradeRigRms(0.03).grade, "good");
  EXPECT_EQ(GradeRigRms(kGoodRigRmsPx).grade, "good");
  EXPECT_EQ(GradeRigRms(0.2).grade, "acceptable");
  EXPECT_EQ(GradeRigRms(0.5).grade, "poor");
  EXPECT_NE(GradeRigRms(0.5).meaning.find("take the views again"), std::string::npos);
  EXPECT_EQ(GradeRigRms(2.0).grade, "bad");
  EXPECT_NE(GradeRigRms(2.0).meaning.find("board spec"), std::string::npos);
  const StereoRig gt = PaperRig();
  const BoardSpec board = AcceptanceBoard();
  std::mt19937_64 rng(1);
  const StatusOr<RigCalibrationSummary> result =
      CalibrateRig(SyntheticViews(gt, board, BoardPoses(gt, board, 8, rng), 0.0, rng), board,
                   kImageSize, kImageSize);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_NE(result->BriefReport().find("RMS grade: good"), std::string::npos)
      << result->BriefReport();
}

// The reported covariance against the spread over Monte-Carlo trials: the normalised squared
// error e^T C^-1 e over the 16 intrinsics and 6 extrinsic parameters (k3 is held) averages 22
// when C is right; its mean over 20 trials has a standard deviation of sqrt(2 * 22 / 20) = 1.5.
TEST(RigCalibrationTest, ReportedCovarianceMatchesMonteCarloSpread) {
  const StereoRig gt = PaperRig();
  const BoardSpec board = AcceptanceBoard();
  constexpr int kTrials = 20;
  constexpr double kSigmaPx = 0.1;
  std::mt19937_64 rng(42);
  const std::vector<Rigid3> poses = BoardPoses(gt, board, 10, rng);
  std::vector<int> free_indices;
  for (int k = 0; k < 24; ++k) {
    if (k != 8 && k != 17) free_indices.push_back(k);  // k3 of each camera
  }
  const int n = static_cast<int>(free_indices.size());
  double sum_nees = 0.0, sum_fx_sq = 0.0, sum_fx_sigma = 0.0, sum_residual_sigma = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const std::vector<StereoBoardView> views = SyntheticViews(gt, board, poses, kSigmaPx, rng);
    const StatusOr<RigCalibrationSummary> result =
        CalibrateRig(views, board, kImageSize, kImageSize);
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    const Eigen::Matrix<double, 24, 1> error = ErrorVector(*result, gt);
    Eigen::VectorXd e(n);
    Eigen::MatrixXd c(n, n);
    for (int a = 0; a < n; ++a) {
      e[a] = error[free_indices[a]];
      for (int b = 0; b < n; ++b) c(a, b) = result->covariance(free_indices[a], free_indices[b]);
    }
    sum_nees += e.dot(c.ldlt().solve(e));
    sum_fx_sq += error[0] * error[0];
    sum_fx_sigma += result->left_sigma[0];
    sum_residual_sigma += result->residual_sigma_px;
  }
  const double mean_nees = sum_nees / kTrials;
  std::printf("mean NEES %.2f (expect %d), fx spread %.4f px vs reported %.4f px\n", mean_nees, n,
              std::sqrt(sum_fx_sq / kTrials), sum_fx_sigma / kTrials);
  EXPECT_NEAR(mean_nees, n, 4.5);  // 3 standard deviations
  EXPECT_NEAR(sum_residual_sigma / kTrials, kSigmaPx, 0.01 * kSigmaPx);
  // fx alone: the spread of 20 errors is known to ~16 %.
  EXPECT_NEAR(std::sqrt(sum_fx_sq / kTrials) / (sum_fx_sigma / kTrials), 1.0, 0.4);
}

TEST(RigCalibrationTest, DropsAndNamesAnOutlierViewAndRepeatsTheSolve) {
  const StereoRig gt = PaperRig();
  const BoardSpec board = AcceptanceBoard();
  std::mt19937_64 rng(7);
  std::vector<StereoBoardView> views =
      SyntheticViews(gt, board, BoardPoses(gt, board, 10, rng), 0.05, rng);
  // A view whose right image was taken a moment later: the board moved by ~1.5 px.
  for (Eigen::Vector2d& uv : views[3].right_px) uv += Eigen::Vector2d(1.2, -0.9);
  const StatusOr<RigCalibrationSummary> result = CalibrateRig(views, board, kImageSize, kImageSize);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->DroppedViews(), std::vector<std::string>{"view3"});
  EXPECT_EQ(result->num_views_used, 9);
  EXPECT_FALSE(result->views[3].used);
  EXPECT_NE(result->views[3].drop_reason.find("x median"), std::string::npos);
  EXPECT_NE(result->BriefReport().find("dropped view3"), std::string::npos);
  EXPECT_GT(result->views[3].right_rms_px, 5 * 0.05);
  // After the drop the solve is clean again: residual at the noise level, truth within 4 sigma.
  EXPECT_NEAR(result->residual_sigma_px, 0.05, 0.005);
  const Eigen::Matrix<double, 24, 1> error = ErrorVector(*result, gt);
  const Eigen::Matrix<double, 24, 1> sigma = result->covariance.diagonal().cwiseSqrt();
  for (int k = 0; k < 24; ++k) {
    if (k == 8 || k == 17) continue;
    EXPECT_LT(std::abs(error[k]), 4.0 * sigma[k]) << "parameter " << k;
  }
}

TEST(RigCalibrationTest, TooFewViewsIsAnErrorSayingSo) {
  const StereoRig gt = PaperRig();
  const BoardSpec board = AcceptanceBoard();
  std::mt19937_64 rng(3);
  std::vector<StereoBoardView> views =
      SyntheticViews(gt, board, BoardPoses(gt, board, 7, rng), 0.05, rng);
  {
    const std::vector<StereoBoardView> five(views.begin(), views.begin() + 5);
    const StatusOr<RigCalibrationSummary> result =
        CalibrateRig(five, board, kImageSize, kImageSize);
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.status().code(), StatusCode::kDegenerate);
    EXPECT_NE(result.status().message().find("only 5 usable stereo views; need at least 6"),
              std::string::npos)
        << result.status().message();
  }
  // Seven views, two of them bad: after dropping them five remain, and the error names both.
  // (Bad detections: 1 px noise per point, which no board pose can absorb; a constant shift of
  // one image could largely be, by moving the board along the other camera's rays.)
  std::normal_distribution<double> bad(0.0, 1.0);
  for (Eigen::Vector2d& uv : views[1].left_px) uv += Eigen::Vector2d(bad(rng), bad(rng));
  for (Eigen::Vector2d& uv : views[5].right_px) uv += Eigen::Vector2d(bad(rng), bad(rng));
  const StatusOr<RigCalibrationSummary> result = CalibrateRig(views, board, kImageSize, kImageSize);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kDegenerate);
  const std::string& message = result.status().message();
  EXPECT_NE(message.find("only 5 usable stereo views after dropping view1, view5; need at least 6"),
            std::string::npos)
      << message;
}

TEST(StereoBoardViewsTest, PairsBySortedOrderWhenCountsMatch) {
  const StereoImagePairing pairing =
      PairStereoImages({"l/left02.png", "l/left01.png"}, {"r/right01.png", "r/right02.png"});
  ASSERT_EQ(pairing.pairs.size(), 2u);
  EXPECT_EQ(pairing.pairs[0].left, "l/left01.png");
  EXPECT_EQ(pairing.pairs[0].right, "r/right01.png");
  EXPECT_EQ(pairing.pairs[1].left, "l/left02.png");
  EXPECT_TRUE(pairing.messages.empty());
}

TEST(StereoBoardViewsTest, CountMismatchPairsByFrameNumberAndNamesTheOrphans) {
  const StereoImagePairing pairing =
      PairStereoImages({"l/left01.png", "l/left02.png", "l/left03.png", "l/left04.png"},
                       {"r/right01.png", "r/right03.png", "r/right04.png"});
  ASSERT_EQ(pairing.pairs.size(), 3u);
  EXPECT_EQ(pairing.pairs[1].left, "l/left03.png");
  EXPECT_EQ(pairing.pairs[1].right, "r/right03.png");
  ASSERT_EQ(pairing.messages.size(), 2u);
  EXPECT_NE(pairing.messages[0].find("left/right count mismatch: 4 left and 3 right images"),
            std::string::npos)
      << pairing.messages[0];
  EXPECT_EQ(pairing.messages[1],
            "l/left02.png: no right image with the same frame number; skipped");
}

TEST(StereoBoardViewsTest, CountMismatchPairsByIdenticalFileName) {
  const StereoImagePairing pairing =
      PairStereoImages({"l/a.png", "l/b.png"}, {"r/b.png", "r/a.png", "r/c.png"});
  ASSERT_EQ(pairing.pairs.size(), 2u);
  EXPECT_EQ(pairing.pairs[0].right, "r/a.png");
  EXPECT_EQ(pairing.pairs[1].right, "r/b.png");
  ASSERT_EQ(pairing.messages.size(), 2u);
  EXPECT_NE(pairing.messages[0].find("identical file name"), std::string::npos);
  EXPECT_EQ(pairing.messages[1], "r/c.png: no left image with the same file name; skipped");
}

TEST(StereoBoardViewsTest, AlignsAReversedRightDetection) {
  const BoardSpec board = ParseBoardSpec("chessboard:3x2:10");
  std::vector<Eigen::Vector2d> left, right;
  for (int k = 0; k < 6; ++k) {
    left.emplace_back(100.0 + 10 * (k % 3), 50.0 + 10 * (k / 3));
    right.emplace_back(300.0 - 10 * (k % 3), 70.0 - 10 * (k / 3));  // first = left's last
  }
  const StereoBoardView view = MakeStereoBoardView("v", left, right, board);
  EXPECT_EQ(view.right_px.front(), Eigen::Vector2d(280.0, 60.0));
  EXPECT_EQ(view.left_px.front(), left.front());
  const StereoBoardView asym =
      MakeStereoBoardView("v", left, right, ParseBoardSpec("circles:3x2:10:asym"));
  EXPECT_EQ(asym.right_px.front(), right.front());
}

// BoardSpec's object points are the simulator's (both follow OpenCV's sample).
TEST(BoardSpecTest, ObjectPointsAreTheSimulatorsBoardPoints) {
  for (const char* text : {"chessboard:9x6:6", "circles:7x5:2.5", "circles:4x11:3:asym"}) {
    const BoardSpec spec = ParseBoardSpec(text);
    const std::vector<Eigen::Vector3d> ours = spec.ObjectPoints();
    const std::vector<Eigen::Vector3d> sim = BoardObjectPoints(SimBoard(spec));
    ASSERT_EQ(ours.size(), sim.size()) << text;
    for (size_t k = 0; k < ours.size(); ++k) EXPECT_EQ(ours[k], sim[k]) << text << " point " << k;
  }
}

// A rendered asymmetric circle grid (bright dots on dark paper, then dark on light) is found,
// in the object points' order.
TEST(BoardDetectionTest, FindsCircleGridsOfBothPolarities) {
  const StereoRig rig = PaperRig();
  const BoardSpec spec = ParseBoardSpec("circles:4x11:2.5:asym");
  const Rigid3 camera_from_board = Rigid3::FromRotationVector(Eigen::Vector3d(0.2, -0.3, 0.05),
                                                              Eigen::Vector3d(-10.0, -12.0, 160.0));
  std::mt19937_64 rng(5);
  for (const bool bright : {false, true}) {
    RenderOptions options;
    options.blur_sigma_px = 0.7;
    options.read_noise_dn = 2.0;
    if (bright) std::swap(options.background_dn, options.foreground_dn);
    const cv::Mat image = RenderBoard(rig.left, SimBoard(spec), camera_from_board, options, rng);
    const StatusOr<std::vector<Eigen::Vector2d>> found = DetectBoard(image, spec);
    ASSERT_TRUE(found.ok()) << (bright ? "bright: " : "dark: ") << found.status().ToString();
    const std::vector<Eigen::Vector3d> object_points = spec.ObjectPoints();
    double worst = 0.0;
    for (size_t k = 0; k < object_points.size(); ++k) {
      worst = std::max(
          worst, ((*found)[k] - *rig.left.Project(camera_from_board * object_points[k])).norm());
    }
    // Blob centroids of tilted dots carry the perspective bias (~0.1 px here): issue 4's point.
    EXPECT_LT(worst, 0.5) << (bright ? "bright" : "dark");
  }
}

TEST(BoardDetectionTest, ABlankImageIsNotFound) {
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  const StatusOr<std::vector<Eigen::Vector2d>> found = DetectBoard(blank, AcceptanceBoard());
  ASSERT_FALSE(found.ok());
  EXPECT_EQ(found.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(found.status().message(), "chessboard 9x6 not found");
}

// The acceptance test of issue 4, on images through the real renderer. One test case, because
// rendering 24 full 1280x1024 images is the expensive part and ctest runs each case in its own
// process: the images are rendered once and every check runs on them.
TEST(RigCalibrationRenderedTest, PaperRigFromTwelveRenderedStereoPairs) {
  constexpr int kNumPairs = 12;
  const StereoRig gt = PaperRig();
  const BoardSpec board = AcceptanceBoard();
  RenderOptions options;
  options.blur_sigma_px = 0.7;
  options.read_noise_dn = 2.0;
  std::mt19937_64 rng(20150601);
  const std::vector<Rigid3> gt_left_from_board = BoardPoses(gt, board, kNumPairs, rng);
  const fs::path dir =
      fs::temp_directory_path() / ("tcpcal_rig_calibration_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "left");
  fs::create_directories(dir / "right");
  std::vector<fs::path> left_files, right_files;
  const std::vector<StereoBoardImages> images =
      RenderStereoBoardViews(gt, SimBoard(board), gt_left_from_board, options, 0.0, rng);
  for (int i = 0; i < kNumPairs; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%02d.png", i + 1);
    left_files.push_back(dir / "left" / (std::string("left") + name));
    right_files.push_back(dir / "right" / (std::string("right") + name));
    WritePng(left_files.back(), images[i].left);
    WritePng(right_files.back(), images[i].right);
  }
  // Three bad files, each to be named: an unreadable image, a view without the board, and a
  // left image with no right partner.
  std::ofstream(dir / "left" / "left13.png") << "not a PNG";
  std::ofstream(dir / "right" / "right13.png") << "not a PNG either";
  WritePng(dir / "left" / "left14.png", cv::Mat(kImageSize, CV_8UC1, cv::Scalar(12)));
  WritePng(dir / "right" / "right14.png", cv::Mat(kImageSize, CV_8UC1, cv::Scalar(12)));
  std::vector<fs::path> all_left = left_files, all_right = right_files;
  for (const char* name : {"left13.png", "left14.png", "left15.png"}) {
    all_left.push_back(dir / "left" / name);
  }
  fs::copy_file(left_files[0], dir / "left" / "left15.png");
  all_right.push_back(dir / "right" / "right13.png");
  all_right.push_back(dir / "right" / "right14.png");

  const StereoImagePairing pairing = PairStereoImages(all_left, all_right);
  ASSERT_EQ(pairing.pairs.size(), kNumPairs + 2u);
  ASSERT_EQ(pairing.messages.size(), 2u);
  EXPECT_NE(pairing.messages[1].find("left15.png: no right image"), std::string::npos);
  const StereoBoardDetections detections = DetectStereoBoards(pairing.pairs, board);
  ASSERT_EQ(detections.views.size(), static_cast<size_t>(kNumPairs));
  EXPECT_EQ(detections.left_size, kImageSize);
  EXPECT_EQ(detections.right_size, kImageSize);
  ASSERT_EQ(detections.messages.size(), 4u);
  EXPECT_NE(detections.messages[0].find("left13.png: unreadable image"), std::string::npos);
  EXPECT_NE(detections.messages[1].find("right13.png: unreadable image"), std::string::npos);
  EXPECT_NE(detections.messages[2].find("left14.png: chessboard 9x6 not found"), std::string::npos);
  EXPECT_NE(detections.messages[3].find("right14.png: chessboard 9x6 not found"),
            std::string::npos);

  // The detected corners against the true projections: sub-pixel, and in the object points'
  // order up to OpenCV's 180-degree ambiguity, which must be the same in both cameras.
  const std::vector<Eigen::Vector3d> object_points = board.ObjectPoints();
  double sum_sq = 0.0, worst = 0.0;
  int count = 0;
  for (int i = 0; i < kNumPairs; ++i) {
    const StereoBoardView& view = detections.views[i];
    EXPECT_EQ(view.name,
              left_files[i].filename().string() + "|" + right_files[i].filename().string());
    const Rigid3 right_from_board = gt.right_from_left * gt_left_from_board[i];
    bool reversed[2];
    for (int camera = 0; camera < 2; ++camera) {
      const Camera& cam = camera == 0 ? gt.left : gt.right;
      const Rigid3& cam_from_board = camera == 0 ? gt_left_from_board[i] : right_from_board;
      const std::vector<Eigen::Vector2d>& detected = camera == 0 ? view.left_px : view.right_px;
      const Eigen::Vector2d gt_first = *cam.Project(cam_from_board * object_points.front());
      reversed[camera] = (detected.front() - gt_first).norm() > 5.0;
      for (size_t j = 0; j < object_points.size(); ++j) {
        const size_t k = reversed[camera] ? object_points.size() - 1 - j : j;
        const double e = (detected[k] - *cam.Project(cam_from_board * object_points[j])).norm();
        sum_sq += e * e;
        worst = std::max(worst, e);
        ++count;
      }
    }
    EXPECT_EQ(reversed[0], reversed[1]) << view.name;
  }
  const double corner_rms = std::sqrt(sum_sq / count);
  std::printf("corner error against truth: RMS %.4f px, max %.4f px\n", corner_rms, worst);
  EXPECT_LT(corner_rms, 0.05);
  EXPECT_LT(worst, 0.2);

  const StatusOr<RigCalibrationSummary> result =
      CalibrateRig(detections.views, board, detections.left_size, detections.right_size);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  const RigCalibrationSummary& summary = *result;
  std::printf("%s", summary.FullReport().c_str());
  EXPECT_EQ(summary.num_views_used, kNumPairs);
  EXPECT_TRUE(summary.DroppedViews().empty());

  // Acceptance (issue 4): focal lengths within 0.05 %, principal points within 1 px, baseline
  // within 0.05 mm of the truth.
  const StereoRig& rig = summary.rig;
  for (const auto& [camera, gt_camera] :
       {std::pair{rig.left, gt.left}, std::pair{rig.right, gt.right}}) {
    EXPECT_NEAR(camera.fx / gt_camera.fx, 1.0, 5e-4);
    EXPECT_NEAR(camera.fy / gt_camera.fy, 1.0, 5e-4);
    EXPECT_NEAR(camera.cx, gt_camera.cx, 1.0);
    EXPECT_NEAR(camera.cy, gt_camera.cy, 1.0);
    EXPECT_EQ(camera.width, 1280);
    EXPECT_EQ(camera.height, 1024);
  }
  EXPECT_NEAR(summary.baseline_mm, gt.right_from_left.translation.norm(), 0.05);
  // ...and every parameter within 3 of its reported sigma.
  const Eigen::Matrix<double, 24, 1> error = ErrorVector(summary, gt);
  const Eigen::Matrix<double, 24, 1> sigma = summary.covariance.diagonal().cwiseSqrt();
  for (int k = 0; k < 24; ++k) {
    if (k == 8 || k == 17) {
      EXPECT_EQ(sigma[k], 0.0);  // k3, held at 0
      continue;
    }
    EXPECT_GT(sigma[k], 0.0) << "parameter " << k;
    EXPECT_LT(std::abs(error[k]), 3.0 * sigma[k]) << "parameter " << k;
  }
  EXPECT_LT(std::abs(summary.baseline_mm - gt.right_from_left.translation.norm()),
            3.0 * summary.baseline_sigma_mm);
  EXPECT_LT(summary.rms_px, 0.05);
  EXPECT_LT(summary.epipolar_rms_px, 0.05);

  // The rig file: OpenCV FileStorage reads it with the keys of OpenCV's stereo_calib sample.
  const fs::path rig_path = dir / "rig.yaml";
  SaveStereoRig(rig, rig_path);
  cv::FileStorage file(rig_path.string(), cv::FileStorage::READ);
  ASSERT_TRUE(file.isOpened());
  cv::Mat m1, d1, m2, d2, r, t;
  file["M1"] >> m1;
  file["D1"] >> d1;
  file["M2"] >> m2;
  file["D2"] >> d2;
  file["R"] >> r;
  file["T"] >> t;
  ASSERT_EQ(m1.size(), cv::Size(3, 3));
  ASSERT_EQ(d2.total(), 5u);
  ASSERT_EQ(r.size(), cv::Size(3, 3));
  ASSERT_EQ(t.total(), 3u);
  EXPECT_DOUBLE_EQ(m1.at<double>(0, 0), rig.left.fx);
  EXPECT_DOUBLE_EQ(m2.at<double>(1, 2), rig.right.cy);
  EXPECT_DOUBLE_EQ(d1.at<double>(1), rig.left.dist[1]);
  EXPECT_DOUBLE_EQ(d2.at<double>(3), rig.right.dist[3]);
  EXPECT_NEAR(r.at<double>(0, 2), rig.right_from_left.RotationMatrix()(0, 2), 1e-15);
  EXPECT_DOUBLE_EQ(t.at<double>(0), rig.right_from_left.translation.x());
  EXPECT_EQ(static_cast<int>(file["image_width"]), 1280);
  EXPECT_EQ(static_cast<int>(file["image_height"]), 1024);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tcpcal
