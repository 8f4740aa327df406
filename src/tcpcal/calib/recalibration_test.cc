#include "tcpcal/calib/recalibration.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tcpcal/camera/testing/paper_rig.h"
#include "tcpcal/sim/synthetic_scene.h"

namespace tcpcal {
namespace {

using testing::PaperRig;

TEST(Recalibration, OrientationPosesAloneGiveTheTcp) {
  PaperDesignOptions design_options;
  design_options.num_translations = 0;
  design_options.num_tilts = 3;
  const TcpDesign design = PaperDesign(design_options);
  NoiseModel noise;
  noise.sigma_px = 0.1;
  const int trials = 100;
  double sum_sq = 0.0, sum_trace = 0.0;
  for (int t = 0; t < trials; ++t) {
    SyntheticSceneOptions o;
    o.noise.sigma_px = 0.1;
    o.seed = 300 + t;
    const SyntheticScene scene = SimulateTcpScene(design, o, &PaperRig());
    const StatusOr<TcpEstimate> e =
        RecalibrateTcp(PaperRig(), scene.pixels, KnownCell{scene.gt_sensor_from_base, {}}, noise);
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    EXPECT_TRUE(e->sensor_from_base_fixed);
    EXPECT_LT(RotationDistance(e->sensor_from_base, scene.gt_sensor_from_base), 1e-9);
    sum_sq += (e->tcp_in_flange - scene.gt_tcp_in_flange).squaredNorm();
    sum_trace += e->tcp_covariance_mm2.trace();
  }
  EXPECT_NEAR(std::sqrt(sum_trace / sum_sq), 1.0, 0.15);
}

TEST(Recalibration, TwoPosesSufficeAndOneDoesNot) {
  PaperDesignOptions design_options;
  design_options.num_translations = 0;
  design_options.num_tilts = 2;
  SyntheticSceneOptions o;
  o.noise.sigma_px = 0.0;
  const SyntheticScene scene = SimulateTcpScene(PaperDesign(design_options), o, &PaperRig());
  const KnownCell cell{scene.gt_sensor_from_base, {}};
  const StatusOr<TcpEstimate> e = RecalibrateTcp(PaperRig(), scene.pixels, cell, NoiseModel());
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_LT((e->tcp_in_flange - scene.gt_tcp_in_flange).norm(), 1e-6);
  const std::vector<PixelSample> one = {scene.pixels[0]};
  const Status s = RecalibrateTcp(PaperRig(), one, cell, NoiseModel()).status();
  EXPECT_EQ(s.code(), StatusCode::kDegenerate);
  EXPECT_THAT(s.message(), ::testing::HasSubstr("too few poses: have 1, need 2"));
}

TEST(Recalibration, CellCovarianceWidensTheTcpSigma) {
  PaperDesignOptions design_options;
  design_options.num_translations = 0;
  design_options.num_tilts = 4;
  SyntheticSceneOptions o;
  o.noise.sigma_px = 0.1;
  const SyntheticScene scene = SimulateTcpScene(PaperDesign(design_options), o, &PaperRig());
  NoiseModel noise;
  const StatusOr<TcpEstimate> exact =
      RecalibrateTcp(PaperRig(), scene.pixels, KnownCell{scene.gt_sensor_from_base, {}}, noise);
  Matrix6d cell_cov = Matrix6d::Zero();
  cell_cov.diagonal() << Eigen::Vector3d::Constant(1e-8), Eigen::Vector3d::Constant(0.01);
  const StatusOr<TcpEstimate> uncertain = RecalibrateTcp(
      PaperRig(), scene.pixels, KnownCell{scene.gt_sensor_from_base, cell_cov}, noise);
  ASSERT_TRUE(exact.ok() && uncertain.ok());
  EXPECT_GT(uncertain->tcp_95_radius_mm, exact->tcp_95_radius_mm + 0.05);
}

TEST(TcpCheck, DeviationIsConsistentWithItsSigma) {
  SyntheticSceneOptions o;
  o.noise.sigma_px = 0.1;
  NoiseModel noise;
  const TcpDesign design = PaperDesign();
  // Calibrate once, then check fresh poses: the Mahalanobis distance follows chi(3).
  const SyntheticScene calibration = SimulateTcpScene(design, o, &PaperRig());
  const StatusOr<TcpEstimate> estimate =
      EstimateTcpMaximumLikelihood(PaperRig(), calibration.pixels, noise);
  ASSERT_TRUE(estimate.ok());
  int large = 0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    o.seed = 40 + t;
    const SyntheticScene scene = SimulateTcpScene(design, o, &PaperRig());
    const StatusOr<TcpCheck> c = CheckTcp(PaperRig(), scene.pixels[t % 12], *estimate, noise);
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    large += c->p_value < 0.05;
  }
  // The parameters' error is shared by all checks, so the count is not binomial; a loose band.
  EXPECT_LT(large, 40);

  // A bent tool (TCP 1 mm off) is found: deviation ~1 mm at many sigma.
  TcpEstimate bent = *estimate;
  bent.tcp_in_flange += Eigen::Vector3d(1.0, 0.0, 0.0);
  const StatusOr<TcpCheck> c = CheckTcp(PaperRig(), calibration.pixels[0], bent, noise);
  ASSERT_TRUE(c.ok());
  EXPECT_NEAR(c->deviation_mm, 1.0, 0.05);
  EXPECT_LT(c->p_value, 1e-6);
  EXPECT_GT(c->sigma_along_deviation_mm, 0.0);
}

}  // namespace
}  // namespace tcpcal
