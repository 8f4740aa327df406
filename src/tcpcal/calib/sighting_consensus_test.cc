#include "tcpcal/calib/sighting_consensus.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace tcpcal {
namespace {

// A cell and poses; each sighting's p_in_sensor as the cell sees a point q_in_flange of the
// flange at that pose, with `noise_mm` of isotropic noise. The tool: the TCP target "tip" at
// the tool origin (160 mm along the flange z), "a" and "b" 20 mm from it and from each other.
struct Scene {
  Rigid3 sensor_from_base{
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())),
      Eigen::Vector3d(30.0, -1700.0, 120.0)};
  Eigen::Vector3d tcp_in_flange{0.0, 0.0, 160.0};
  Eigen::Vector3d a_in_tool{10.0, 17.32, 0.0};
  Eigen::Vector3d b_in_tool{-10.0, 17.32, 0.0};

  PointSample Sighting(int i, const Eigen::Vector3d& q_in_flange, std::mt19937_64& rng,
                       double noise_mm = 0.03) const {
    std::normal_distribution<double> n(0.0, noise_mm);
    PointSample s;
    s.id = "p" + std::to_string(i);
    const Eigen::Vector3d axis = Eigen::Vector3d(std::sin(i), std::cos(1.3 * i), 1.0).normalized();
    s.base_from_flange = Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * i + 0.4, axis)),
                                Eigen::Vector3d(1000.0 + 20.0 * i, 15.0 * i, 1300.0 - 10.0 * i));
    s.p_in_sensor = sensor_from_base * (s.base_from_flange * q_in_flange) +
                    Eigen::Vector3d(n(rng), n(rng), n(rng));
    return s;
  }
  TargetSightings Target(const std::string& id, const Eigen::Vector3d& p_in_tool) const {
    return {id, p_in_tool, {}};
  }
  Eigen::Vector3d InFlange(const Eigen::Vector3d& p_in_tool) const {
    return tcp_in_flange + p_in_tool;
  }
  // The three targets, the tip seen at 8 poses.
  std::vector<TargetSightings> Tool(std::mt19937_64& rng) const {
    std::vector<TargetSightings> t = {Target("tip", Eigen::Vector3d::Zero()),
                                      Target("a", a_in_tool), Target("b", b_in_tool)};
    for (int i = 0; i < 8; ++i) t[0].points.push_back(Sighting(i, tcp_in_flange, rng));
    return t;
  }
  // b seen at two poses, and at four more a bolt head of b's size 21.7 mm from the tip (as far
  // as b within the per-pose tolerance) but 38 mm from a.
  void AddBAndALookAlike(std::mt19937_64& rng, TargetSightings* b) const {
    const Eigen::Vector3d bolt(-17.5, -6.1, 149.2);
    for (int i = 0; i < 2; ++i) b->points.push_back(Sighting(i, InFlange(b_in_tool), rng));
    for (int i = 2; i < 6; ++i) b->points.push_back(Sighting(i, bolt, rng));
  }
};

TEST(SightingConsensusTest, ALookAlikeOnTheToolSeenMoreOftenThanTheTargetIsToldByTheGeometry) {
  const Scene scene;
  std::mt19937_64 rng(3);
  std::vector<TargetSightings> tool = scene.Tool(rng);
  for (int i = 0; i < 3; ++i)
    tool[1].points.push_back(scene.Sighting(i, scene.InFlange(scene.a_in_tool), rng));
  scene.AddBAndALookAlike(rng, &tool[2]);
  const std::vector<TargetConsensus> c = FindSightingConsensus(tool, 0, scene.sensor_from_base);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_TRUE(c[0].placed);
  EXPECT_EQ(c[0].support, 8);
  ASSERT_TRUE(c[1].placed) << c[1].why_not;
  EXPECT_EQ(c[1].support, 3);
  ASSERT_TRUE(c[2].placed) << c[2].why_not;
  EXPECT_EQ(c[2].support, 2);
  EXPECT_LT((c[2].p_in_flange - scene.InFlange(scene.b_in_tool)).norm(), 0.1);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(c[2].excluded[i], i >= 2) << i;
  EXPECT_GT(c[2].distance_mm[3], 10.0);
}

TEST(SightingConsensusTest, WithoutAThirdTargetTheLookAlikeMakesTheTargetAmbiguous) {
  const Scene scene;
  std::mt19937_64 rng(4);
  std::vector<TargetSightings> tool = scene.Tool(rng);
  scene.AddBAndALookAlike(rng, &tool[2]);
  const std::vector<TargetConsensus> c = FindSightingConsensus(tool, 0, scene.sensor_from_base);
  EXPECT_FALSE(c[1].placed);
  EXPECT_TRUE(c[1].why_not.empty());  // never seen
  EXPECT_FALSE(c[2].placed);
  EXPECT_NE(c[2].why_not.find("two of its places"), std::string::npos) << c[2].why_not;
  for (bool e : c[2].excluded) EXPECT_TRUE(e);
}

TEST(SightingConsensusTest, ScenePicksThatLandAnywhereAreLeftOutEvenWhenTheyAreTheMajority) {
  const Scene scene;
  std::mt19937_64 rng(5);
  std::vector<TargetSightings> tool = scene.Tool(rng);
  for (int i = 0; i < 3; ++i)
    tool[2].points.push_back(scene.Sighting(i, scene.InFlange(scene.b_in_tool), rng));
  for (int i = 3; i < 7; ++i) {
    const Eigen::Vector3d elsewhere =
        Eigen::AngleAxisd(0.9 * i, Eigen::Vector3d::UnitZ()) * scene.b_in_tool;
    tool[2].points.push_back(scene.Sighting(i, scene.InFlange(elsewhere), rng));
  }
  const std::vector<TargetConsensus> c = FindSightingConsensus(tool, 0, scene.sensor_from_base);
  ASSERT_TRUE(c[2].placed) << c[2].why_not;
  EXPECT_EQ(c[2].support, 3);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(c[2].excluded[i], i >= 3) << i;
}

TEST(SightingConsensusTest, CleanSightingsWithKinematicScatterAreAllKept) {
  const Scene scene;
  std::mt19937_64 rng(6);
  std::vector<TargetSightings> tool = scene.Tool(rng);
  // 0.4 mm per axis: more than an uncalibrated arm moves a second target in the flange.
  for (int i = 0; i < 12; ++i) {
    tool[1].points.push_back(scene.Sighting(i, scene.InFlange(scene.a_in_tool), rng, 0.4));
    tool[2].points.push_back(scene.Sighting(i, scene.InFlange(scene.b_in_tool), rng, 0.4));
  }
  const std::vector<TargetConsensus> c = FindSightingConsensus(tool, 0, scene.sensor_from_base);
  for (int k = 1; k < 3; ++k) {
    ASSERT_TRUE(c[k].placed) << c[k].why_not;
    EXPECT_EQ(c[k].support, 12) << k;
  }
}

TEST(SightingConsensusTest, SightingsThatAgreeNowhereAreNotTrustedAndALoneOneIsKept) {
  const Scene scene;
  std::mt19937_64 rng(7);
  std::vector<TargetSightings> tool = scene.Tool(rng);
  for (int i = 0; i < 3; ++i)
    tool[2].points.push_back(
        scene.Sighting(i, scene.InFlange(scene.b_in_tool) + Eigen::Vector3d(0, 0, 5.0 * i), rng));
  tool[1].points.push_back(scene.Sighting(0, scene.InFlange(scene.a_in_tool), rng));
  const std::vector<TargetConsensus> c = FindSightingConsensus(tool, 0, scene.sensor_from_base);
  EXPECT_TRUE(c[1].placed) << c[1].why_not;
  EXPECT_FALSE(c[1].excluded.front());
  EXPECT_FALSE(c[2].placed);
  EXPECT_NE(c[2].why_not.find("no two of its 3 sightings"), std::string::npos) << c[2].why_not;
  for (bool e : c[2].excluded) EXPECT_TRUE(e);
}

}  // namespace
}  // namespace tcpcal
