// The tool-frame solver: exactness on noise-free pixels, Monte-Carlo against its Cramer-Rao bound
// for a three-target tool, the collinear (axis-only) case said plainly, the one-pose check with a
// known cell, outliers and refused inputs. Geometry: the paper-2015 rig and the paper's 6 + 6
// design.
#include "tcpcal/calib/tool_frame.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>

#include "tcpcal/camera/testing/paper_rig.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/sim/synthetic_tool_scene.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using ::testing::HasSubstr;
using testing::PaperRig;

// A tip target at the TCP and two 20 mm away across the tool axis: the full frame.
std::vector<ToolTarget> ThreeTargets() {
  return {{.id = "tip", .p_in_tool = Eigen::Vector3d(0, 0, 0)},
          {.id = "x", .p_in_tool = Eigen::Vector3d(20, 0, 0)},
          {.id = "y", .p_in_tool = Eigen::Vector3d(0, 20, 0)}};
}

// Two on the tool axis (a sleeve): the axis only.
std::vector<ToolTarget> SleeveTargets() {
  return {{.id = "tip", .p_in_tool = Eigen::Vector3d(0, 0, 0)},
          {.id = "back", .p_in_tool = Eigen::Vector3d(0, 0, -20)}};
}

// The paper design with a generic tool rotation.
ToolScene MakeScene(const std::vector<ToolTarget>& targets, const NoiseModel& noise,
                    uint64_t seed) {
  const TcpDesign design = PaperDesign();
  return SimulateToolScene(PaperRig(), design, targets,
                           SyntheticSensorFromBase(design, SyntheticSceneOptions{}),
                           SyntheticFlangeFromTool(), noise, seed);
}

NoiseModel Noise(double sigma_px, double robot_mm = 0.0, double robot_deg = 0.0) {
  NoiseModel n;
  n.sigma_px = sigma_px;
  n.robot_sigma_mm = robot_mm;
  n.robot_sigma_deg = robot_deg;
  return n;
}

TEST(ToolFrame, ClassifiesTheTargetGeometry) {
  EXPECT_EQ(ClassifyTargets(ThreeTargets()).value(), ToolFrameObservability::kFull);
  EXPECT_EQ(ClassifyTargets(SleeveTargets()).value(), ToolFrameObservability::kAxis);
  const StatusOr<ToolFrameObservability> off =
      ClassifyTargets({{.id = "a", .p_in_tool = Eigen::Vector3d(5, 0, 0)},
                       {.id = "b", .p_in_tool = Eigen::Vector3d(5, 0, -20)}});
  ASSERT_FALSE(off.ok());
  EXPECT_THAT(off.status().message(), HasSubstr("misses the tool origin (the TCP) by 5 mm"));
  EXPECT_THAT(
      ClassifyTargets({{.id = "a", .p_in_tool = Eigen::Vector3d(0, 0, 0)}}).status().message(),
      HasSubstr("at least two targets"));
  EXPECT_THAT(ClassifyTargets({{.id = "a", .p_in_tool = Eigen::Vector3d(0, 0, 0)},
                               {.id = "a", .p_in_tool = Eigen::Vector3d(1, 0, 0)}})
                  .status()
                  .message(),
              HasSubstr("appears twice"));
  EXPECT_THAT(ClassifyTargets({{.id = "a", .p_in_tool = Eigen::Vector3d(0, 0, 0)},
                               {.id = "b", .p_in_tool = Eigen::Vector3d(0.1, 0, 0)}})
                  .status()
                  .message(),
              HasSubstr("all at one point"));
}

TEST(ToolFrame, ExactOnNoiseFreePixels) {
  const ToolScene scene = MakeScene(ThreeTargets(), Noise(0.0), 2);
  const StatusOr<ToolFrameEstimate> e =
      EstimateToolFrame(PaperRig(), ThreeTargets(), scene.samples, Noise(0.05));
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_EQ(e->observability, ToolFrameObservability::kFull);
  EXPECT_LT((e->flange_from_tool.translation - scene.gt_flange_from_tool.translation).norm(), 1e-6);
  EXPECT_LT(e->flange_from_tool.rotation.angularDistance(scene.gt_flange_from_tool.rotation), 1e-8);
  EXPECT_LT((e->sensor_from_base.translation - scene.gt_sensor_from_base.translation).norm(), 1e-6);
  EXPECT_TRUE(e->rejected_poses.empty());
  EXPECT_EQ(e->observations, 36);
  EXPECT_EQ(e->dof, 4 * 36 - 12);
}

// The acceptance in miniature (bench/tool_frame has the full run): the TCP's RMS
// error within 1.10 x the bound, the reported sigma honest, the axis well under 0.02 deg.
TEST(ToolFrame, MonteCarloAttainsTheCramerRaoBound) {
  const NoiseModel noise = Noise(0.05, 0.02, 0.002);
  const std::vector<ToolTarget> targets = ThreeTargets();
  const ToolScene gt = MakeScene(targets, Noise(0.0), 3);
  const StatusOr<Matrix12d> crlb = ToolFrameCramerRaoBound(
      PaperRig(), targets, gt.samples, gt.gt_sensor_from_base, gt.gt_flange_from_tool, noise);
  ASSERT_TRUE(crlb.ok()) << crlb.status().ToString();
  const double crlb_tcp_mm =
      std::sqrt(crlb->block<3, 3>(kToolTranslationIndex, kToolTranslationIndex).trace());
  const Eigen::Matrix3d phi = crlb->block<3, 3>(kToolRotationIndex, kToolRotationIndex);
  const double crlb_axis_deg = std::sqrt(phi(0, 0) + phi(1, 1)) * kRadToDeg;

  const int trials = 100;
  double sum_tcp = 0.0, sum_axis = 0.0, sum_reported_tcp = 0.0, sum_reported_axis = 0.0;
  for (int t = 0; t < trials; ++t) {
    const ToolScene scene = MakeScene(targets, noise, 100 + t);
    const StatusOr<ToolFrameEstimate> e =
        EstimateToolFrame(PaperRig(), targets, scene.samples, noise);
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    sum_tcp += (e->flange_from_tool.translation - gt.gt_flange_from_tool.translation).squaredNorm();
    const double axis = ToolAxisAngleDeg(e->flange_from_tool, gt.gt_flange_from_tool);
    sum_axis += axis * axis;
    sum_reported_tcp += e->tcp_sigma_mm.squaredNorm();
    sum_reported_axis += e->tool_axes_sigma_deg.z() * e->tool_axes_sigma_deg.z();
  }
  const double rms_tcp = std::sqrt(sum_tcp / trials), rms_axis = std::sqrt(sum_axis / trials);
  std::printf(
      "TCP RMS %.5f mm (CRLB %.5f, %.3fx, reported %.5f); axis RMS %.5f deg (CRLB %.5f, "
      "reported %.5f)\n",
      rms_tcp, crlb_tcp_mm, rms_tcp / crlb_tcp_mm, std::sqrt(sum_reported_tcp / trials), rms_axis,
      crlb_axis_deg, std::sqrt(sum_reported_axis / trials));
  EXPECT_LE(rms_tcp, 1.10 * crlb_tcp_mm);
  EXPECT_NEAR(std::sqrt(sum_reported_tcp / trials) / crlb_tcp_mm, 1.0, 0.05);
  // 100 trials of a 2-dof angle: the RMS is within ~10 % of its sigma with high probability.
  EXPECT_NEAR(rms_axis / crlb_axis_deg, 1.0, 0.2);
  EXPECT_NEAR(std::sqrt(sum_reported_axis / trials) / crlb_axis_deg, 1.0, 0.05);
  EXPECT_LT(rms_axis, 0.02);
}

// The controller's reported flange positions off by a trend with the pose's rotation, as a
// robot's kinematic error makes them: M times the rotation vector from the first pose (a
// translation), mm per rad. M is symmetric: the skew part is what the TCP absorbs.
void AddRotationTrend(const Eigen::Matrix3d& m_mm_per_rad, std::vector<ToolPixelSample>* samples) {
  const Eigen::Matrix3d r0 = samples->front().base_from_flange.RotationMatrix();
  for (ToolPixelSample& s : *samples)
    s.base_from_flange.translation +=
        m_mm_per_rad * LogSO3(s.base_from_flange.RotationMatrix() * r0.transpose());
}

// With the noise model right, the misfit test of the final fit fails at about its significance
// (1 %, 3 of 300 expected): at most 2 % of 300 scenes, as `ml`'s rule (sim's
// MisfitTest.ExactRobotsRaiseFalseAlarmsInAtMostTwoPercent).
TEST(ToolFrame, TheMisfitTestRaisesFewFalseAlarmsOnAnExactModel) {
  const NoiseModel noise = Noise(0.05, 0.02, 0.002);
  int flagged = 0, inflated = 0;
  for (int t = 0; t < 300; ++t) {
    const ToolScene scene = MakeScene(ThreeTargets(), noise, 1000 + t);
    const StatusOr<ToolFrameEstimate> e =
        EstimateToolFrame(PaperRig(), ThreeTargets(), scene.samples, noise);
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    flagged += e->misfit_factor > 0.0 ? 1 : 0;
    inflated += e->predicted_wander_mm.has_value() ? 1 : 0;
  }
  std::printf("%d of 300 exact scenes flagged\n", flagged);
  EXPECT_LE(flagged, 6);
  EXPECT_EQ(inflated, flagged);
}

// A trend of 0.2 mm at the 25 deg tilts (about 4 x the robot's repeatability): every pose is
// kept, the warning names the kinematic model, the sigmas are inflated by the misfit factor
// and the predicted wander is given; the same scene without the trend passes.
TEST(ToolFrame, ASystematicTrendIsFlaggedWithItsSigmaInflatedAndEveryTiltKept) {
  const NoiseModel noise = Noise(0.05, 0.02, 0.002);
  const ToolScene scene = MakeScene(ThreeTargets(), noise, 7);
  const StatusOr<ToolFrameEstimate> clean =
      EstimateToolFrame(PaperRig(), ThreeTargets(), scene.samples, noise);
  ASSERT_TRUE(clean.ok()) << clean.status().ToString();
  EXPECT_EQ(clean->misfit_factor, 0.0);
  EXPECT_FALSE(clean->predicted_wander_mm.has_value());

  std::vector<ToolPixelSample> samples = scene.samples;
  Eigen::Matrix3d m;
  m << 0.45, 0.1, 0.0, 0.1, -0.35, 0.05, 0.0, 0.05, 0.3;
  AddRotationTrend(m, &samples);
  const StatusOr<ToolFrameEstimate> e =
      EstimateToolFrame(PaperRig(), ThreeTargets(), samples, noise);
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_TRUE(e->rejected_poses.empty());
  EXPECT_GT(e->misfit_factor, 1.5);
  bool warned = false;
  for (const std::string& w : e->warnings)
    warned = warned || (w.find(kResidualsExceedNoiseModel) != std::string::npos &&
                        w.find("kinematic model") != std::string::npos &&
                        w.find("predicted tip wander") != std::string::npos);
  EXPECT_TRUE(warned) << e->BriefReport();
  // The covariance is the model's times chi2/dof: the sigmas grow by the factor.
  const double ratio = e->tcp_sigma_mm.norm() / clean->tcp_sigma_mm.norm();
  EXPECT_NEAR(ratio, e->misfit_factor, 0.25 * e->misfit_factor);
  ASSERT_TRUE(e->predicted_wander_mm.has_value());
  EXPECT_GT(*e->predicted_wander_mm, 0.02);
  // The TCP the tool frame carries into the pipeline says the same.
  const TcpEstimate tcp = AsTcpEstimate(*e);
  EXPECT_EQ(tcp.misfit_factor, e->misfit_factor);
  EXPECT_EQ(tcp.predicted_wander_mm, e->predicted_wander_mm);
}

TEST(ToolFrame, CollinearTargetsGiveTheAxisAndSaySo) {
  const NoiseModel noise = Noise(0.05);
  const ToolScene scene = MakeScene(SleeveTargets(), noise, 4);
  const StatusOr<ToolFrameEstimate> e =
      EstimateToolFrame(PaperRig(), SleeveTargets(), scene.samples, noise);
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_EQ(e->observability, ToolFrameObservability::kAxis);
  ASSERT_FALSE(e->warnings.empty());
  EXPECT_THAT(e->warnings[0], HasSubstr("the turn about the axis is not"));
  EXPECT_TRUE(std::isnan(e->tool_axes_sigma_deg.x()));
  EXPECT_GT(e->axis_sigma_deg, 0.0);
  const double axis_error = ToolAxisAngleDeg(e->flange_from_tool, scene.gt_flange_from_tool);
  EXPECT_LT(axis_error, 4.0 * e->axis_sigma_deg);
  const Eigen::Vector3d tcp_error =
      e->flange_from_tool.translation - scene.gt_flange_from_tool.translation;
  EXPECT_LT(tcp_error.norm(), 4.0 * e->tcp_sigma_mm.norm());
  EXPECT_EQ(e->dof, 4 * 24 - 11);
}

TEST(ToolFrame, OnePoseChecksTheToolWithAKnownCell) {
  const NoiseModel noise = Noise(0.05);
  const ToolScene scene = MakeScene(ThreeTargets(), noise, 5);
  ToolFrameOptions options;
  options.known_sensor_from_base = scene.gt_sensor_from_base;
  options.known_sensor_from_base_covariance = Matrix6d::Identity() * 1e-10;
  const std::vector<ToolPixelSample> one = {scene.samples[7]};
  const StatusOr<ToolFrameEstimate> e =
      EstimateToolFrame(PaperRig(), ThreeTargets(), one, noise, options);
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_TRUE(e->sensor_from_base_fixed);
  EXPECT_EQ(e->dof, 12 - 6);
  const Eigen::Vector3d tcp_error =
      e->flange_from_tool.translation - scene.gt_flange_from_tool.translation;
  for (int k = 0; k < 3; ++k) EXPECT_LT(std::abs(tcp_error(k)), 4.0 * e->tcp_sigma_mm(k));
  EXPECT_LT(ToolAxisAngleDeg(e->flange_from_tool, scene.gt_flange_from_tool),
            4.0 * e->tool_axes_sigma_deg.z());
}

TEST(ToolFrame, GrossErrorsInPoseRowsAreNamedAndLeftOut) {
  // A typo of 200 mm in one pose row and 500 mm in another: every target of those poses is off.
  const NoiseModel noise = Noise(0.05, 0.02, 0.002);
  ToolScene scene = MakeScene(ThreeTargets(), noise, 8);
  const ToolScene clean = scene;
  scene.samples[2].base_from_flange.translation.x() += 200.0;
  scene.samples[8].base_from_flange.translation.z() += 500.0;
  const StatusOr<ToolFrameEstimate> e =
      EstimateToolFrame(PaperRig(), ThreeTargets(), scene.samples, noise);
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_THAT(e->rejected_poses, ::testing::UnorderedElementsAre("p2", "p8"));
  int named = 0;
  for (const std::string& w : e->warnings) named += w.find("as a gross outlier") != w.npos;
  EXPECT_EQ(named, 2);
  std::vector<ToolPixelSample> good = clean.samples;
  good.erase(good.begin() + 8);
  good.erase(good.begin() + 2);
  const StatusOr<ToolFrameEstimate> reference =
      EstimateToolFrame(PaperRig(), ThreeTargets(), good, noise);
  ASSERT_TRUE(reference.ok()) << reference.status().ToString();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(e->flange_from_tool.translation(k), reference->flange_from_tool.translation(k),
                reference->tcp_sigma_mm(k));
  }
}

// One target's centre pulled 2.5 px (a glint on its rim): that sighting alone is left out, and
// the pose, with its other targets, is used.
TEST(ToolFrame, LeavesOutABadTargetAndKeepsItsPose) {
  const NoiseModel noise = Noise(0.05);
  ToolScene scene = MakeScene(ThreeTargets(), noise, 6);
  scene.samples[9].targets[1].uv_left += Eigen::Vector2d(2.0, -1.5);
  const StatusOr<ToolFrameEstimate> e =
      EstimateToolFrame(PaperRig(), ThreeTargets(), scene.samples, noise);
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_TRUE(e->rejected_poses.empty()) << e->BriefReport();
  EXPECT_THAT(e->excluded_sightings, ::testing::ElementsAre(std::make_pair("p9", "x")));
  EXPECT_FALSE(e->residuals[9].rejected);
  EXPECT_EQ(e->observations, 12 * 3 - 1);
  bool said = false;
  for (const std::string& w : e->warnings)
    said = said || w.find(
                       "pose p9: target x left out of the tool frame: its centres alone "
                       "misfit the pose") != std::string::npos;
  EXPECT_TRUE(said) << e->BriefReport();
  EXPECT_LT((e->flange_from_tool.translation - scene.gt_flange_from_tool.translation).norm(),
            4.0 * e->tcp_sigma_mm.norm());
}

// Two targets of one pose off: no single sighting explains the misfit, and the pose goes.
TEST(ToolFrame, RejectsAPoseWithTwoBadTargets) {
  const NoiseModel noise = Noise(0.05);
  ToolScene scene = MakeScene(ThreeTargets(), noise, 6);
  scene.samples[9].targets[1].uv_left += Eigen::Vector2d(2.0, -1.5);
  scene.samples[9].targets[2].uv_right += Eigen::Vector2d(-1.5, 2.0);
  const StatusOr<ToolFrameEstimate> e =
      EstimateToolFrame(PaperRig(), ThreeTargets(), scene.samples, noise);
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_THAT(e->rejected_poses, ::testing::ElementsAre("p9"));
  EXPECT_TRUE(e->excluded_sightings.empty());
  EXPECT_TRUE(e->residuals[9].rejected);
}

// The only pose tilting about flange Y is bad: rejecting it would leave every tilt about flange
// X, along which the TCP and the cell trade off, so it is kept with the reason and the fix.
TEST(ToolFrame, KeepsABadPoseWhoseRejectionWouldLeaveTheFrameUndetermined) {
  PaperDesignOptions o;
  o.num_tilts = 4;  // about flange X, Y, -X, -Y
  TcpDesign design = PaperDesign(o);
  design.base_from_flange.erase(design.base_from_flange.begin() + 9);  // the -Y tilt
  design.kinds.erase(design.kinds.begin() + 9);
  const NoiseModel noise = Noise(0.05);
  ToolScene scene = SimulateToolScene(PaperRig(), design, ThreeTargets(),
                                      SyntheticSensorFromBase(design, SyntheticSceneOptions{}),
                                      SyntheticFlangeFromTool(), noise, 10);
  ASSERT_EQ(scene.samples[7].id, "p7");
  // A pose-row error, which moves every target of the pose (one target's alone would be left
  // out and the pose kept).
  scene.samples[7].base_from_flange.translation.x() += 0.5;
  const StatusOr<ToolFrameEstimate> e =
      EstimateToolFrame(PaperRig(), ThreeTargets(), scene.samples, noise);
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_TRUE(e->rejected_poses.empty());
  bool kept = false;
  for (const std::string& w : e->warnings)
    kept = kept || (w.find("pose p7 fails the outlier test") != std::string::npos &&
                    w.find("but was kept: without it") != std::string::npos &&
                    w.find("add a tilt about the tool's") != std::string::npos);
  EXPECT_TRUE(kept) << e->BriefReport();
  // The same error on a pose whose tilt axis is shared is rejected.
  scene = SimulateToolScene(PaperRig(), design, ThreeTargets(),
                            SyntheticSensorFromBase(design, SyntheticSceneOptions{}),
                            SyntheticFlangeFromTool(), noise, 10);
  scene.samples[6].base_from_flange.translation.x() += 0.5;
  const StatusOr<ToolFrameEstimate> ok =
      EstimateToolFrame(PaperRig(), ThreeTargets(), scene.samples, noise);
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_THAT(ok->rejected_poses, ::testing::ElementsAre("p6"));
}

TEST(ToolFrame, ToleratesTargetsMissingAtSomePoses) {
  const NoiseModel noise = Noise(0.05);
  ToolScene scene = MakeScene(ThreeTargets(), noise, 7);
  scene.samples[2].targets.erase(scene.samples[2].targets.begin() + 2);
  scene.samples[5].targets.erase(scene.samples[5].targets.begin());
  const StatusOr<ToolFrameEstimate> e =
      EstimateToolFrame(PaperRig(), ThreeTargets(), scene.samples, noise);
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_EQ(e->observations, 34);
}

TEST(ToolFrame, RefusesBadInputWithItsName) {
  const NoiseModel noise = Noise(0.05);
  ToolScene scene = MakeScene(ThreeTargets(), noise, 8);
  ToolScene bad = scene;
  bad.samples[3].targets[0].target_id = "nose";
  EXPECT_THAT(EstimateToolFrame(PaperRig(), ThreeTargets(), bad.samples, noise).status().message(),
              HasSubstr("pose p3: unknown target 'nose'"));
  bad = scene;
  bad.samples[4].targets.clear();
  EXPECT_THAT(EstimateToolFrame(PaperRig(), ThreeTargets(), bad.samples, noise).status().message(),
              HasSubstr("pose p4: no target seen"));
  const std::vector<ToolPixelSample> few(scene.samples.begin(), scene.samples.begin() + 3);
  EXPECT_EQ(EstimateToolFrame(PaperRig(), ThreeTargets(), few, noise).status().code(),
            StatusCode::kDegenerate);
}

TEST(ToolFrame, UserConventionTurnsTheOutputFrame) {
  const Eigen::Matrix3d identity = ToolFromUserFrame(ThreeTargets(), "", "").value();
  EXPECT_TRUE(identity.isIdentity(1e-12));
  EXPECT_TRUE(ToolFromUserFrame(SleeveTargets(), "back", "").value().isIdentity(1e-12));
  const Eigen::Matrix3d x_to_y = ToolFromUserFrame(ThreeTargets(), "", "y").value();
  EXPECT_TRUE(x_to_y.col(0).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(x_to_y.col(1).isApprox(-Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(x_to_y.col(2).isApprox(Eigen::Vector3d::UnitZ()));
  // z from a target beside the tip: the new z points from it to the TCP, -x of the tool.
  const Eigen::Matrix3d z_from_x = ToolFromUserFrame(ThreeTargets(), "x", "").value();
  EXPECT_TRUE(z_from_x.col(2).isApprox(-Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(z_from_x.determinant(), 1.0, 1e-12);
  EXPECT_THAT(ToolFromUserFrame(ThreeTargets(), "nose", "").status().message(),
              HasSubstr("z_from: no target 'nose' (the tool has: tip, x, y)"));
  EXPECT_THAT(ToolFromUserFrame(ThreeTargets(), "", "tip").status().message(),
              HasSubstr("is at the TCP"));
  EXPECT_THAT(ToolFromUserFrame(SleeveTargets(), "", "back").status().message(),
              HasSubstr("lies on the tool z axis"));

  // The frame and its covariance follow: the user's x axis is the declared y.
  const Rigid3 f = Rigid3::FromRotationVector(Eigen::Vector3d(0.1, 0.2, 0.3), {1, 2, 3});
  Matrix6d cov = Matrix6d::Identity() * 1e-6;
  cov(0, 0) = 4e-6;  // the declared x direction is the uncertain one
  const ToolFrameInUserAxes user = InUserAxes(f, cov, x_to_y);
  EXPECT_TRUE((user.flange_from_tool.RotationMatrix() * Eigen::Vector3d::UnitX())
                  .isApprox(f.RotationMatrix() * Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(user.covariance(1, 1), 4e-6, 1e-18);  // phi about user y = about declared -x
  EXPECT_TRUE(user.flange_from_tool.translation.isApprox(f.translation));
}

TEST(ToolFrame, AsTcpEstimateCarriesTheTcpAndItsCovariance) {
  const NoiseModel noise = Noise(0.05);
  const ToolScene scene = MakeScene(ThreeTargets(), noise, 9);
  const ToolFrameEstimate f =
      EstimateToolFrame(PaperRig(), ThreeTargets(), scene.samples, noise).value();
  const TcpEstimate e = AsTcpEstimate(f);
  EXPECT_EQ(e.tcp_in_flange, f.flange_from_tool.translation);
  EXPECT_TRUE(e.tcp_sigma_mm.isApprox(f.tcp_sigma_mm));
  EXPECT_NEAR(e.covariance(kTcpIndex, 0), f.covariance(kToolTranslationIndex, 0), 1e-15);
  EXPECT_EQ(e.poses_used.size(), 12u);
  EXPECT_EQ(e.residual_unit, "px");
}

}  // namespace
}  // namespace tcpcal
