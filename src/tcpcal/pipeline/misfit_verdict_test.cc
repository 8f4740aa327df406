// The misfit scale's rule (pipeline/misfit_verdict.h): beyond the gross limit a misfit is a slip
// in the data unless it follows the pose's rotation as a robot's kinematic error does.
#include "tcpcal/pipeline/misfit_verdict.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace tcpcal {
namespace {

using ::testing::HasSubstr;

// An `ml` estimate whose misfit test failed with factor f and the given trend share and its
// probability for a misfit without structure.
TcpEstimate FlaggedEstimate(double f, double trend_share, double probability) {
  TcpEstimate e;
  e.dof = 63;
  e.chi2 = f * f * e.dof;
  e.misfit_factor = f;
  e.misfit_trend_share = trend_share;
  e.misfit_trend_share_probability = probability;
  return e;
}

TEST(MisfitScale, AModerateMisfitIsModerateWhateverItsShape) {
  for (const double share : {0.0, 0.01, 0.8}) {
    const MisfitVerdict v =
        JudgeMisfit(FlaggedEstimate(12.0, share, share > 0.5 ? 1e-9 : 0.9), MisfitInputs{});
    EXPECT_EQ(v.level, MisfitLevel::kModerate) << share;
    EXPECT_TRUE(v.far_off_kinematics.empty());
    EXPECT_TRUE(v.causes.empty());
  }
}

TEST(MisfitScale, BeyondTheLimitAMisfitThatFollowsTheRotationIsAFarOffArm) {
  const MisfitVerdict v = JudgeMisfit(FlaggedEstimate(34.0, 0.8, 2e-9), MisfitInputs{});
  EXPECT_EQ(v.level, MisfitLevel::kModerate);
  EXPECT_DOUBLE_EQ(v.rotation_trend_share, 0.8);
  EXPECT_DOUBLE_EQ(v.rotation_trend_share_probability, 2e-9);
  EXPECT_THAT(v.far_off_kinematics, HasSubstr("the residuals are 34 times the noise model"));
  EXPECT_THAT(v.far_off_kinematics,
              HasSubstr("80 % of the misfit grows with the pose's rotation (a misfit without "
                        "structure puts that much there with probability 2e-09)"));
  EXPECT_THAT(v.far_off_kinematics, HasSubstr("the robot's kinematic model is far off"));
  EXPECT_THAT(v.far_off_kinematics, HasSubstr("If the arm's kinematics are known good"));
  EXPECT_TRUE(v.causes.empty());
  EXPECT_TRUE(v.not_kinematic.empty());
}

TEST(MisfitScale, BeyondTheLimitAMisfitThatDoesNotFollowTheRotationIsGross) {
  // A rig file off (a principal point 40 px off) leaves a share of 0.004.
  const MisfitVerdict v = JudgeMisfit(FlaggedEstimate(50.0, 0.004, 0.99), MisfitInputs{});
  EXPECT_EQ(v.level, MisfitLevel::kGross);
  EXPECT_EQ(v.not_kinematic,
            "only 0.4 % of the misfit grows with the pose's rotation (a misfit without structure "
            "puts that much there with probability 0.99), where a robot's kinematic error "
            "concentrates it");
  EXPECT_TRUE(v.far_off_kinematics.empty());
  // The probability decides, at kTrendShareProbability.
  EXPECT_EQ(JudgeMisfit(FlaggedEstimate(30.0, 0.45, 1.1e-3), MisfitInputs{}).level,
            MisfitLevel::kGross);
  EXPECT_EQ(JudgeMisfit(FlaggedEstimate(30.0, 0.45, 1e-3), MisfitInputs{}).level,
            MisfitLevel::kModerate);
}

TEST(MisfitScale, WithoutATrendStatisticTheLimitAloneDecides) {
  // `paper` and `linear` have no misfit test of their own: share 0.
  TcpEstimate e = FlaggedEstimate(30.0, 0.0, 1.0);
  e.misfit_factor = 0.0;
  const MisfitVerdict v = JudgeMisfit(e, MisfitInputs{});
  EXPECT_EQ(v.level, MisfitLevel::kGross);
  EXPECT_THAT(v.not_kinematic, HasSubstr("ml's misfit test can"));
}

TEST(MisfitScale, ResidualsThatFitAreConsistent) {
  TcpEstimate e = FlaggedEstimate(1.0, 0.0, 1.0);
  e.misfit_factor = 0.0;
  EXPECT_EQ(JudgeMisfit(e, MisfitInputs{}).level, MisfitLevel::kConsistent);
}

}  // namespace
}  // namespace tcpcal
