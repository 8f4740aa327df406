#include "tcpcal/vision/target_detector.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/sim/renderer.h"
#include "tcpcal/sim/testing/cluttered_view.h"
#include "tcpcal/util/units.h"
#include "tcpcal/vision/circle_pose.h"

namespace tcpcal {
namespace {

// The acceptance conditions of the detector (issue 4): the paper-2015 camera, a 6 mm disk at
// ~165 mm (~86 px across), 0.7 px defocus blur, 2 DN read noise.
constexpr double kDiskDiameterMm = 6.0;
constexpr double kDistanceMm = 165.0;

Camera PaperCamera(bool with_distortion) {
  Camera camera = StereoRigPreset("paper-2015")->left;
  if (!with_distortion) camera.dist.setZero();
  return camera;
}

RenderOptions AcceptanceRender(bool dark = false) {
  RenderOptions options;
  options.blur_sigma_px = 0.7;
  options.read_noise_dn = 2.0;
  if (dark) std::swap(options.background_dn, options.foreground_dn);
  return options;
}

TargetInCamera DiskView(const Eigen::Vector3d& center_in_cam, const Eigen::Vector3d& normal_in_cam,
                        TargetType type = TargetType::kDisk, double diameter_mm = kDiskDiameterMm) {
  TargetInCamera view;
  view.target.type = type;
  view.target.diameter_mm = diameter_mm;
  view.camera_from_tool =
      Rigid3(RotationBetween(Eigen::Vector3d::UnitZ(), normal_in_cam), center_in_cam);
  return view;
}

// The window of `camera`'s image of side 2 * half_px around a point: the same camera with
// its principal point moved renders exactly that window of the full image (distortion acts on
// normalised coordinates), which keeps the tests fast.
Camera WindowAround(const Camera& camera, const Eigen::Vector3d& center_in_cam, int half_px = 90) {
  const Eigen::Vector2d uv = *camera.Project(center_in_cam);
  Camera window = camera;
  window.width = window.height = 2 * half_px;
  window.cx -= std::floor(uv.x()) - half_px;
  window.cy -= std::floor(uv.y()) - half_px;
  return window;
}

struct Errors {
  double raw_rms_px = 0.0;        // ellipse centre vs projection of the true centre
  double corrected_rms_px = 0.0;  // bias-corrected centre vs the same
};

double Rms(const std::vector<double>& e) {
  double s = 0.0;
  for (double x : e) s += x * x;
  return std::sqrt(s / e.size());
}

// Renders `trials` seeded images of a disk at tilt_deg, in random positions up to
// lateral_mm off the axis, detects it, corrects it with the true normal perturbed by ~5 deg
// (what a robot-reported tool orientation gives), and returns the RMS errors.
Errors DiskErrors(const Camera& full_camera, bool pass_camera, double tilt_deg, double lateral_mm,
                  int trials, uint64_t seed, bool dark = false) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  TargetDetectorOptions options;
  if (dark) options.polarity = TargetPolarity::kDark;
  std::vector<double> raw, corrected;
  for (int i = 0; i < trials; ++i) {
    const Eigen::Vector3d c(lateral_mm * u(rng), 0.8 * lateral_mm * u(rng),
                            kDistanceMm + 5.0 * u(rng));
    // Fronto-parallel at tilt 0 (normal -z: the disk plane parallel to the image plane).
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), 0.0).normalized();
    const Eigen::Vector3d n =
        Eigen::AngleAxisd(tilt_deg * kDegToRad, axis) * -Eigen::Vector3d::UnitZ();
    const Camera camera = WindowAround(full_camera, c);
    const cv::Mat image = RenderMarkers(camera, {DiskView(c, n)}, AcceptanceRender(dark), rng);
    const StatusOr<CircularTarget> t =
        DetectCircularTarget(image, pass_camera ? &camera : nullptr, options);
    EXPECT_TRUE(t.ok()) << t.status().ToString();
    if (!t.ok()) continue;
    const Eigen::Vector2d gt_uv = *camera.Project(c);
    raw.push_back((t->center_px - gt_uv).norm());
    if (pass_camera) {
      const auto poses =
          DiskPosesFromConic(NormalizedConic(t->conic, camera), 0.5 * kDiskDiameterMm);
      EXPECT_TRUE(poses.ok()) << poses.status().ToString();
      if (!poses.ok()) continue;
      const Eigen::Vector3d approx_n =
          Eigen::AngleAxisd(5.0 * kDegToRad, Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()) *
          n;
      const DiskPoseCandidate& pose = (*poses)[ChooseDiskPoseByNormal(*poses, approx_n)];
      corrected.push_back((PixelFromNormalized(camera, pose.center_xn) - gt_uv).norm());
    }
  }
  Errors e;
  e.raw_rms_px = Rms(raw);
  if (!corrected.empty()) e.corrected_rms_px = Rms(corrected);
  return e;
}

TEST(TargetDetectorTest, FrontoParallelDiskWithoutDistortion) {
  const Errors e = DiskErrors(PaperCamera(false), false, 0.0, 25.0, 20, 1);
  RecordProperty("raw_rms_px", std::to_string(e.raw_rms_px));
  EXPECT_LE(e.raw_rms_px, 0.02);
}

TEST(TargetDetectorTest, FrontoParallelDiskThroughThePapersLens) {
  // Off-axis by up to 35 mm (~500 px), where distortion moves the blob's centroid by ~0.03 px.
  const Camera camera = PaperCamera(true);
  const Errors e = DiskErrors(camera, true, 0.0, 35.0, 16, 2);
  EXPECT_LE(e.raw_rms_px, 0.03);
  EXPECT_LE(e.corrected_rms_px, 0.03);
}

TEST(TargetDetectorTest, TiltedDiskBiasIsCorrected) {
  const Camera camera = PaperCamera(true);
  for (double tilt_deg : {30.0, 50.0}) {
    const Errors e = DiskErrors(camera, true, tilt_deg, 20.0, 12, 3);
    // The raw centre is off by the perspective bias (~0.34 px at 30 deg, ~0.38 px at 50 deg);
    // the correction removes it.
    EXPECT_GE(e.raw_rms_px, 0.25) << tilt_deg;
    EXPECT_LE(e.corrected_rms_px, 0.03) << tilt_deg;
  }
}

TEST(TargetDetectorTest, DarkOnLightIsTheSameDetector) {
  const Camera camera = PaperCamera(true);
  const Errors e = DiskErrors(camera, true, 30.0, 20.0, 12, 4, /*dark=*/true);
  EXPECT_GE(e.raw_rms_px, 0.25);
  EXPECT_LE(e.corrected_rms_px, 0.03);
}

TEST(TargetDetectorTest, SphereCentreIsCorrected) {
  // The paper's 10 mm round tip, off-axis, where its outline's centre is ~0.3-0.5 px outwards.
  const Camera full_camera = PaperCamera(true);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> raw, corrected;
  TargetDetectorOptions options;
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector3d c(30.0 + 5.0 * u(rng), 20.0 * u(rng), kDistanceMm + 5.0 * u(rng));
    const Camera camera = WindowAround(full_camera, c, 120);
    const cv::Mat image =
        RenderMarkers(camera, {DiskView(c, -Eigen::Vector3d::UnitZ(), TargetType::kSphere, 10.0)},
                      AcceptanceRender(), rng);
    const StatusOr<CircularTarget> t = DetectCircularTarget(image, &camera, options);
    ASSERT_TRUE(t.ok()) << t.status().ToString();
    const StatusOr<SphereCentre> s = SphereCentreFromConic(NormalizedConic(t->conic, camera), 5.0);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    const Eigen::Vector2d gt_uv = *camera.Project(c);
    raw.push_back((t->center_px - gt_uv).norm());
    corrected.push_back((PixelFromNormalized(camera, s->center_xn) - gt_uv).norm());
    // The distance from the cone's half-angle, to a fraction of a millimetre.
    EXPECT_NEAR(s->center_in_cam->norm(), c.norm(), 0.5);
  }
  EXPECT_GE(Rms(raw), 0.2);
  EXPECT_LE(Rms(corrected), 0.03);
}

TEST(TargetDetectorTest, ReportedCentreSigmaMatchesTheSpread) {
  // One pose, many noise draws: the reported centre sigma against the empirical spread. Edge
  // points share pixels, so the i.i.d. covariance is optimistic; it must stay within 2x.
  const Eigen::Vector3d c(3.0, -2.0, kDistanceMm);
  const Camera camera = WindowAround(PaperCamera(false), c);
  std::mt19937_64 rng(6);
  TargetDetectorOptions options;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> centres;
  double reported_var = 0.0;
  const int trials = 20;
  for (int i = 0; i < trials; ++i) {
    const cv::Mat image =
        RenderMarkers(camera, {DiskView(c, -Eigen::Vector3d::UnitZ())}, AcceptanceRender(), rng);
    const StatusOr<CircularTarget> t = DetectCircularTarget(image, nullptr, options);
    ASSERT_TRUE(t.ok()) << t.status().ToString();
    centres.push_back(t->center_px);
    mean += t->center_px / trials;
    reported_var += t->center_covariance_px2.trace() / trials;
    EXPECT_GT(t->quality.num_edge_points, 200);
    EXPECT_NEAR(t->quality.contrast_dn, 218.0, 10.0);
    EXPECT_LT(t->quality.edge_rms_px, 0.1);
  }
  double empirical_var = 0.0;
  for (const auto& x : centres) empirical_var += (x - mean).squaredNorm() / (trials - 1);
  RecordProperty("empirical_sigma_px", std::to_string(std::sqrt(empirical_var)));
  RecordProperty("reported_sigma_px", std::to_string(std::sqrt(reported_var)));
  EXPECT_GT(std::sqrt(reported_var), 0.5 * std::sqrt(empirical_var));
  EXPECT_LT(std::sqrt(reported_var), 2.0 * std::sqrt(empirical_var));
}

// Status outcomes on small drawn images: fast, and each checks the message a user sees.
cv::Mat Background(int w = 320, int h = 240) { return cv::Mat(h, w, CV_8UC1, cv::Scalar(20)); }

void DrawDisk(cv::Mat& img, double u, double v, double radius, int dn = 220) {
  // Anti-aliased drawing with 4 fractional bits: good enough for status tests.
  cv::circle(img, cv::Point(std::lround(u * 16), std::lround(v * 16)),
             static_cast<int>(std::lround(radius * 16)), cv::Scalar(dn), cv::FILLED, cv::LINE_AA,
             4);
}

TEST(TargetDetectorTest, NoTarget) {
  const StatusOr<CircularTarget> t = DetectCircularTarget(Background(), nullptr, {});
  EXPECT_EQ(t.status().code(), StatusCode::kNotFound);
  EXPECT_NE(t.status().message().find("no target"), std::string::npos) << t.status().message();
}

TEST(TargetDetectorTest, TwoTargetsAreNamedOrPickedByExpectation) {
  cv::Mat img = Background();
  DrawDisk(img, 80.3, 100.6, 20);
  DrawDisk(img, 220.5, 130.2, 15);
  const StatusOr<CircularTarget> t = DetectCircularTarget(img, nullptr, {});
  ASSERT_EQ(t.status().code(), StatusCode::kFailedCheck);
  EXPECT_NE(t.status().message().find("2 targets"), std::string::npos) << t.status().message();
  EXPECT_NE(t.status().message().find("(80.3, 100.6)"), std::string::npos) << t.status().message();
  EXPECT_NE(t.status().message().find("(220.5, 130.2)"), std::string::npos) << t.status().message();

  const StatusOr<std::vector<CircularTarget>> all = DetectCircularTargets(img, nullptr, {});
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), 2u);
  EXPECT_GT((*all)[0].ellipse.semi_major, (*all)[1].ellipse.semi_major);  // largest first

  TargetDetectorOptions by_position;
  by_position.expected_center_px = Eigen::Vector2d(210, 120);
  const StatusOr<CircularTarget> picked = DetectCircularTarget(img, nullptr, by_position);
  ASSERT_TRUE(picked.ok());
  EXPECT_LT((picked->center_px - Eigen::Vector2d(220.5, 130.2)).norm(), 0.1);

  TargetDetectorOptions by_size;
  by_size.expected_diameter_px = 40.0;
  const StatusOr<CircularTarget> big = DetectCircularTarget(img, nullptr, by_size);
  ASSERT_TRUE(big.ok());
  EXPECT_LT((big->center_px - Eigen::Vector2d(80.3, 100.6)).norm(), 0.1);

  TargetDetectorOptions roi;
  roi.roi = cv::Rect(170, 80, 100, 100);
  const StatusOr<CircularTarget> in_roi = DetectCircularTarget(img, nullptr, roi);
  ASSERT_TRUE(in_roi.ok());
  EXPECT_LT((in_roi->center_px - Eigen::Vector2d(220.5, 130.2)).norm(), 0.1);
}

// The two stages apart: the first lists the candidates unrefined with their coarse ellipses;
// refining all of them is SearchCircularTargets, bit for bit; a screened one is not refined and
// keeps the caller's reason; when all are screened, the first reason is the status.
TEST(TargetDetectorTest, TheTwoStagesApartAreTheSearchAndScreenedCandidatesKeepTheirReason) {
  cv::Mat img = Background();
  DrawDisk(img, 80.3, 100.6, 20);
  DrawDisk(img, 220.5, 130.2, 15);
  const TargetCandidateSearch stages(img, nullptr, {});
  ASSERT_TRUE(stages.status().ok());
  ASSERT_EQ(stages.candidates().size(), 2u);
  for (const TargetCandidate& c : stages.candidates()) {
    EXPECT_EQ(c.verdict, CandidateVerdict::kAccepted);
    EXPECT_EQ(c.target, -1);  // not refined yet
  }
  EXPECT_NEAR(stages.candidates()[0].center_px.x(), 80.3, 0.5);
  EXPECT_NEAR(stages.candidates()[0].major_px, 40.0, 1.5);

  const TargetSearch all = stages.Refine();
  const TargetSearch search = SearchCircularTargets(img, nullptr, {});
  ASSERT_EQ(all.targets.size(), 2u);
  ASSERT_EQ(search.targets.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(all.targets[k].center_px, search.targets[k].center_px);
    EXPECT_EQ(all.targets[k].center_covariance_px2, search.targets[k].center_covariance_px2);
    EXPECT_EQ(all.candidates[k].target, search.candidates[k].target);
  }

  const TargetSearch one = stages.Refine({"", "the small one: not refined"});
  ASSERT_TRUE(one.status.ok());
  ASSERT_EQ(one.targets.size(), 1u);
  EXPECT_EQ(one.targets[0].center_px, search.targets[0].center_px);
  EXPECT_EQ(one.candidates[1].verdict, CandidateVerdict::kScreened);
  EXPECT_EQ(one.candidates[1].reason, "the small one: not refined");
  EXPECT_STREQ(CandidateVerdictName(one.candidates[1].verdict), "screened");

  const TargetSearch none = stages.Refine({"first: not refined", "second: not refined"});
  EXPECT_TRUE(none.targets.empty());
  EXPECT_EQ(none.status.code(), StatusCode::kNotFound);
  EXPECT_NE(none.status.message().find("first: not refined"), std::string::npos)
      << none.status.message();
}

TEST(TargetDetectorTest, TargetTouchingTheBorder) {
  cv::Mat img = Background();
  DrawDisk(img, 10.0, 120.0, 20);
  const StatusOr<CircularTarget> t = DetectCircularTarget(img, nullptr, {});
  EXPECT_EQ(t.status().code(), StatusCode::kOutOfRange);
  EXPECT_NE(t.status().message().find("image border"), std::string::npos) << t.status().message();
  cv::Mat inside = Background();
  DrawDisk(inside, 100.0, 120.0, 20);
  TargetDetectorOptions roi;
  roi.roi = cv::Rect(100, 60, 100, 100);  // cuts the disk in half
  const StatusOr<CircularTarget> cut = DetectCircularTarget(inside, nullptr, roi);
  EXPECT_EQ(cut.status().code(), StatusCode::kOutOfRange);
  EXPECT_NE(cut.status().message().find("ROI border"), std::string::npos) << cut.status().message();
}

TEST(TargetDetectorTest, SaturatedTarget) {
  cv::Mat img = Background();
  DrawDisk(img, 160.0, 120.0, 25, 255);
  const StatusOr<CircularTarget> t = DetectCircularTarget(img, nullptr, {});
  EXPECT_EQ(t.status().code(), StatusCode::kFailedCheck);
  EXPECT_NE(t.status().message().find("saturated"), std::string::npos) << t.status().message();
}

TEST(TargetDetectorTest, TooSmallTarget) {
  cv::Mat img = Background();
  DrawDisk(img, 160.0, 120.0, 3.0);  // 6 px across
  const StatusOr<CircularTarget> t = DetectCircularTarget(img, nullptr, {});
  EXPECT_EQ(t.status().code(), StatusCode::kFailedCheck);
  EXPECT_NE(t.status().message().find("too small"), std::string::npos) << t.status().message();
  // 10 px across passes.
  cv::Mat ok_img = Background();
  DrawDisk(ok_img, 160.0, 120.0, 5.0);
  EXPECT_TRUE(DetectCircularTarget(ok_img, nullptr, {}).ok());
}

TEST(TargetDetectorTest, AdaptiveThresholdUnderUnevenLight) {
  // A background ramp from 20 to 160 DN: Otsu splits the ramp, the adaptive threshold does not.
  cv::Mat img(240, 320, CV_8UC1);
  for (int v = 0; v < img.rows; ++v) {
    for (int u = 0; u < img.cols; ++u) img.at<uchar>(v, u) = static_cast<uchar>(20 + 140 * u / 319);
  }
  DrawDisk(img, 250.4, 110.7, 15, 250);
  TargetDetectorOptions options;
  options.threshold = ThresholdMethod::kAdaptive;
  options.adaptive_block_px = 61;
  options.adaptive_offset_dn = 30.0;
  const StatusOr<CircularTarget> t = DetectCircularTarget(img, nullptr, options);
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_LT((t->center_px - Eigen::Vector2d(250.4, 110.7)).norm(), 0.1);
}

// A 6 mm disk on a dark plate with four screws in front of textured clutter (the cell a new
// user's first images show): the outermost blob is the background, the disk a blob inside the
// plate's hole in it. Only nested candidates see the disk; its centre is the clean render's.
TEST(TargetDetectorTest, DiskOnAPlateInsideClutterIsACandidate) {
  const Camera full = PaperCamera(/*with_distortion=*/true);
  const Eigen::Vector3d c(12.0, -8.0, kDistanceMm);
  const Eigen::Vector3d n = TiltedNormal(c, 20.0 * kDegToRad);
  const Camera camera = WindowAround(full, c, 200);
  const TargetInCamera view = DiskView(c, n);
  ToolTarget disk = view.target;
  int screws = 0;
  double worst_px = 0.0;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    const cv::Mat image =
        tcpcal::testing::RenderClutteredView(camera, view.camera_from_tool, {disk}, {}, seed);
    // A bright background all round the plate: the plate is a hole in one big blob.
    tcpcal::testing::ClutteredView bright;
    bright.background_mean_dn = 150.0;
    bright.background_contrast_dn = 15.0;
    bright.round_parts = 0;
    const cv::Mat bright_image =
        tcpcal::testing::RenderClutteredView(camera, view.camera_from_tool, {disk}, bright, seed);
    TargetDetectorOptions outer_only;
    outer_only.nested_blobs = false;
    outer_only.threshold_levels = 1;  // the detector before nesting and levels
    const TargetSearch old_way = SearchCircularTargets(bright_image, &camera, outer_only);
    const TargetSearch nested = SearchCircularTargets(bright_image, &camera, {});
    ASSERT_TRUE(nested.status.ok()) << nested.status.ToString();
    EXPECT_LT((nested.targets.front().center_px - *camera.Project(c)).norm(), 1.0);
    for (const TargetCandidate& k : old_way.candidates) {
      EXPECT_FALSE(k.verdict == CandidateVerdict::kAccepted &&
                   (k.center_px - *camera.Project(c)).norm() < 2.0)
          << "seed " << seed << ": the outermost blobs alone should not see the disk";
    }
    const TargetSearch search = SearchCircularTargets(image, &camera, {});
    ASSERT_TRUE(search.status.ok()) << search.status.ToString();
    // Every candidate has a verdict; a rejected one says why in a line naming it.
    int accepted = 0;
    for (const TargetCandidate& k : search.candidates) {
      if (k.verdict == CandidateVerdict::kAccepted) {
        ++accepted;
        ASSERT_GE(k.target, 0);
        EXPECT_TRUE(k.reason.empty());
      } else {
        EXPECT_NE(k.reason.find("candidate at"), std::string::npos) << k.reason;
      }
    }
    EXPECT_EQ(accepted, static_cast<int>(search.targets.size()));
    // The disk is the largest accepted; the screws (2.5 mm, ~36 px) are accepted too: telling
    // them apart is identification's job (stereo_target_measurement.h), not the detector's.
    const CircularTarget& found = search.targets.front();
    std::mt19937_64 rng(seed);
    const cv::Mat clean_image = RenderMarkers(camera, {view}, AcceptanceRender(), rng);
    const StatusOr<CircularTarget> clean = DetectCircularTarget(clean_image, &camera, {});
    ASSERT_TRUE(clean.ok());
    worst_px = std::max(worst_px, (found.center_px - clean->center_px).norm());
    for (const CircularTarget& t : search.targets) {
      if (2.0 * t.ellipse.semi_major < 50.0) ++screws;
    }
    EXPECT_GT(found.quality.edge_width_px, 1.0);  // 0.7 px blur: ~2 px
    EXPECT_LT(found.quality.edge_width_px, 3.0);
  }
  EXPECT_LT(worst_px, 0.05);  // two noise draws: ~0.01 px each
  EXPECT_GE(screws, 8);       // most of the 16 screw heads
}

// A bright disk overlapping a less bright part: one blob at the first Otsu level, two at the
// second, which is traced in the box of the first level's blob only (it covers a small part of
// the image). The disk is found there, whole, at its true centre.
TEST(TargetDetectorTest, DiskMergedAtTheFirstLevelIsFoundAtTheSecond) {
  constexpr int kScale = 8;  // rendered at 8x and averaged down: exact area coverage
  const Eigen::Vector2d centre_px(230.3, 150.6);
  const double radius_px = 25.0;
  cv::Mat fine(300 * kScale, 400 * kScale, CV_8UC1, cv::Scalar(20));
  cv::rectangle(fine, cv::Rect(100 * kScale, 100 * kScale, 120 * kScale, 100 * kScale),
                cv::Scalar(120), cv::FILLED);
  // Pixel centres are integers: coarse x is fine (x + 0.5) kScale - 0.5.
  cv::circle(fine,
             cv::Point(static_cast<int>(std::lround(((centre_px.x() + 0.5) * kScale - 0.5) * 16)),
                       static_cast<int>(std::lround(((centre_px.y() + 0.5) * kScale - 0.5) * 16))),
             static_cast<int>(std::lround(radius_px * kScale * 16)), cv::Scalar(230), cv::FILLED,
             cv::LINE_8, 4);
  cv::Mat image;
  cv::resize(fine, image, cv::Size(400, 300), 0, 0, cv::INTER_AREA);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 0.7);

  TargetDetectorOptions one_level;
  one_level.threshold_levels = 1;
  const TargetSearch first = SearchCircularTargets(image, nullptr, one_level);
  EXPECT_TRUE(first.targets.empty()) << "the first level alone sees one merged blob";
  const TargetSearch both = SearchCircularTargets(image, nullptr, {});
  ASSERT_EQ(both.targets.size(), 1u) << both.status.ToString();
  EXPECT_LT((both.targets[0].center_px - centre_px).norm(), 0.05);
  EXPECT_NEAR(both.targets[0].ellipse.semi_major, radius_px, 0.1);
}

}  // namespace
}  // namespace tcpcal
