#include "tcpcal/calib/pose_consensus.h"

#include <gtest/gtest.h>

#include <random>

#include "tcpcal/sim/synthetic_scene.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

struct Scene {
  SyntheticScene truth;
  std::vector<CandidatePose> poses;
};

// The paper's 12 poses with one candidate each (the measured point), noise per axis in mm.
Scene PaperScene(double point_sigma_mm, double robot_sigma_mm, uint64_t seed) {
  SyntheticSceneOptions o;
  o.noise.point_sigma_mm = point_sigma_mm;
  o.noise.robot_sigma_mm = robot_sigma_mm;
  o.noise.robot_sigma_deg = 0.0;
  o.seed = seed;
  Scene s;
  s.truth = SimulateTcpScene(PaperDesign(), o, nullptr);
  for (const PointSample& p : s.truth.points) {
    s.poses.push_back({p.id, p.base_from_flange, p.kind, {p.p_in_sensor}});
  }
  return s;
}

// Where a point fixed to the flange at `in_flange` is seen at pose i (exact).
Eigen::Vector3d Seen(const Scene& s, int i, const Eigen::Vector3d& in_flange) {
  return s.truth.gt_sensor_from_base * (s.truth.gt_base_from_flange[i] * in_flange);
}

// Adds a twin of the target (another point fixed to the flange) at pose i, before or after the
// target's own candidate.
void AddTwin(Scene* s, int i, const Eigen::Vector3d& offset_mm, bool first) {
  std::vector<Eigen::Vector3d>& c = s->poses[i].candidates_in_sensor;
  const Eigen::Vector3d twin = Seen(*s, i, s->truth.gt_tcp_in_flange + offset_mm);
  c.insert(first ? c.begin() : c.end(), twin);
}

int TargetIndex(const Scene& s, int i) {
  const std::vector<Eigen::Vector3d>& c = s.poses[i].candidates_in_sensor;
  const Eigen::Vector3d truth = Seen(s, i, s.truth.gt_tcp_in_flange);
  for (size_t k = 0; k < c.size(); ++k)
    if ((c[k] - truth).norm() < 1.0) return static_cast<int>(k);
  return -1;
}

PoseConsensusOptions Options(double min_scale_mm = 0.03) {
  PoseConsensusOptions o;
  o.min_scale_mm = min_scale_mm;
  return o;
}

TEST(PoseConsensusTest, CleanDataKeepsEveryPoseAndRecoversTheTcp) {
  const Scene s = PaperScene(0.02, 0.02, 3);
  const StatusOr<PoseConsensus> c = FindPoseConsensus(s.poses, Options());
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->support, 12);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(c->choice[i], 0) << s.poses[i].id;
  EXPECT_LT((c->solution.tcp_in_flange - s.truth.gt_tcp_in_flange).norm(), 0.5);
  EXPECT_TRUE(c->tie.empty());
  // The scale is the data's: a few hundredths of a millimetre, not the floor's.
  EXPECT_GT(c->data_scale_mm, 0.005);
  EXPECT_LT(c->data_scale_mm, 0.2);
}

TEST(PoseConsensusTest, TwinsAreResolvedByTheUnambiguousPoses) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    Scene s = PaperScene(0.02, 0.02, seed);
    std::mt19937_64 rng(seed);
    // A twin 25-40 mm from the target on the tool at 8 of the 12 poses; 4 poses unambiguous.
    const Eigen::Vector3d offset(25.0 + 15.0 * std::uniform_real_distribution<>(0, 1)(rng), 8.0,
                                 -4.0);
    for (int i : {1, 2, 4, 6, 7, 8, 10, 11}) AddTwin(&s, i, offset, (i + seed) % 2 == 0);
    const StatusOr<PoseConsensus> c = FindPoseConsensus(s.poses, Options());
    ASSERT_TRUE(c.ok()) << "seed " << seed << ": " << c.status().message();
    EXPECT_TRUE(c->tie.empty()) << "seed " << seed << ": " << c->tie;
    for (int i = 0; i < 12; ++i) {
      EXPECT_EQ(c->choice[i], TargetIndex(s, i)) << "seed " << seed << " " << s.poses[i].id;
    }
  }
}

TEST(PoseConsensusTest, ATwinAtEveryPoseIsATieAndPicksNothing) {
  for (int anchors : {0, 1}) {
    Scene s = PaperScene(0.02, 0.02, 5);
    for (int i = anchors; i < 12; ++i) AddTwin(&s, i, Eigen::Vector3d(30, 5, 0), i % 2 == 0);
    const StatusOr<PoseConsensus> c = FindPoseConsensus(s.poses, Options());
    ASSERT_TRUE(c.ok()) << c.status().message();
    EXPECT_FALSE(c->tie.empty()) << anchors << " unambiguous poses";
    for (int i = anchors; i < 12; ++i) {
      EXPECT_EQ(c->choice[i], PoseConsensus::kUnresolved) << anchors << " " << s.poses[i].id;
    }
  }
}

TEST(PoseConsensusTest, TwoAnchorsAreEnoughMarginAgainstTheTwinLabelling) {
  Scene s = PaperScene(0.02, 0.02, 6);
  for (int i = 2; i < 12; ++i) AddTwin(&s, i, Eigen::Vector3d(-20, 15, 3), i % 3 == 0);
  const StatusOr<PoseConsensus> c = FindPoseConsensus(s.poses, Options());
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_TRUE(c->tie.empty()) << c->tie;
  for (int i = 0; i < 12; ++i) EXPECT_EQ(c->choice[i], TargetIndex(s, i)) << s.poses[i].id;
}

// Two of the unambiguous poses are the twin (the target hidden there), three the target: the
// unambiguous poses disagree, so the ambiguous ones are left unresolved whichever side the
// search prefers.
TEST(PoseConsensusTest, UnambiguousPosesThatDisagreeLeaveTheChoiceUnmade) {
  Scene s = PaperScene(0.02, 0.02, 12);
  const Eigen::Vector3d offset(28, -6, 2);
  for (int i : {1, 2, 4, 11}) AddTwin(&s, i, offset, i % 2 == 0);
  for (int i : {6, 10})
    s.poses[i].candidates_in_sensor = {Seen(s, i, s.truth.gt_tcp_in_flange + offset)};
  for (int i : {7, 8, 9}) s.poses[i].candidates_in_sensor.clear();  // hidden
  const StatusOr<PoseConsensus> c = FindPoseConsensus(s.poses, Options());
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_FALSE(c->tie.empty());
  for (int i : {1, 2, 4, 11}) EXPECT_EQ(c->choice[i], PoseConsensus::kUnresolved) << s.poses[i].id;
}

TEST(PoseConsensusTest, TwoCandidatesInsideTheGateAreUnresolved) {
  Scene s = PaperScene(0.02, 0.02, 7);
  AddTwin(&s, 3, Eigen::Vector3d(0.01, 0.0, 0.0), false);
  const StatusOr<PoseConsensus> c = FindPoseConsensus(s.poses, Options());
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->choice[3], PoseConsensus::kUnresolved);
  EXPECT_EQ(c->choice[2], 0);
}

TEST(PoseConsensusTest, GrossOutliersBelowHalfThePosesAreOutside) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    Scene s = PaperScene(0.02, 0.02, seed);
    std::mt19937_64 rng(seed);
    std::vector<int> order(12);
    for (int i = 0; i < 12; ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), rng);
    const int outliers = 1 + static_cast<int>(seed % 5);  // 1..5 of 12
    for (int k = 0; k < outliers; ++k) {
      Rigid3& pose = s.poses[order[k]].base_from_flange;
      if (k % 2 == 0) {
        pose.translation.x() += (k % 4 == 0 ? 10.0 : -500.0) + 20.0 * seed;  // a typo in x
      } else {
        pose = Rigid3::FromRotationVector(Eigen::Vector3d(0, 0, (5.0 + 17 * k) * kDegToRad),
                                          Eigen::Vector3d::Zero()) *
               pose;  // a wrong angle
      }
    }
    const StatusOr<PoseConsensus> c = FindPoseConsensus(s.poses, Options());
    ASSERT_TRUE(c.ok()) << "seed " << seed << ": " << c.status().message();
    for (int k = 0; k < 12; ++k) {
      const int i = order[k];
      EXPECT_EQ(c->choice[i], k < outliers ? PoseConsensus::kOutside : 0)
          << "seed " << seed << " " << s.poses[i].id << " distance " << c->distance_mm[i];
    }
  }
}

TEST(PoseConsensusTest, AUniformlyInflatedSetKeepsItsPosesAtTheDataScale) {
  // Residuals of ~0.3 mm everywhere (a robot whose model is off) with a declared 0.03 mm: the
  // scale comes from the data, every pose stays, and a 20 mm error is still outside.
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    Scene s = PaperScene(0.3, 0.0, seed);
    s.poses[5].base_from_flange.translation.y() += 20.0;
    const StatusOr<PoseConsensus> c = FindPoseConsensus(s.poses, Options(0.03));
    ASSERT_TRUE(c.ok()) << c.status().message();
    EXPECT_EQ(c->support, 11) << "seed " << seed;
    EXPECT_EQ(c->choice[5], PoseConsensus::kOutside) << "seed " << seed;
    EXPECT_GT(c->scale_mm, 0.15) << "seed " << seed;
  }
}

TEST(PoseConsensusTest, PosesWithoutCandidatesAreNamedAndTooFewAreDegenerate) {
  Scene s = PaperScene(0.02, 0.02, 8);
  s.poses[0].candidates_in_sensor.clear();
  const StatusOr<PoseConsensus> c = FindPoseConsensus(s.poses, Options());
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->choice[0], PoseConsensus::kNoCandidate);
  for (int i = 1; i < 7; ++i) s.poses[i].candidates_in_sensor.clear();
  const StatusOr<PoseConsensus> few = FindPoseConsensus(s.poses, Options());
  ASSERT_FALSE(few.ok());
  EXPECT_EQ(few.status().code(), StatusCode::kDegenerate);
  EXPECT_NE(few.status().message().find("have 5, need 6"), std::string::npos)
      << few.status().message();
}

TEST(PoseConsensusTest, TheSearchIsDeterministicForASeed) {
  Scene s = PaperScene(0.05, 0.02, 9);
  for (int i : {1, 3, 5, 7, 9}) AddTwin(&s, i, Eigen::Vector3d(12, -30, 6), true);
  const StatusOr<PoseConsensus> a = FindPoseConsensus(s.poses, Options());
  const StatusOr<PoseConsensus> b = FindPoseConsensus(s.poses, Options());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->choice, b->choice);
  EXPECT_EQ(a->solution.tcp_in_flange, b->solution.tcp_in_flange);
  EXPECT_EQ(a->hypotheses, b->hypotheses);
}

}  // namespace
}  // namespace tcpcal
