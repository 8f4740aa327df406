// The tool-axis check: its false-alarm rate at the stated significance (Monte-Carlo with the
// covariance it is given), its power against a 0.5 deg turn, and the tolerance rule.
#include "tcpcal/calib/tool_axis_deviation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using ::testing::HasSubstr;

Matrix6d RotationCovariance(double sigma_deg) {
  Matrix6d c = Matrix6d::Identity() * 1e-4;
  c.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * std::pow(sigma_deg * kDegToRad, 2);
  c(0, 1) = c(1, 0) = 0.3 * c(0, 0);  // correlated across the axis
  return c;
}

// A tool whose stored and current estimates scatter with the stated covariances about a truth
// turned by `turn_deg` about tool x.
struct Draw {
  Rigid3 reference, current;
};

Draw Sample(std::mt19937_64& rng, double sigma_deg, double turn_deg) {
  const Rigid3 truth =
      Rigid3::FromRotationVector(Eigen::Vector3d(0.1, -0.2, 0.7), Eigen::Vector3d(0.1, 0.2, 165.0));
  const Matrix6d cov = RotationCovariance(sigma_deg);
  const Eigen::Matrix3d l = cov.topLeftCorner<3, 3>().llt().matrixL();
  std::normal_distribution<double> unit;
  auto noisy = [&](const Rigid3& t) {
    const Eigen::Vector3d phi = l * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    return Rigid3(Eigen::Quaterniond(t.RotationMatrix() * ExpSO3(phi)), t.translation);
  };
  const Rigid3 turned(Eigen::Quaterniond(truth.RotationMatrix() *
                                         ExpSO3(Eigen::Vector3d(turn_deg * kDegToRad, 0, 0))),
                      truth.translation);
  return {noisy(truth), noisy(turned)};
}

TEST(ToolAxisDeviation, FalseAlarmRateIsTheSignificance) {
  std::mt19937_64 rng(11);
  ToolAxisDeviationOptions options;
  options.tolerance_deg = 0.0;  // the statistical test alone
  const Matrix6d cov = RotationCovariance(0.05);
  int alarms = 0;
  const int trials = 4000;
  for (int t = 0; t < trials; ++t) {
    const Draw d = Sample(rng, 0.05, 0.0);
    if (!CompareToolAxis(d.current, cov, d.reference, cov, Eigen::Vector3d::UnitZ(), options)
             .passed)
      ++alarms;
  }
  // Binomial(4000, 0.01): mean 40, sigma 6.3.
  EXPECT_GT(alarms, 40 - 4 * 6.3);
  EXPECT_LT(alarms, 40 + 4 * 6.3);
}

TEST(ToolAxisDeviation, DetectsAHalfDegreeTurnAndReportsIt) {
  std::mt19937_64 rng(12);
  const Matrix6d cov = RotationCovariance(0.02);
  const Draw d = Sample(rng, 0.02, 0.5);
  const ToolAxisDeviation r =
      CompareToolAxis(d.current, cov, d.reference, cov, Eigen::Vector3d::UnitZ(), {});
  EXPECT_FALSE(r.passed);
  EXPECT_NEAR(r.angle_deg, 0.5, 5 * 0.02 * std::sqrt(2.0));
  EXPECT_THAT(r.verdict, HasSubstr("the tool axis turned"));
  EXPECT_TRUE(r.warning.empty());
  // A turn about the axis itself does not move it.
  const Rigid3 spun(Eigen::Quaterniond(d.reference.RotationMatrix() *
                                       ExpSO3(Eigen::Vector3d(0, 0, 2.0 * kDegToRad))),
                    d.reference.translation);
  const ToolAxisDeviation s =
      CompareToolAxis(spun, cov, d.reference, cov, Eigen::Vector3d::UnitZ(), {});
  EXPECT_TRUE(s.passed);
  EXPECT_LT(s.angle_deg, 1e-9);
}

TEST(ToolAxisDeviation, ATurnWithinToleranceOrNoisePasses) {
  std::mt19937_64 rng(13);
  ToolAxisDeviationOptions options;
  options.tolerance_deg = 1.0;
  const Matrix6d cov = RotationCovariance(0.03);
  const Draw d = Sample(rng, 0.03, 0.5);
  const ToolAxisDeviation within =
      CompareToolAxis(d.current, cov, d.reference, cov, Eigen::Vector3d::UnitZ(), options);
  EXPECT_TRUE(within.passed);
  EXPECT_THAT(within.verdict, HasSubstr("within the tolerance"));
  const Matrix6d noisy = RotationCovariance(2.0);
  const ToolAxisDeviation unresolved =
      CompareToolAxis(d.current, noisy, d.reference, noisy, Eigen::Vector3d::UnitZ(), {});
  EXPECT_TRUE(unresolved.passed);
  EXPECT_THAT(unresolved.warning, HasSubstr("cannot resolve the angle tolerance"));
}

}  // namespace
}  // namespace tcpcal
