// The disk-normal tool axis: exact on noise-free normals, sigma honest over Monte-Carlo trials
// of noisy normals, the cell's rotation error propagated, and bad input refused.
#include "tcpcal/calib/normal_axis.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/sim/synthetic_scene.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using ::testing::HasSubstr;

// The paper design; the disk's normal along the true axis (tilted 0.3 deg from flange z),
// seen in the sensor with isotropic angular noise sigma_deg.
std::vector<NormalSample> Normals(const Rigid3& sensor_from_base, const Eigen::Vector3d& axis,
                                  double sigma_deg, std::mt19937_64& rng) {
  std::normal_distribution<double> unit;
  std::vector<NormalSample> out;
  const TcpDesign design = PaperDesign();
  for (size_t i = 0; i < design.base_from_flange.size(); ++i) {
    const Eigen::Vector3d n =
        sensor_from_base.RotationMatrix() * (design.base_from_flange[i].RotationMatrix() * axis);
    const Eigen::Vector3d noise(unit(rng), unit(rng), unit(rng));
    const Eigen::Vector3d noisy =
        ExpSO3(noise * sigma_deg * kDegToRad / std::sqrt(2.0)) * n;  // 2 dof across n
    out.push_back({"p" + std::to_string(i), design.base_from_flange[i], noisy.normalized()});
  }
  return out;
}

Eigen::Vector3d TrueAxis() {
  return ExpSO3(Eigen::Vector3d(0.3 * kDegToRad, 0, 0)) * Eigen::Vector3d::UnitZ();
}

Rigid3 Cell() { return SyntheticSensorFromBase(PaperDesign(), SyntheticSceneOptions{}); }

TEST(NormalAxis, ExactOnNoiseFreeNormals) {
  std::mt19937_64 rng(1);
  const StatusOr<NormalAxisEstimate> e = EstimateAxisFromNormals(
      Normals(Cell(), TrueAxis(), 0.0, rng), Cell(), Eigen::Matrix3d::Zero());
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_LT((e->axis_in_flange - TrueAxis()).norm(), 1e-12);
  EXPECT_NEAR(e->angle_to_flange_z_deg, 0.3, 1e-9);
  EXPECT_EQ(e->poses, 12);
}

TEST(NormalAxis, SigmaMatchesTheScatterOfTheEstimates) {
  std::mt19937_64 rng(2);
  const double sigma_deg = 0.03;
  double sum_sq = 0.0, sum_reported = 0.0;
  const int trials = 400;
  for (int t = 0; t < trials; ++t) {
    const NormalAxisEstimate e =
        EstimateAxisFromNormals(Normals(Cell(), TrueAxis(), sigma_deg, rng), Cell(),
                                Eigen::Matrix3d::Zero())
            .value();
    const double angle =
        std::atan2(e.axis_in_flange.cross(TrueAxis()).norm(), e.axis_in_flange.dot(TrueAxis()));
    sum_sq += angle * angle;
    sum_reported += e.sigma_deg * e.sigma_deg;
  }
  const double rms_deg = std::sqrt(sum_sq / trials) / kDegToRad;
  // The mean of 12 directions with 2-dof noise sigma: sigma / sqrt(12).
  EXPECT_NEAR(rms_deg, sigma_deg / std::sqrt(12.0), 0.1 * sigma_deg / std::sqrt(12.0));
  EXPECT_NEAR(std::sqrt(sum_reported / trials), rms_deg, 0.1 * rms_deg);
}

TEST(NormalAxis, TheCellsRotationErrorAddsToSigma) {
  std::mt19937_64 rng(3);
  const std::vector<NormalSample> normals = Normals(Cell(), TrueAxis(), 0.0, rng);
  const double cell_sigma = 0.01 * kDegToRad;
  const NormalAxisEstimate e =
      EstimateAxisFromNormals(normals, Cell(),
                              Eigen::Matrix3d::Identity() * cell_sigma * cell_sigma)
          .value();
  EXPECT_GT(e.sigma_deg, 0.002);
  EXPECT_LT(e.sigma_deg, 0.01 * std::sqrt(2.0) + 1e-9);
}

TEST(NormalAxis, RefusesTooFewPosesAndNonUnitNormals) {
  std::mt19937_64 rng(4);
  std::vector<NormalSample> normals = Normals(Cell(), TrueAxis(), 0.0, rng);
  const std::vector<NormalSample> two(normals.begin(), normals.begin() + 2);
  EXPECT_THAT(EstimateAxisFromNormals(two, Cell(), Eigen::Matrix3d::Zero()).status().message(),
              HasSubstr("at least 3 poses"));
  normals[4].normal_in_sensor *= 2.0;
  EXPECT_THAT(EstimateAxisFromNormals(normals, Cell(), Eigen::Matrix3d::Zero()).status().message(),
              HasSubstr("pose p4: the disk normal is not a unit vector"));
}

}  // namespace
}  // namespace tcpcal
