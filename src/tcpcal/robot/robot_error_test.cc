#include "tcpcal/robot/robot_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/robot/irb2400.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

struct Moments {
  double mean = 0.0;
  double sigma = 0.0;
};

Moments SampleMoments(const std::vector<double>& x) {
  Moments m;
  for (double v : x) m.mean += v;
  m.mean /= x.size();
  for (double v : x) m.sigma += (v - m.mean) * (v - m.mean);
  m.sigma = std::sqrt(m.sigma / (x.size() - 1));
  return m;
}

// For n Gaussian draws, the sample sigma has relative standard error 1/sqrt(2n) and the mean
// has standard error sigma/sqrt(n). Tests allow 5 standard errors: a false alarm is ~1e-6.
void ExpectGaussian(const std::vector<double>& x, double sigma, const std::string& what) {
  const Moments m = SampleMoments(x);
  const double n = static_cast<double>(x.size());
  EXPECT_NEAR(m.mean, 0.0, 5.0 * sigma / std::sqrt(n)) << what;
  EXPECT_NEAR(m.sigma / sigma, 1.0, 5.0 / std::sqrt(2.0 * n)) << what;
}

TEST(RobotErrorTest, NormalDrawIsStandardNormal) {
  std::mt19937_64 rng(123);
  std::vector<double> x(200000);
  int beyond_2sigma = 0;
  for (double& v : x) {
    v = NormalDraw(rng);
    if (std::abs(v) > 2.0) ++beyond_2sigma;
  }
  ExpectGaussian(x, 1.0, "NormalDraw");
  // P(|z| > 2) = 0.0455; binomial standard error sqrt(p(1-p)/n) = 4.7e-4.
  EXPECT_NEAR(beyond_2sigma / static_cast<double>(x.size()), 0.0455, 5 * 4.7e-4);
}

TEST(RobotErrorTest, RepeatabilityNoiseHasItsConfiguredSigma) {
  RepeatabilityOptions options;  // 0.02 mm, 0.002 deg
  std::mt19937_64 rng(8);
  const int n = 20000;
  std::vector<std::vector<double>> t(3, std::vector<double>(n)), w(3, std::vector<double>(n));
  for (int i = 0; i < n; ++i) {
    const Rigid3 noise = DrawRepeatabilityNoise(options, rng);
    const Eigen::Vector3d rvec = noise.RotationVector();
    for (int a = 0; a < 3; ++a) {
      t[a][i] = noise.translation[a];
      w[a][i] = rvec[a];
    }
  }
  for (int a = 0; a < 3; ++a) {
    ExpectGaussian(t[a], options.position_sigma_mm, "translation axis " + std::to_string(a));
    ExpectGaussian(w[a], options.rotation_sigma_rad, "rotation axis " + std::to_string(a));
  }
}

TEST(RobotErrorTest, ControllerMovesScatterByTheRepeatabilitySigmaInTheBaseFrame) {
  // No kinematic errors: the true pose differs from the report only by the move's noise.
  SimulatedControllerOptions options;
  options.kinematic_errors = {0.0, 0.0, 0.0};
  options.repeatability.position_sigma_mm = 0.05;
  options.repeatability.rotation_sigma_rad = 0.005 * kDegToRad;
  options.seed = 4;
  SimulatedController controller(Irb2400(), options);
  Joints q_controller;
  q_controller << 0.2, 0.3, -0.1, 0.4, 0.8, -0.5;
  const int n = 10000;
  std::vector<std::vector<double>> dp(3, std::vector<double>(n)), dw(3, std::vector<double>(n));
  for (int i = 0; i < n; ++i) {
    const ControllerMove move = controller.Move(q_controller);
    const Rigid3& reported = move.reported_base_from_flange;
    const Rigid3& gt = move.gt_base_from_flange;
    const Eigen::Vector3d rvec =
        RotationVectorFromQuaternion(gt.rotation * reported.rotation.conjugate());
    for (int a = 0; a < 3; ++a) {
      dp[a][i] = gt.translation[a] - reported.translation[a];
      dw[a][i] = rvec[a];
    }
    // The recorded noise is exactly what separates the two.
    ASSERT_LT(TranslationDistance(reported * move.gt_noise, gt), 1e-12);
  }
  // Isotropic noise stays isotropic when rotated into the base frame.
  for (int a = 0; a < 3; ++a) {
    ExpectGaussian(dp[a], options.repeatability.position_sigma_mm,
                   "base axis " + std::to_string(a));
    ExpectGaussian(dw[a], options.repeatability.rotation_sigma_rad,
                   "base rot " + std::to_string(a));
  }
}

TEST(RobotErrorTest, ZeroSizeErrorsReproduceTheNominalChain) {
  SimulatedControllerOptions options;
  options.kinematic_errors = {0.0, 0.0, 0.0};
  options.repeatability = {0.0, 0.0};
  SimulatedController controller(Irb2400(), options);
  std::mt19937_64 rng(6);
  for (int i = 0; i < 500; ++i) {
    const Joints q_controller = controller.nominal_chain().ControllerFromSerialJoints(
        controller.nominal_chain().RandomJointsWithinLimits(rng));
    const ControllerMove move = controller.Move(q_controller);
    EXPECT_LT(TranslationDistance(move.reported_base_from_flange, move.gt_base_from_flange), 1e-12);
    EXPECT_LT(RotationDistance(move.reported_base_from_flange, move.gt_base_from_flange), 1e-15);
  }
}

TEST(RobotErrorTest, KinematicErrorsHaveTheirConfiguredSigmas) {
  const KinematicErrorOptions options{0.1, 0.01 * kDegToRad, 0.02 * kDegToRad};
  std::mt19937_64 rng(10);
  std::vector<double> lengths, twists, zeros;
  for (int robot = 0; robot < 2000; ++robot) {
    const KinematicErrors e = DrawKinematicErrors(options, rng);
    for (int k = 0; k < kNumJoints; ++k) {
      lengths.push_back(e.dh_delta[k].a_mm);
      lengths.push_back(e.dh_delta[k].d_mm);
      twists.push_back(e.dh_delta[k].alpha_rad);
      zeros.push_back(e.joint_zero_offset_controller_rad[k]);
      ASSERT_EQ(e.dh_delta[k].theta_offset_rad, 0.0);
    }
  }
  ExpectGaussian(lengths, options.length_sigma_mm, "DH lengths");
  ExpectGaussian(twists, options.twist_sigma_rad, "DH twists");
  ExpectGaussian(zeros, options.joint_zero_sigma_rad, "joint zeros");
}

TEST(RobotErrorTest, JointZeroOffsetsActOnControllerAxesThroughTheCoupling) {
  // Only joint zero offsets: the true chain at controller joints c must be the nominal chain
  // at c + offset. For the IRB 2400 an axis 2 offset therefore moves serial q2 but not the
  // forearm's angle to the horizontal.
  const SerialChain nominal = Irb2400();
  KinematicErrors errors;
  errors.joint_zero_offset_controller_rad << 0.01, 0.02, -0.03, 0.04, -0.05, 0.06;
  const SerialChain truth = ApplyKinematicErrors(nominal, errors);
  std::mt19937_64 rng(12);
  for (int i = 0; i < 200; ++i) {
    const Joints q_serial = nominal.RandomJointsWithinLimits(rng);
    const Joints q_controller = nominal.ControllerFromSerialJoints(q_serial);
    const Rigid3 expected = nominal.BaseFromFlange(
        nominal.SerialFromControllerJoints(q_controller + errors.joint_zero_offset_controller_rad));
    const Rigid3 actual = truth.BaseFromFlange(q_serial);
    EXPECT_LT(TranslationDistance(expected, actual), 1e-9);
    EXPECT_LT(RotationDistance(expected, actual), 1e-12);
  }
}

TEST(RobotErrorTest, DefaultErrorsMoveTheFlangeByAFewTenthsOfAMillimetre) {
  // The example sizes (0.1 mm, 0.01 deg) on a 1.5 m arm: each of ~12 length errors adds
  // 0.1 mm and each of ~12 angle errors ~0.26 mm at 1.5 m, so the flange error RMS over robots
  // should be ~1 mm / sqrt(3) per axis -- between 0.2 and 2 mm RMS in 3-D, never 0.
  std::mt19937_64 rng(13);
  const SerialChain nominal = Irb2400();
  double sum_sq = 0.0;
  const int robots = 200;
  for (int r = 0; r < robots; ++r) {
    const SerialChain truth = ApplyKinematicErrors(nominal, DrawKinematicErrors({}, rng));
    const Joints q = nominal.RandomJointsWithinLimits(rng);
    const double d = TranslationDistance(nominal.BaseFromFlange(q), truth.BaseFromFlange(q));
    sum_sq += d * d;
  }
  const double rms = std::sqrt(sum_sq / robots);
  EXPECT_GT(rms, 0.2);
  EXPECT_LT(rms, 2.0);
  RecordProperty("flange_rms_mm", std::to_string(rms));
}

TEST(RobotErrorTest, SameSeedSameRobotAndMoves) {
  SimulatedControllerOptions options;
  options.seed = 99;
  SimulatedController a(Irb2400(), options), b(Irb2400(), options);
  options.seed = 100;
  SimulatedController c(Irb2400(), options);
  Joints q_controller;
  q_controller << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  for (int i = 0; i < 5; ++i) {
    const ControllerMove ma = a.Move(q_controller), mb = b.Move(q_controller);
    const ControllerMove mc = c.Move(q_controller);
    EXPECT_EQ(ma.gt_base_from_flange.translation, mb.gt_base_from_flange.translation);
    EXPECT_EQ(ma.gt_base_from_flange.rotation.coeffs(), mb.gt_base_from_flange.rotation.coeffs());
    EXPECT_NE(ma.gt_base_from_flange.translation, mc.gt_base_from_flange.translation);
    // The report is nominal FK: identical whatever the robot's errors.
    EXPECT_EQ(ma.reported_base_from_flange.translation, mc.reported_base_from_flange.translation);
  }
}

TEST(RobotErrorDeathTest, NegativeSigmasAreRejected) {
  RepeatabilityOptions r;
  r.position_sigma_mm = -1.0;
  EXPECT_DEATH(r.Check(), "position_sigma_mm");
  KinematicErrorOptions k;
  k.twist_sigma_rad = std::nan("");
  EXPECT_DEATH(k.Check(), "twist_sigma_rad");
}

}  // namespace
}  // namespace tcpcal
