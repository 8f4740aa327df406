// The paper's and the linear method on synthetic 3-D points: exact on noise-free data, and
// every degenerate design refused with the fix named.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>

#include "tcpcal/calib/linear_method.h"
#include "tcpcal/calib/paper_method.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/sim/synthetic_scene.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using ::testing::HasSubstr;

SyntheticSceneOptions NoiseFree() {
  SyntheticSceneOptions o;
  o.noise.sigma_px = 0.0;
  o.noise.point_sigma_mm = 0.0;
  return o;
}

std::vector<PointSample> Points(const TcpDesign& design) {
  SyntheticSceneOptions o = NoiseFree();
  return SimulateTcpScene(design, o, nullptr).points;
}

// Tolerances: the methods are exact, so the error is round-off of ~1e3 mm coordinates.
constexpr double kExactTcpMm = 1e-6;
constexpr double kExactRotationRad = 1e-9;

TEST(PaperMethod, ExactOnNoiseFreeData) {
  const TcpDesign design = PaperDesign();
  const SyntheticScene scene = SimulateTcpScene(design, NoiseFree(), nullptr);
  const StatusOr<CellAndTcp> s = SolvePaperMethod(scene.points);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_LT((s->tcp_in_flange - scene.gt_tcp_in_flange).norm(), kExactTcpMm);
  EXPECT_LT(RotationDistance(s->sensor_from_base, scene.gt_sensor_from_base), kExactRotationRad);
  EXPECT_LT(TranslationDistance(s->sensor_from_base, scene.gt_sensor_from_base), 1e-6);
}

TEST(PaperMethod, FindsTheTranslationsWithoutKinds) {
  const TcpDesign design = PaperDesign();
  std::vector<PointSample> points = Points(design);
  for (PointSample& p : points) p.kind = std::nullopt;
  const StatusOr<CellAndTcp> s = SolvePaperMethod(points);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_LT((s->tcp_in_flange - SyntheticSceneOptions().gt_tcp_in_flange).norm(), kExactTcpMm);
}

TEST(LinearMethod, ExactOnNoiseFreeData) {
  const SyntheticScene scene = SimulateTcpScene(PaperDesign(), NoiseFree(), nullptr);
  const StatusOr<CellAndTcp> s = SolveLinearMethod(scene.points);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_LT((s->tcp_in_flange - scene.gt_tcp_in_flange).norm(), kExactTcpMm);
  EXPECT_LT(RotationDistance(s->sensor_from_base, scene.gt_sensor_from_base), kExactRotationRad);
}

TEST(LinearMethod, NeedsNoPureTranslations) {
  PaperDesignOptions o;
  o.num_translations = 0;
  o.num_tilts = 8;
  // Tilts that pivot about a wrong nominal TCP move the measured point in 3-D.
  o.nominal_tcp_in_flange = Eigen::Vector3d(20.0, -15.0, 120.0);
  TcpDesign design = PaperDesign(o);
  // Tilts that all pivot about one point leave the unconstrained linear problem a scale
  // ambiguity (S and Pe trade off), so the flange also moves between the tilts.
  for (size_t k = 0; k < design.base_from_flange.size(); ++k)
    design.base_from_flange[k].translation +=
        Eigen::Vector3d(12.0 * std::cos(k), 9.0 * std::sin(2.0 * k), 7.0 * (k % 3 - 1.0));
  const SyntheticScene scene = SimulateTcpScene(design, NoiseFree(), nullptr);
  const StatusOr<CellAndTcp> s = SolveLinearMethod(scene.points);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_LT((s->tcp_in_flange - scene.gt_tcp_in_flange).norm(), kExactTcpMm);
  // The paper's method cannot: it has no translations.
  const StatusOr<CellAndTcp> paper = SolvePaperMethod(scene.points);
  ASSERT_FALSE(paper.ok());
  EXPECT_EQ(paper.status().code(), StatusCode::kDegenerate);
  EXPECT_THAT(paper.status().message(), HasSubstr("too few translation poses: have 0, need 4"));
}

TEST(PaperMethod, TooFewOrientationPoses) {
  // Two tilts about different axes (0 and 120 deg azimuth): observable, but the paper's
  // method wants three.
  PaperDesignOptions o;
  o.num_tilts = 3;
  std::vector<PointSample> points = Points(PaperDesign(o));
  points.pop_back();
  const StatusOr<TcpEstimate> e = EstimateTcpPaper(points, NoiseModel());
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.status().code(), StatusCode::kDegenerate);
  EXPECT_THAT(e.status().message(), HasSubstr("too few orientation poses: have 2, need 3"));
}

TEST(PaperMethod, CollinearTranslations) {
  // Four translations all along base X (+X, -X, +2X, -2X).
  PaperDesignOptions o;
  o.num_translations = 0;
  TcpDesign design = PaperDesign(o);
  const Rigid3& ref = o.reference_base_from_flange;
  for (double dx : {15.0, -15.0, 30.0, -30.0}) {
    design.base_from_flange.push_back(
        Rigid3(ref.rotation, ref.translation + Eigen::Vector3d(dx, 0.0, 0.0)));
    design.kinds.push_back(PoseKind::kTranslation);
  }
  const StatusOr<TcpEstimate> e = EstimateTcpPaper(Points(design), NoiseModel());
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.status().code(), StatusCode::kDegenerate);
  EXPECT_THAT(e.status().message(), HasSubstr("translations are collinear"));
  EXPECT_THAT(e.status().message(), HasSubstr("add a move along base Y"));
}

TEST(ClosedFormMethods, AllTiltsAboutOneAxis) {
  // Tilts only about the flange Y axis (+-10, +-20, +-25 deg): Pe_y is unobservable.
  PaperDesignOptions o;
  o.num_tilts = 0;
  TcpDesign design = PaperDesign(o);
  const Rigid3& ref = o.reference_base_from_flange;
  const Eigen::Vector3d pivot = ref * o.nominal_tcp_in_flange;
  for (double deg : {10.0, -10.0, 20.0, -20.0, 25.0, -25.0}) {
    const Eigen::Quaterniond q =
        ref.rotation * QuaternionFromRotationVector(Eigen::Vector3d(0, deg * kDegToRad, 0));
    design.base_from_flange.push_back(Rigid3(q.normalized(), pivot - q * o.nominal_tcp_in_flange));
    design.kinds.push_back(PoseKind::kOrientation);
  }
  const std::vector<PointSample> points = Points(design);
  for (const Status& s : {EstimateTcpPaper(points, NoiseModel()).status(),
                          EstimateTcpLinear(points, NoiseModel()).status()}) {
    EXPECT_EQ(s.code(), StatusCode::kDegenerate) << s.ToString();
    EXPECT_THAT(s.message(), HasSubstr("all orientation changes are about one axis"));
    EXPECT_THAT(s.message(), HasSubstr("add a tilt about the tool's X axis"));
  }
}

TEST(ClosedFormMethods, StaticData) {
  TcpDesign design;
  for (int i = 0; i < 12; ++i) {
    design.base_from_flange.push_back(PaperDesignOptions().reference_base_from_flange);
    design.kinds.push_back(std::nullopt);
  }
  const std::vector<PointSample> points = Points(design);
  for (const Status& s : {EstimateTcpPaper(points, NoiseModel()).status(),
                          EstimateTcpLinear(points, NoiseModel()).status()}) {
    EXPECT_EQ(s.code(), StatusCode::kDegenerate) << s.ToString();
    EXPECT_THAT(s.message(), HasSubstr("static data"));
    EXPECT_THAT(s.message(), HasSubstr("move the robot"));
  }
}

TEST(ClosedFormMethods, TooFewPoses) {
  PaperDesignOptions o;
  o.num_translations = 2;
  o.num_tilts = 2;
  const Status s = EstimateTcpLinear(Points(PaperDesign(o)), NoiseModel()).status();
  EXPECT_EQ(s.code(), StatusCode::kDegenerate);
  EXPECT_THAT(s.message(), HasSubstr("too few poses: have 4, need 5"));
}

TEST(ClosedFormMethods, NonFiniteInputIsRefused) {
  std::vector<PointSample> points = Points(PaperDesign());
  points[3].base_from_flange.translation.x() = std::numeric_limits<double>::quiet_NaN();
  const Status s = EstimateTcpLinear(points, NoiseModel()).status();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("not finite"));
}

TEST(ClosedFormMethods, SandwichCovarianceMatchesMonteCarlo) {
  // The sandwich covariance of the paper's estimator against its empirical spread.
  NoiseModel noise;
  noise.point_sigma_mm = 0.02;
  const int trials = 300;
  Eigen::Matrix3d empirical = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d reported = Eigen::Matrix3d::Zero();
  for (int t = 0; t < trials; ++t) {
    SyntheticSceneOptions o;
    o.noise = noise;
    o.seed = 1000 + t;
    const SyntheticScene scene = SimulateTcpScene(PaperDesign(), o, nullptr);
    PaperMethodOptions po;
    po.compute_covariance = t < 10;  // the covariance barely varies between trials
    const StatusOr<TcpEstimate> e = EstimateTcpPaper(scene.points, noise, po);
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    const Eigen::Vector3d err = e->tcp_in_flange - scene.gt_tcp_in_flange;
    empirical += err * err.transpose() / trials;
    if (t < 10) reported += e->tcp_covariance_mm2 / 10.0;
  }
  // sqrt(trace) of 300 samples has a relative standard error of ~3 %.
  EXPECT_NEAR(std::sqrt(reported.trace()) / std::sqrt(empirical.trace()), 1.0, 0.12);
}

}  // namespace
}  // namespace tcpcal
