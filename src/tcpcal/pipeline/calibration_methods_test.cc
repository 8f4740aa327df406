#include "tcpcal/pipeline/calibration_methods.h"

#include <gtest/gtest.h>

#include "tcpcal/pipeline/pipeline_test_scenes.h"

namespace tcpcal {
namespace {

TEST(MethodList, TheChosenMethodFirstThenTheOthersWithCompare) {
  using M = TcpMethod;
  EXPECT_EQ(MethodList(M::kPaper, false), std::vector<M>{M::kPaper});
  EXPECT_EQ(MethodList(M::kLinear, true),
            (std::vector<M>{M::kLinear, M::kMaximumLikelihood, M::kPaper}));
  EXPECT_EQ(MethodList(M::kMaximumLikelihood, true),
            (std::vector<M>{M::kMaximumLikelihood, M::kPaper, M::kLinear}));
}

TEST(CalibrateSamples, EveryMethodInOrderNearTheTruth) {
  const SyntheticScene scene = testing::Scene(6, 6, 5);
  const std::vector<MethodResult> r =
      CalibrateSamples(testing::PaperRig(), scene.pixels,
                       MethodList(TcpMethod::kMaximumLikelihood, true), testing::PixelNoise());
  ASSERT_EQ(r.size(), 3u);
  for (const MethodResult& m : r) {
    ASSERT_TRUE(m.estimate.ok()) << TcpMethodName(m.method) << m.estimate.status().ToString();
    EXPECT_EQ(m.estimate->method, m.method);
    EXPECT_LT((m.estimate->tcp_in_flange - scene.gt_tcp_in_flange).norm(), 0.2);
  }
  EXPECT_EQ(CalibrateSamples(scene.points, {TcpMethod::kLinear}, testing::PixelNoise()).size(), 1u);
}

TEST(TcpSigmaGate, EveryAxisWithinTheLimit) {
  TcpEstimate e;
  e.tcp_sigma_mm = Eigen::Vector3d(0.01, 0.03, 0.02);
  EXPECT_FALSE(TcpSigmaGate(e, 0.0).has_value());  // no gate
  const std::optional<SigmaGate> pass = TcpSigmaGate(e, 0.03);
  ASSERT_TRUE(pass.has_value());
  EXPECT_TRUE(pass->passed);  // at the limit
  EXPECT_EQ(pass->axis, 1);
  EXPECT_EQ(pass->largest_mm, 0.03);
  EXPECT_FALSE(TcpSigmaGate(e, 0.029)->passed);
}

}  // namespace
}  // namespace tcpcal
