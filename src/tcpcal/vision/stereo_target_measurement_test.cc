#include "tcpcal/vision/stereo_target_measurement.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/sim/testing/cluttered_view.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// A stereo pair of windows (half_px around the first target in each camera) of the paper's rig
// looking at the tool in a cluttered cell: the cameras with their principal points moved render
// exactly those windows of the full images, which keeps the tests fast.
struct ClutteredPair {
  StereoRig rig;
  cv::Mat left, right;
  Eigen::Vector2d gt_left_px, gt_right_px;  // the first target's true centre in each window
  std::vector<Eigen::Vector2d> gt_left_all, gt_right_all;
};

Camera Window(const Camera& camera, const Eigen::Vector2d& uv, int half_px) {
  Camera w = camera;
  w.width = w.height = 2 * half_px;
  w.cx -= std::floor(uv.x()) - half_px;
  w.cy -= std::floor(uv.y()) - half_px;
  return w;
}

// The tool frame: origin 165 mm in front of the rig where the optical axes pass closest,
// z towards the two cameras (their bisector) turned by tilt_deg about x.
Rigid3 SensorFromTool(const StereoRig& rig, double tilt_deg, const Eigen::Vector3d& shift_mm) {
  const Eigen::Vector3d right_centre = rig.right_from_left.Inverse().translation;
  const Eigen::Vector3d p(0.5 * right_centre.x(), 0.0, 165.0);
  const Eigen::Vector3d to_cameras =
      ((-p).normalized() + (right_centre - p).normalized()).normalized();
  const Eigen::Quaterniond q =
      RotationBetween(Eigen::Vector3d::UnitZ(), to_cameras) *
      Eigen::Quaterniond(Eigen::AngleAxisd(tilt_deg * kDegToRad, Eigen::Vector3d::UnitX()));
  return Rigid3(q, p + shift_mm);
}

ClutteredPair RenderPair(const std::vector<ToolTarget>& targets, const Rigid3& sensor_from_tool,
                         const tcpcal::testing::ClutteredView& scene, uint64_t seed,
                         int half_px = 230) {
  const StereoRig full = *StereoRigPreset("paper-2015");
  Eigen::Vector3d p_left = Eigen::Vector3d::Zero();  // the targets' centroid
  for (const ToolTarget& t : targets) p_left += sensor_from_tool * t.p_in_tool / targets.size();
  const Eigen::Vector3d p_right = full.right_from_left * p_left;
  ClutteredPair pair;
  pair.rig = full;
  pair.rig.left = Window(full.left, *full.left.Project(p_left), half_px);
  pair.rig.right = Window(full.right, *full.right.Project(p_right), half_px);
  const Rigid3 right_from_tool = full.right_from_left * sensor_from_tool;
  pair.left =
      tcpcal::testing::RenderClutteredView(pair.rig.left, sensor_from_tool, targets, scene, seed);
  pair.right = tcpcal::testing::RenderClutteredView(pair.rig.right, right_from_tool, targets, scene,
                                                    seed + 1000);
  for (const ToolTarget& t : targets) {
    pair.gt_left_all.push_back(*pair.rig.left.Project(sensor_from_tool * t.p_in_tool));
    pair.gt_right_all.push_back(*pair.rig.right.Project(right_from_tool * t.p_in_tool));
  }
  pair.gt_left_px = pair.gt_left_all[0];
  pair.gt_right_px = pair.gt_right_all[0];
  return pair;
}

// The 6 mm disk among four 2.5 mm screw heads on its plate, round parts and glints: the screws
// are accepted by the detector and refused by their 3-D size; the disk is chosen by it.
TEST(StereoTargetMeasurementTest, TheDiskIsChosenAmongScrewsByItsMetricSize) {
  const ToolTarget disk;  // "tip", 6 mm disk at the TCP
  int metric = 0;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(seed);
    const Rigid3 sensor_from_tool =
        SensorFromTool(*StereoRigPreset("paper-2015"), 10.0 * seed, Eigen::Vector3d(0, 0, 0));
    const ClutteredPair pair = RenderPair({disk}, sensor_from_tool, {}, seed);
    const StereoTargetMeasurement m =
        MeasureStereoTargets(pair.left, pair.right, pair.rig, {disk}, {}, "o03.png");
    ASSERT_TRUE(m.used()) << m.skip_reason;
    const TargetDetection& t = m.targets[0];
    EXPECT_LT((t.left.center_px - pair.gt_left_px).norm(), 0.1);
    EXPECT_LT((t.right.center_px - pair.gt_right_px).norm(), 0.1);
    EXPECT_GT(t.left.num_accepted, 1);  // screws too
    EXPECT_GE(t.left.num_candidates, t.left.num_accepted);
    EXPECT_TRUE(Contains(t.left.identification, "left/o03.png: ")) << t.left.identification;
    EXPECT_TRUE(Contains(t.left.identification, "mm across (declared 6.0 mm)"))
        << t.left.identification;
    EXPECT_TRUE(Contains(t.left.identification, "1 accepted (tip)")) << t.left.identification;
    EXPECT_TRUE(t.evidence == IdentificationEvidence::kMetricSize ||
                t.evidence == IdentificationEvidence::kStereo)
        << IdentificationEvidenceName(t.evidence) << ": " << t.evidence_text;
    metric += t.evidence == IdentificationEvidence::kMetricSize;
    EXPECT_LT(std::abs(t.epipolar_px), 3.0 * t.epipolar_sigma_px + 1.0);
    EXPECT_NEAR(t.measured_diameter_mm, 6.0, 0.3);
    // The report's crop holds the screws of the plate beside the disk, and every target-like
    // candidate but the disk says why it is not the disk.
    const cv::Rect crop(t.left.crop_origin, t.left.crop.size());
    int others_in_crop = 0;
    for (const TargetCandidate& c : t.left.candidates) {
      const bool target_like =
          c.verdict == CandidateVerdict::kAccepted || c.verdict == CandidateVerdict::kScreened;
      if (!target_like || (c.center_px - t.left.raw_center_px).norm() < 1.0) continue;
      EXPECT_FALSE(c.reason.empty());
      if (c.verdict == CandidateVerdict::kAccepted) {
        EXPECT_TRUE(c.reason.starts_with("refused by identification: ")) << c.reason;
      }
      others_in_crop +=
          crop.contains(cv::Point(std::lround(c.center_px.x()), std::lround(c.center_px.y())));
    }
    EXPECT_GE(others_in_crop, 4) << crop;
  }
  EXPECT_GE(metric, 1);  // the screws do lie on epipolar lines of each other
}

// The stereo screen only saves time: with it and without it, the same targets are chosen at the
// same centres, while the screws (2.5 mm beside a 6 mm disk) are not refined.
TEST(StereoTargetMeasurementTest, TheStereoScreenChangesNoChoiceAndSkipsTheScrews) {
  const std::vector<ToolTarget> three = ThreeDiskToolTargets();
  int screened_screws = 0;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE(seed);
    const std::vector<ToolTarget> targets =
        seed <= 4 ? std::vector<ToolTarget>{ToolTarget{}} : three;
    const Rigid3 sensor_from_tool = SensorFromTool(*StereoRigPreset("paper-2015"), 7.0 * seed,
                                                   Eigen::Vector3d(seed - 3.0, 0.0, 0.0));
    const ClutteredPair pair =
        RenderPair(targets, sensor_from_tool, {}, 40 + seed, targets.size() == 1 ? 230 : 420);
    StereoTargetOptions off;
    off.screen_candidates = false;
    const StereoTargetMeasurement with =
        MeasureStereoTargets(pair.left, pair.right, pair.rig, targets, {}, "o01.png");
    const StereoTargetMeasurement without =
        MeasureStereoTargets(pair.left, pair.right, pair.rig, targets, off, "o01.png");
    ASSERT_EQ(with.used(), without.used()) << with.skip_reason << "\n" << without.skip_reason;
    for (size_t k = 0; k < targets.size(); ++k) {
      const TargetDetection& a = with.targets[k];
      const TargetDetection& b = without.targets[k];
      ASSERT_EQ(a.used(), b.used()) << a.skip_reason << "\n" << b.skip_reason;
      EXPECT_EQ(a.left.num_candidates, b.left.num_candidates);
      EXPECT_EQ(a.left.num_accepted, b.left.num_accepted);
      if (!a.used()) continue;
      EXPECT_EQ(a.left.center_px, b.left.center_px);
      EXPECT_EQ(a.right.center_px, b.right.center_px);
      EXPECT_EQ(a.left.covariance_px2, b.left.covariance_px2);
      EXPECT_EQ(a.measured_diameter_mm, b.measured_diameter_mm);
    }
    for (const TargetCandidate& c : with.targets[0].left.candidates) {
      if (c.verdict != CandidateVerdict::kScreened) continue;
      EXPECT_TRUE(Contains(c.reason, "not refined")) << c.reason;
      screened_screws += c.major_px < 50.0 && Contains(c.reason, "mm across at its stereo");
    }
    for (const TargetCandidate& c : without.targets[0].left.candidates) {
      EXPECT_NE(c.verdict, CandidateVerdict::kScreened);
    }
  }
  EXPECT_GE(screened_screws, 20);  // four screws on the plate in each of the six views
}

// The disk hidden (printed in the plate's colour): only screws remain, and none is taken for
// it; the pair is skipped with the reason per image.
TEST(StereoTargetMeasurementTest, AHiddenDiskIsNeverReplacedByAScrew) {
  const ToolTarget disk;
  tcpcal::testing::ClutteredView scene;
  scene.target_dn = scene.plate_dn;
  const ClutteredPair pair = RenderPair(
      {disk}, SensorFromTool(*StereoRigPreset("paper-2015"), 15.0, Eigen::Vector3d::Zero()), scene,
      7);
  const StereoTargetMeasurement m =
      MeasureStereoTargets(pair.left, pair.right, pair.rig, {disk}, {}, "o05.png");
  ASSERT_FALSE(m.used());
  EXPECT_EQ(m.targets[0].evidence, IdentificationEvidence::kNone);
  EXPECT_TRUE(Contains(m.skip_reason, "no left/right pair passes")) << m.skip_reason;
  EXPECT_TRUE(Contains(m.skip_reason, "left/o05.png: ")) << m.skip_reason;
  EXPECT_TRUE(Contains(m.skip_reason, "0 accepted")) << m.skip_reason;
}

// Two identical 6 mm disks 12 mm apart on the tool, one declared: stereo, size and normals
// cannot tell them apart, so the pair is skipped as ambiguous; a prediction of where the
// declared one images (the robot's pose after a first solve) decides.
TEST(StereoTargetMeasurementTest, AnAmbiguityIsSkippedAndAPredictionResolvesIt) {
  ToolTarget twin;
  twin.id = "twin";
  twin.p_in_tool = Eigen::Vector3d(12.0, 0.0, 0.0);
  const ToolTarget disk;
  tcpcal::testing::ClutteredView scene;
  scene.plate_side_mm = 0.0;  // two disks, no plate, on a dark background
  scene.background_mean_dn = 50.0;
  scene.background_contrast_dn = 15.0;
  scene.round_parts = 0;
  const Rigid3 sensor_from_tool =
      SensorFromTool(*StereoRigPreset("paper-2015"), 20.0, Eigen::Vector3d::Zero());
  const ClutteredPair pair = RenderPair({disk, twin}, sensor_from_tool, scene, 11);
  const StereoTargetMeasurement ambiguous =
      MeasureStereoTargets(pair.left, pair.right, pair.rig, {disk}, {}, "o07.png");
  ASSERT_FALSE(ambiguous.used()) << ambiguous.targets[0].left.identification << "\n"
                                 << ambiguous.targets[0].right.identification;
  EXPECT_TRUE(Contains(ambiguous.skip_reason, "ambiguous")) << ambiguous.skip_reason;
  // Both pairs are kept for evidence from outside the images: the disk and its twin, 12 mm
  // apart in 3-D, one of them at the declared disk's image.
  const std::vector<CandidatePair>& tied = ambiguous.targets[0].tied_pairs;
  ASSERT_EQ(tied.size(), 2u);
  EXPECT_NEAR((tied[0].p_in_sensor - tied[1].p_in_sensor).norm(), 12.0, 0.5);
  const double nearest = std::min((tied[0].left_px - pair.gt_left_px).norm(),
                                  (tied[1].left_px - pair.gt_left_px).norm());
  EXPECT_LT(nearest, 1.0);

  StereoTargetOptions options;
  TargetPrediction predicted;
  predicted.target_id = "tip";
  predicted.left = PredictedImage{pair.gt_left_px + Eigen::Vector2d(3.0, -2.0),
                                  Eigen::Matrix2d::Identity() * 25.0};
  options.predictions = {predicted};
  const StereoTargetMeasurement m =
      MeasureStereoTargets(pair.left, pair.right, pair.rig, {disk}, options, "o07.png");
  ASSERT_TRUE(m.used()) << m.skip_reason;
  EXPECT_EQ(m.targets[0].evidence, IdentificationEvidence::kPrediction)
      << m.targets[0].evidence_text;
  EXPECT_LT((m.targets[0].left.center_px - pair.gt_left_px).norm(), 0.1);
  EXPECT_TRUE(Contains(m.targets[0].left.identification, "outside the predicted region"))
      << m.targets[0].left.identification;
}

// The three-disk tool in clutter: every target found, by evidence, at its true centre.
TEST(StereoTargetMeasurementTest, ThreeDisksAmongClutterAreEachIdentified) {
  const std::vector<ToolTarget> targets = ThreeDiskToolTargets();
  const Rigid3 sensor_from_tool =
      SensorFromTool(*StereoRigPreset("paper-2015"), 15.0, Eigen::Vector3d::Zero());
  const ClutteredPair pair = RenderPair(targets, sensor_from_tool, {}, 21, 420);
  const StereoTargetMeasurement m =
      MeasureStereoTargets(pair.left, pair.right, pair.rig, targets, {}, "o09.png");
  ASSERT_TRUE(m.used()) << m.skip_reason;
  for (size_t k = 0; k < targets.size(); ++k) {
    const TargetDetection& t = m.targets[k];
    SCOPED_TRACE(t.target_id);
    std::string why;
    for (const TargetCandidate& c : t.left.candidates) why += c.reason + "\n";
    ASSERT_TRUE(t.used()) << t.skip_reason << "\n" << why;
    EXPECT_NE(t.evidence, IdentificationEvidence::kNone);
    EXPECT_LT((t.left.center_px - pair.gt_left_all[k]).norm(), 0.1);
    EXPECT_LT((t.right.center_px - pair.gt_right_all[k]).norm(), 0.1);
  }
}

// The tip and a declared, and an undeclared 6 mm twin of the tip on the tool: size and normals
// leave two pairs for the tip; only the tool's geometry (20 mm from tip to a, 28 mm from the
// twin) picks the right one.
TEST(StereoTargetMeasurementTest, ToolGeometryTellsTwinDisksApart) {
  const std::vector<ToolTarget> three = ThreeDiskToolTargets();
  const std::vector<ToolTarget> declared = {three[0], three[1]};
  ToolTarget twin = three[0];
  twin.id = "twin";
  twin.p_in_tool = Eigen::Vector3d(-12.0, 0.0, 0.0);
  tcpcal::testing::ClutteredView scene;
  scene.plate_side_mm = 0.0;
  scene.background_mean_dn = 50.0;
  scene.background_contrast_dn = 15.0;
  scene.round_parts = 0;
  const Rigid3 sensor_from_tool =
      SensorFromTool(*StereoRigPreset("paper-2015"), 15.0, Eigen::Vector3d::Zero());
  const ClutteredPair pair =
      RenderPair({three[0], three[1], twin}, sensor_from_tool, scene, 31, 420);
  const StereoTargetMeasurement m =
      MeasureStereoTargets(pair.left, pair.right, pair.rig, declared, {}, "o11.png");
  std::string why;
  for (const TargetCandidate& c : m.targets[0].right.candidates) why += c.reason + "\n";
  for (const TargetCandidate& c : m.targets[0].left.candidates) why += c.reason + "\n";
  ASSERT_TRUE(m.used()) << m.skip_reason << "\n" << why;
  for (size_t k = 0; k < declared.size(); ++k) {
    const TargetDetection& t = m.targets[k];
    SCOPED_TRACE(t.target_id);
    std::string why;
    for (const TargetCandidate& c : t.left.candidates) why += c.reason + "\n";
    ASSERT_TRUE(t.used()) << t.skip_reason << "\n" << why;
    EXPECT_LT((t.left.center_px - pair.gt_left_all[k]).norm(), 0.1);
  }
  EXPECT_EQ(m.targets[0].evidence, IdentificationEvidence::kToolGeometry)
      << IdentificationEvidenceName(m.targets[0].evidence) << ": " << m.targets[0].evidence_text;
}

}  // namespace
}  // namespace tcpcal
