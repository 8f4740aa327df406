#include "tcpcal/controller/vendor_pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "tcpcal/geometry/euler.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

constexpr PoseConvention kAll[] = {PoseConvention::kAbb, PoseConvention::kKuka,
                                   PoseConvention::kFanuc, PoseConvention::kYaskawa,
                                   PoseConvention::kUr};

// The issue's test vectors are printed to six decimals: half a unit of the last place, plus room
// for the rounding of the reference numbers themselves.
constexpr double kVectorTol = 1e-6;

// Through numbers nothing is rounded: only a few ulp of products and atan2s remain.
constexpr double kNumbersRotationTol = 1e-12;     // rad
constexpr double kNumbersTranslationTol = 1e-10;  // mm, on coordinates up to 2000 mm

// Through six-decimal text the rounding of every printed number is half a unit in the sixth
// decimal, h = 5e-7 (in the number's unit), so:
constexpr double kHalfUlp6 = 5e-7;
// - translation: |dt| <= sqrt(3) h, in mm (metres for UR, i.e. 1000x that in mm);
const double kTextTranslationTolMm = std::sqrt(3.0) * kHalfUlp6 * (1.0 + 1e-6);
const double kUrTextTranslationTolMm = 1000.0 * kTextTranslationTolMm;
// - ABB quaternion: |dq| <= sqrt(4) h, and the angle between q and the normalised q + dq is at
//   most 2 |dq| (the angle is twice the quaternion's half angle);
const double kAbbTextRotationTol = 2.0 * 2.0 * kHalfUlp6 * (1.0 + 1e-6);
// - Euler: each angle off by h degrees, and R = Rz(a) Ry(b) Rx(c) moves by at most the sum of
//   the three (triangle inequality for the angle metric), also at gimbal lock;
const double kEulerTextRotationTol = 3.0 * kHalfUlp6 * kDegToRad * (1.0 + 1e-6);
// - UR rotation vector: |d rvec| <= sqrt(3) h and |Exp(v + d) Exp(v)^-1| <= |d| (the SO(3)
//   Jacobians have singular values <= 1), plus the half-turn sign choice, <= 2e-9 rad.
const double kUrTextRotationTol = std::sqrt(3.0) * kHalfUlp6 + 2.0 * kUrHalfTurnTolerance;

double TextRotationTol(PoseConvention c) {
  switch (c) {
    case PoseConvention::kAbb:
      return kAbbTextRotationTol;
    case PoseConvention::kUr:
      return kUrTextRotationTol;
    default:
      return kEulerTextRotationTol;
  }
}
double TextTranslationTolMm(PoseConvention c) {
  return c == PoseConvention::kUr ? kUrTextTranslationTolMm : kTextTranslationTolMm;
}

std::vector<double> Concat(const Eigen::Vector3d& a, const std::vector<double>& b) {
  std::vector<double> out = {a.x(), a.y(), a.z()};
  out.insert(out.end(), b.begin(), b.end());
  return out;
}

void ExpectNumbersNear(const std::vector<double>& actual, const std::vector<double>& expected,
                       double tol, const std::string& what) {
  ASSERT_EQ(actual.size(), expected.size()) << what;
  for (size_t i = 0; i < actual.size(); ++i) {
    EXPECT_NEAR(actual[i], expected[i], tol) << what << " number " << i;
  }
}

Rigid3 RandomRigid(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(-2000.0, 2000.0);
  return Rigid3(Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized(),
                Eigen::Vector3d(u(rng), u(rng), u(rng)));
}

// Runs `f`, which must throw InputError whose message contains every one of `parts`.
void ExpectInputError(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no InputError; expected one mentioning '" << parts.front() << "'";
  } catch (const InputError& e) {
    const std::string message = e.what();
    for (const std::string& part : parts) {
      EXPECT_NE(message.find(part), std::string::npos)
          << "message '" << message << "' lacks '" << part << "'";
    }
  }
}

void ExpectParseError(PoseConvention c, const std::string& text,
                      const std::vector<std::string>& parts) {
  std::vector<std::string> all = {"poses.txt:7: ", PoseConventionDisplayName(c)};
  all.insert(all.end(), parts.begin(), parts.end());
  SCOPED_TRACE(text);
  ExpectInputError([&] { ParseVendorPose(c, text, "poses.txt:7"); }, all);
}

// ---------------------------------------------------------------------------------------------

TEST(VendorPoseTest, ConventionNamesRoundTrip) {
  for (PoseConvention c : kAll) {
    EXPECT_EQ(ParsePoseConvention(PoseConventionName(c)), c);
    EXPECT_EQ(ParsePoseConvention(PoseConventionDisplayName(c)), c);  // case-insensitive
    EXPECT_EQ(VendorPoseFieldNames(c).size(), c == PoseConvention::kAbb ? 7u : 6u);
  }
  ExpectInputError([] { ParsePoseConvention("staubli", "--convention"); },
                   {"--convention", "'staubli'", "abb, kuka, fanuc, yaskawa or ur"});
}

TEST(VendorPoseTest, QuarterTurnAboutZ) {
  const Eigen::Vector3d t_mm(100.0, -200.0, 300.0);
  const Rigid3 rz90(QuaternionFromRotationVector({0.0, 0.0, M_PI / 2}), t_mm);
  const std::vector<std::pair<PoseConvention, std::vector<double>>> expected = {
      {PoseConvention::kAbb, Concat(t_mm, {0.707107, 0, 0, 0.707107})},
      {PoseConvention::kKuka, Concat(t_mm, {90, 0, 0})},
      {PoseConvention::kFanuc, Concat(t_mm, {0, 0, 90})},
      {PoseConvention::kYaskawa, Concat(t_mm, {0, 0, 90})},
      {PoseConvention::kUr, Concat(t_mm / 1000.0, {0, 0, 1.570796})},
  };
  for (const auto& [c, numbers] : expected) {
    ExpectNumbersNear(ToVendorPoseNumbers(rz90, c), numbers, kVectorTol, PoseConventionName(c));
    // And back from the six-decimal reference numbers.
    const Rigid3 back = FromVendorPoseNumbers(c, numbers);
    EXPECT_LT(RotationDistance(back, rz90), 2 * kVectorTol) << PoseConventionName(c);
    EXPECT_LT(TranslationDistance(back, rz90), kVectorTol) << PoseConventionName(c);
  }
}

TEST(VendorPoseTest, KukaThirtyTwentyTen) {
  const Eigen::Vector3d t_mm(1.0, 2.0, 3.0);
  const Rigid3 pose = FromVendorPoseNumbers(PoseConvention::kKuka, Concat(t_mm, {30, 20, 10}));
  // Cross-check the convention against Eigen's own elementary rotations.
  const Eigen::Quaterniond eigen_zyx = Eigen::AngleAxisd(30 * kDegToRad, Eigen::Vector3d::UnitZ()) *
                                       Eigen::AngleAxisd(20 * kDegToRad, Eigen::Vector3d::UnitY()) *
                                       Eigen::AngleAxisd(10 * kDegToRad, Eigen::Vector3d::UnitX());
  EXPECT_LT(AngleBetween(pose.rotation, eigen_zyx), 1e-15);
  const std::vector<std::pair<PoseConvention, std::vector<double>>> expected = {
      {PoseConvention::kAbb, Concat(t_mm, {0.951549, 0.038135, 0.189308, 0.239298})},
      {PoseConvention::kKuka, Concat(t_mm, {30, 20, 10})},
      {PoseConvention::kFanuc, Concat(t_mm, {10, 20, 30})},
      {PoseConvention::kYaskawa, Concat(t_mm, {10, 20, 30})},
      {PoseConvention::kUr, Concat(t_mm / 1000.0, {0.077525, 0.384852, 0.486479})},
  };
  for (const auto& [c, numbers] : expected) {
    ExpectNumbersNear(ToVendorPoseNumbers(pose, c), numbers, kVectorTol, PoseConventionName(c));
    EXPECT_LT(RotationDistance(FromVendorPoseNumbers(c, numbers), pose), 2 * kVectorTol);
  }
}

TEST(VendorPoseTest, HalfTurnAboutX) {
  for (const Rigid3& rx180 :
       {FromVendorPoseNumbers(PoseConvention::kKuka, {0, 0, 0, 0, 0, 180}),
        FromVendorPoseNumbers(PoseConvention::kFanuc, {0, 0, 0, 180, 0, 0}),
        FromVendorPoseNumbers(PoseConvention::kUr, {0, 0, 0, -M_PI, 0, 0}),
        Rigid3(QuaternionFromRotationVector({M_PI, 0, 0}), Eigen::Vector3d::Zero())}) {
    ExpectNumbersNear(ToVendorPoseNumbers(rx180, PoseConvention::kAbb), {0, 0, 0, 0, 1, 0, 0},
                      kVectorTol, "abb");
    ExpectNumbersNear(ToVendorPoseNumbers(rx180, PoseConvention::kKuka), {0, 0, 0, 0, 0, 180},
                      kVectorTol, "kuka");
    // The canonical vector: +pi x, whichever sign it came in with.
    ExpectNumbersNear(ToVendorPoseNumbers(rx180, PoseConvention::kUr), {0, 0, 0, M_PI, 0, 0}, 1e-12,
                      "ur");
    EXPECT_EQ(FormatVendorPose(rx180, PoseConvention::kAbb),
              "[[0.000000,0.000000,0.000000],[0.000000,1.000000,0.000000,0.000000]]");
  }
}

TEST(VendorPoseTest, GimbalLockIsStable) {
  // Ry(90) from the rounded ABB quaternion, from the exact rotation vector, and from KUKA.
  for (const Rigid3& ry90 :
       {ParseVendorPose(PoseConvention::kAbb, "[[0,0,0],[0.707107,0,0.707107,0]]"),
        Rigid3(QuaternionFromRotationVector({0, M_PI / 2, 0}), Eigen::Vector3d::Zero()),
        FromVendorPoseNumbers(PoseConvention::kKuka, {0, 0, 0, 0, 90, 0})}) {
    ExpectNumbersNear(ToVendorPoseNumbers(ry90, PoseConvention::kKuka), {0, 0, 0, 0, 90, 0},
                      kVectorTol, "kuka");
    ExpectNumbersNear(ToVendorPoseNumbers(ry90, PoseConvention::kFanuc), {0, 0, 0, 0, 90, 0},
                      kVectorTol, "fanuc");
    EXPECT_EQ(FormatVendorPose(ry90, PoseConvention::kKuka),
              "{X 0.000000,Y 0.000000,Z 0.000000,A 0.000000,B 90.000000,C 0.000000}");
  }
  // Nudged by 1e-12 rad in random directions, the angles stay put instead of jumping.
  std::mt19937 rng(21);
  std::normal_distribution<double> n(0.0, 1e-12);
  const Rigid3 locked = FromVendorPoseNumbers(PoseConvention::kKuka, {0, 0, 0, 40, -90, 0});
  for (int i = 0; i < 100; ++i) {
    const Rigid3 nudged =
        locked * Rigid3::FromRotationVector({n(rng), n(rng), n(rng)}, Eigen::Vector3d::Zero());
    ExpectNumbersNear(ToVendorPoseNumbers(nudged, PoseConvention::kKuka), {0, 0, 0, 40, -90, 0},
                      kVectorTol, "nudged");
  }
  // Close to, but not at, gimbal lock: the rotation is reproduced.
  for (double off_deg : {1e-9, 1e-6, 1e-4}) {
    const Rigid3 near =
        FromVendorPoseNumbers(PoseConvention::kKuka, {0, 0, 0, 30, 90.0 - off_deg, 10});
    const Rigid3 back = FromVendorPoseNumbers(PoseConvention::kKuka,
                                              ToVendorPoseNumbers(near, PoseConvention::kKuka));
    EXPECT_LT(RotationDistance(back, near), 2.0 * kGimbalLockCosine) << off_deg;
  }
}

class VendorPoseRoundTripTest : public ::testing::TestWithParam<PoseConvention> {};

TEST_P(VendorPoseRoundTripTest, RandomPosesThroughNumbersAndText) {
  const PoseConvention c = GetParam();
  std::mt19937 rng(1234);
  double worst_text_rotation = 0.0;
  double worst_text_translation = 0.0;
  for (int i = 0; i < 10000; ++i) {
    const Rigid3 pose = RandomRigid(rng);
    const Rigid3 via_numbers = FromVendorPoseNumbers(c, ToVendorPoseNumbers(pose, c));
    ASSERT_LT(RotationDistance(via_numbers, pose), kNumbersRotationTol);
    ASSERT_LT(TranslationDistance(via_numbers, pose), kNumbersTranslationTol);
    const std::string text = FormatVendorPose(pose, c);
    const Rigid3 via_text = ParseVendorPose(c, text, "round trip");
    worst_text_rotation = std::max(worst_text_rotation, RotationDistance(via_text, pose));
    worst_text_translation = std::max(worst_text_translation, TranslationDistance(via_text, pose));
    ASSERT_LT(RotationDistance(via_text, pose), TextRotationTol(c)) << text;
    ASSERT_LT(TranslationDistance(via_text, pose), TextTranslationTolMm(c)) << text;
  }
  // The bounds are not vacuous: rounding does reach a fair part of them.
  EXPECT_GT(worst_text_rotation, 0.2 * TextRotationTol(c));
  EXPECT_GT(worst_text_translation, 0.2 * TextTranslationTolMm(c));
}

INSTANTIATE_TEST_SUITE_P(AllConventions, VendorPoseRoundTripTest, ::testing::ValuesIn(kAll),
                         [](const ::testing::TestParamInfo<PoseConvention>& info) {
                           return std::string(PoseConventionName(info.param));
                         });

TEST(VendorPoseTest, VendorNumbersInCanonicalRangesRoundTrip) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> t(-1500.0, 1500.0);
  std::uniform_real_distribution<double> ac(-179.9, 179.9);
  std::uniform_real_distribution<double> b(-89.9, 89.9);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> angle(0.0, M_PI - 1e-6);
  for (int i = 0; i < 10000; ++i) {
    const Eigen::Vector3d t_mm(t(rng), t(rng), t(rng));
    const Eigen::Vector3d abc(ac(rng), b(rng), ac(rng));
    ExpectNumbersNear(
        ToVendorPoseNumbers(
            FromVendorPoseNumbers(PoseConvention::kKuka, Concat(t_mm, {abc[0], abc[1], abc[2]})),
            PoseConvention::kKuka),
        Concat(t_mm, {abc[0], abc[1], abc[2]}), 1e-9, "kuka");
    for (PoseConvention c : {PoseConvention::kFanuc, PoseConvention::kYaskawa}) {
      const std::vector<double> numbers = Concat(t_mm, {abc[2], abc[1], abc[0]});
      ExpectNumbersNear(ToVendorPoseNumbers(FromVendorPoseNumbers(c, numbers), c), numbers, 1e-9,
                        PoseConventionName(c));
    }
    Eigen::Quaterniond q(std::abs(n(rng)) + 1e-3, n(rng), n(rng), n(rng));
    q.normalize();
    const std::vector<double> abb = Concat(t_mm, {q.w(), q.x(), q.y(), q.z()});
    ExpectNumbersNear(
        ToVendorPoseNumbers(FromVendorPoseNumbers(PoseConvention::kAbb, abb), PoseConvention::kAbb),
        abb, 1e-12, "abb");
    const Eigen::Vector3d rvec = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized() * angle(rng);
    const std::vector<double> ur = Concat(t_mm / 1000.0, {rvec.x(), rvec.y(), rvec.z()});
    ExpectNumbersNear(
        ToVendorPoseNumbers(FromVendorPoseNumbers(PoseConvention::kUr, ur), PoseConvention::kUr),
        ur, 1e-9, "ur");
  }
}

TEST(VendorPoseTest, SmallAngles) {
  const Eigen::Vector3d axis = Eigen::Vector3d(2, -3, 6).normalized();
  for (double theta : {0.0, 1e-15, 1e-12, 1e-9, 1e-6}) {
    const Rigid3 pose = Rigid3::FromRotationVector(axis * theta, Eigen::Vector3d(1, 2, 3));
    const std::vector<double> ur = ToVendorPoseNumbers(pose, PoseConvention::kUr);
    EXPECT_LT((Eigen::Vector3d(ur[3], ur[4], ur[5]) - axis * theta).norm(), 1e-15 + 1e-12 * theta);
    const std::vector<double> abb = ToVendorPoseNumbers(pose, PoseConvention::kAbb);
    EXPECT_LT((Eigen::Vector3d(abb[4], abb[5], abb[6]) - axis * (theta / 2)).norm(), 1e-15);
    // For small angles Z-Y-X Euler angles are the rotation vector's components, in degrees.
    const std::vector<double> kuka = ToVendorPoseNumbers(pose, PoseConvention::kKuka);
    const Eigen::Vector3d abc_rad = Eigen::Vector3d(kuka[3], kuka[4], kuka[5]) * kDegToRad;
    EXPECT_LT((abc_rad - Eigen::Vector3d(axis.z(), axis.y(), axis.x()) * theta).norm(),
              1e-15 + theta * theta);
    for (PoseConvention c : kAll) {
      const std::string text = FormatVendorPose(pose, c);
      EXPECT_EQ(text.find("-0.000000"), std::string::npos) << text;
      EXPECT_LT(RotationDistance(ParseVendorPose(c, text), pose), TextRotationTol(c) + theta);
    }
  }
}

TEST(VendorPoseTest, HalfTurnsHaveOneRepresentation) {
  // Of v and -v at theta ~ pi, the one whose first significant component is positive.
  const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> axes = {
      {{1, 0, 0}, {1, 0, 0}},           {{0, -1, 0}, {0, 1, 0}},          {{0, 0, -1}, {0, 0, 1}},
      {{-0.6, 0.8, 0}, {0.6, -0.8, 0}}, {{0, 0.6, -0.8}, {0, 0.6, -0.8}},
  };
  for (const auto& [axis, canonical_axis] : axes) {
    for (double eps : {0.0, 1e-12, 1e-10}) {
      const double theta = M_PI - eps;
      const Rigid3 plus = Rigid3::FromRotationVector(axis * theta, Eigen::Vector3d::Zero());
      const Rigid3 minus = Rigid3::FromRotationVector(-axis * theta, Eigen::Vector3d::Zero());
      for (const Rigid3& pose : {plus, minus}) {
        const std::vector<double> ur = ToVendorPoseNumbers(pose, PoseConvention::kUr);
        EXPECT_LT((Eigen::Vector3d(ur[3], ur[4], ur[5]) - canonical_axis * theta).norm(), 1e-12)
            << axis.transpose() << " eps " << eps;
        EXPECT_LT(RotationDistance(FromVendorPoseNumbers(PoseConvention::kUr, ur), pose),
                  2 * eps + 1e-12);
        // The ABB quaternion's sign is free at w = 0: the same rule, exactly the same rotation.
        const std::vector<double> abb = ToVendorPoseNumbers(pose, PoseConvention::kAbb);
        EXPECT_LT((Eigen::Vector3d(abb[4], abb[5], abb[6]) - canonical_axis).norm(), 1e-9);
        EXPECT_LT(RotationDistance(FromVendorPoseNumbers(PoseConvention::kAbb, abb), pose), 1e-12);
      }
      for (PoseConvention c : kAll) {
        EXPECT_EQ(FormatVendorPose(plus, c), FormatVendorPose(minus, c))
            << PoseConventionName(c) << " " << axis.transpose() << " eps " << eps;
      }
    }
  }
  // Outside the tolerance the two are different rotations and stay different vectors.
  const Eigen::Vector3d axis(0, -1, 0);
  const double theta = M_PI - 1e-6;
  const std::vector<double> ur = ToVendorPoseNumbers(
      Rigid3::FromRotationVector(axis * theta, Eigen::Vector3d::Zero()), PoseConvention::kUr);
  EXPECT_LT((Eigen::Vector3d(ur[3], ur[4], ur[5]) - axis * theta).norm(), 1e-12);
  // Euler angles at a half turn: Ry(180) = Rz(180) Rx(180).
  ExpectNumbersNear(
      ToVendorPoseNumbers(Rigid3::FromRotationVector({0, M_PI, 0}, Eigen::Vector3d::Zero()),
                          PoseConvention::kKuka),
      {0, 0, 0, 180, 0, 180}, 1e-9, "kuka ry180");
}

TEST(VendorPoseTest, FormatsInEachVendorsSyntax) {
  const Rigid3 pose = FromVendorPoseNumbers(PoseConvention::kKuka, {600, -500, 225.3, 30, 20, 10});
  EXPECT_EQ(FormatVendorPose(pose, PoseConvention::kAbb),
            "[[600.000000,-500.000000,225.300000],[0.951549,0.038135,0.189308,0.239298]]");
  EXPECT_EQ(FormatVendorPose(pose, PoseConvention::kKuka),
            "{X 600.000000,Y -500.000000,Z 225.300000,A 30.000000,B 20.000000,C 10.000000}");
  EXPECT_EQ(FormatVendorPose(pose, PoseConvention::kFanuc),
            "X 600.000000 Y -500.000000 Z 225.300000 W 10.000000 P 20.000000 R 30.000000");
  EXPECT_EQ(FormatVendorPose(pose, PoseConvention::kYaskawa),
            "X 600.000000 Y -500.000000 Z 225.300000 Rx 10.000000 Ry 20.000000 Rz 30.000000");
  EXPECT_EQ(FormatVendorPose(pose, PoseConvention::kUr),
            "p[0.600000,-0.500000,0.225300,0.077525,0.384852,0.486479]");
  // Whatever the magnitude, all digits are printed (no truncation, no exponent).
  const Rigid3 far(Eigen::Quaterniond::Identity(), {-1e300, 0, 0});
  const std::string text = FormatVendorPose(far, PoseConvention::kKuka);
  EXPECT_EQ(text.find('e'), std::string::npos) << text;
  // Reading it back is refused: no cell is that large (kMaxInputPosition_mm).
  EXPECT_THROW(ParseVendorPose(PoseConvention::kKuka, text), InputError);
}

// ---------------------------------------------------------------------------------------------
// Parsing what users paste

void ExpectPose(const Rigid3& actual, const Rigid3& expected, double rotation_tol = 1e-12) {
  EXPECT_LT(RotationDistance(actual, expected), rotation_tol);
  EXPECT_LT(TranslationDistance(actual, expected), 1e-9);
}

TEST(VendorPoseTest, ParsesAbbPosesRobtargetsAndTooldata) {
  const Rigid3 expected(Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5), {600, 500, 225.3});
  for (const char* text : {
           "[[600,500,225.3],[0.5,0.5,-0.5,0.5]]",
           " [ [ 6E2 , +500.0 , 225.3 ] ,\n [ 0.5 , 0.5 , -0.5 , 0.5 ] ] ",
           "[[600,500,225.3],[0.5,0.5,-0.5,0.5],[1,1,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]]",
           "CONST robtarget p1:=[[600,500,225.3],[0.5,0.5,-0.5,0.5],[1,1,0,0],"
           "[9E9,9E9,9E9,9E9,9E9,9E9]];",
           "LOCAL PERS robtarget pHome := [[600,500,225.3],[0.5,0.5,-0.5,0.5],[-1,0,-1,0],"
           "[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]]; ! taught 2024",
           "VAR pose frame1:=[[600,500,225.3],[0.5,0.5,-0.5,0.5]];",
           "PERS tooldata tool1:=[TRUE,[[600,500,225.3],[0.5,0.5,-0.5,0.5]],"
           "[1.2,[0,0,50],[1,0,0,0],0,0,0]];",
           "[FALSE,[[600,500,225.3],[0.5,0.5,-0.5,0.5]],[1,[0,0,1],[1,0,0,0],0,0,0]]",
       }) {
    SCOPED_TRACE(text);
    ExpectPose(ParseVendorPose(PoseConvention::kAbb, text), expected);
  }
  // A six-decimal quaternion is normalised, not rejected.
  ExpectPose(ParseVendorPose(PoseConvention::kAbb, "[[0,0,0],[0.707107,0,0,0.707107]]"),
             Rigid3(QuaternionFromRotationVector({0, 0, M_PI / 2}), Eigen::Vector3d::Zero()), 2e-6);
}

TEST(VendorPoseTest, ParsesKukaAggregatesAndDeclarations) {
  const Rigid3 expected = FromVendorPoseNumbers(PoseConvention::kKuka, {1.5, -2, 3, 4, 5, 6});
  for (const char* text : {
           "{X 1.5,Y -2,Z 3,A 4,B 5,C 6}",
           "{X 1.500000,Y -2.000000,Z 3.000000,A 4.000000,B 5.000000,C 6.000000}",
           "{C 6, B 5, A 4, Z 3, Y -2, X 1.5}",
           "{X1.5,Y-2,Z3,A4,B5,C6}",
           "{x 1.5,y -2,z 3,a 4,b 5,c 6}",
           "DECL E6POS XP1={X 1.5,Y -2,Z 3,A 4,B 5,C 6,S 2,T 35,E1 0,E2 0,E3 0,E4 0,E5 0,E6 0}",
           "DECL FRAME base1 = {X 1.5, Y -2, Z 3, A 4, B 5, C 6} ; measured",
           "TOOL_DATA[1]={X 1.5,Y -2,Z 3,A 4,B 5,C 6}",
           "$TOOL={E6POS: X 1.5,Y -2,Z 3,A 4,B 5,C 6,S 6,T 27}",
       }) {
    SCOPED_TRACE(text);
    ExpectPose(ParseVendorPose(PoseConvention::kKuka, text), expected);
  }
}

TEST(VendorPoseTest, ParsesFanucAndYaskawaKeyValues) {
  const Rigid3 expected =
      FromVendorPoseNumbers(PoseConvention::kFanuc, {100, 200, -300, 180, 0, 45});
  for (const char* text : {
           "X 100 Y 200 Z -300 W 180 P 0 R 45",
           "X = 100.000 mm, Y = 200.000 mm, Z = -300.000 mm,\n"
           "W = 180.000 deg, P = 0.000 deg, R = 45.000 deg",
           "R=45,P=0,W=180,Z=-300,Y=200,X=100",
           "X100 Y200 Z-300 W180 P0 R45",
       }) {
    SCOPED_TRACE(text);
    ExpectPose(ParseVendorPose(PoseConvention::kFanuc, text), expected);
  }
  // Yaskawa's Rx, Ry, Rz are Fanuc's W, P, R.
  for (const char* text : {"X 100 Y 200 Z -300 Rx 180 Ry 0 Rz 45",
                           "x=100.0 mm, y=200.0 mm, z=-300.0 mm, rx=180 deg, ry=0 deg, rz=45 deg",
                           "Rz 45 Ry 0 Rx 180 X 100 Y 200 Z -300"}) {
    SCOPED_TRACE(text);
    ExpectPose(ParseVendorPose(PoseConvention::kYaskawa, text), expected);
  }
}

TEST(VendorPoseTest, ParsesUrPoses) {
  const Rigid3 expected = Rigid3::FromRotationVector({0.1, -0.2, 3.0}, {400, -120.5, 15});
  for (const char* text : {
           "p[0.4,-0.1205,0.015,0.1,-0.2,3.0]",
           "  p[ 0.400000 , -0.120500 , 0.015000 , 0.100000 , -0.200000 , 3.000000 ]  ",
           "set_tcp(p[0.4,-0.1205,0.015,0.1,-0.2,3.0])",
           "tcp_pose = p[0.4,-0.1205,0.015,0.1,-0.2,3] # from the pendant",
           "p[4e-1,-1.205e-1,1.5e-2,+0.1,-0.2,3]",
       }) {
    SCOPED_TRACE(text);
    ExpectPose(ParseVendorPose(PoseConvention::kUr, text), expected, 1e-12);
  }
}

TEST(VendorPoseTest, ParseErrorsSayWhatIsWrong) {
  const PoseConvention abb = PoseConvention::kAbb;
  ExpectParseError(abb, "", {"empty"});
  ExpectParseError(abb, "[[1,2],[1,0,0,0]]", {"field trans", "[x,y,z]"});
  ExpectParseError(abb, "[[1,2,3],[1,0,0]]", {"field rot", "[q1,q2,q3,q4]"});
  ExpectParseError(abb, "[[1,2,3],[1,0,0,0]", {"expected ']'", "end of the text"});
  ExpectParseError(abb, "[[1,2,x3],[1,0,0,0]]", {"field z", "'x3'"});
  ExpectParseError(abb, "[[1,2,3],[1,0,0,0]] junk", {"after the literal", "junk"});
  ExpectParseError(abb, "[[0,0,0],[0.9,0,0,0]]", {"norm 0.9", "unit quaternion", "q1 = w"});
  ExpectParseError(abb, "[[0,0,0],[0.5,0.5,0.5,0.5,0.5]]", {"field rot"});
  ExpectParseError(abb, "CONST jointtarget j1:=[[0,0,0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];",
                   {"'jointtarget'"});
  ExpectParseError(abb, "[[1,2,3],[1,0,0,0],[0,0,0,0]]", {"tooldata", "3"});
  ExpectParseError(abb, "[[1,2,3],[1,0,0,0],[0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]]", {"field robconf"});
  ExpectParseError(abb, "[[1,2,3],[1,0,0,0],[0,0,0,0],[9E9]]", {"field extax"});
  ExpectParseError(abb, std::string(20, '[') + std::string(20, ']'), {"nested"});
  ExpectParseError(abb, "[[1,2,nan],[1,0,0,0]]", {"field z", "finite"});

  const PoseConvention kuka = PoseConvention::kKuka;
  ExpectParseError(kuka, "X 1,Y 2,Z 3,A 4,B 5,C 6", {"aggregate"});
  ExpectParseError(kuka, "{X 1,Y 2,Z 3,A 4,B 5}", {"field C", "missing"});
  ExpectParseError(kuka, "{X 1,Y 2,Z 3,A 4,B 5,C 6,X 7}", {"field X", "twice"});
  ExpectParseError(kuka, "{X 1,Y 2,Z 3,A four,B 5,C 6}", {"field A", "'four'"});
  ExpectParseError(kuka, "{X 1,Y 2,,Z 3,A 4,B 5,C 6}", {"empty entry"});
  ExpectParseError(kuka, "{X 1,Y 2,Z 3,A 4,B 5,C 6", {"missing '}'"});
  ExpectParseError(kuka, "{X 1,Y 2,Z 3,A 4,B 5,C 6} X", {"after '}'"});
  ExpectParseError(kuka, "DECL E6AXIS XHOME={A1 0,A2 -90,A3 90,A4 0,A5 0,A6 0}", {"axis"});
  ExpectParseError(kuka, "{A1 0,A2 -90,A3 90,A4 0,A5 0,A6 0}", {"axis (joint)"});
  ExpectParseError(kuka, "DECL INT XP1={X 1,Y 2,Z 3,A 4,B 5,C 6}", {"'INT'"});

  const PoseConvention fanuc = PoseConvention::kFanuc;
  ExpectParseError(fanuc, "X 1 Y 2 Z 3 W 4 P 5", {"field R", "missing"});
  ExpectParseError(fanuc, "X 1 Y 2 Z 3 W 4 P 5 R 6 Q 7",
                   {"unknown key 'Q'", "one of X, Y, Z, W, P, R"});
  ExpectParseError(fanuc, "X 1 Y 2 Z 3 W 4 rad P 5 R 6", {"field W", "'rad'", "in deg"});
  ExpectParseError(fanuc, "X 1 m Y 2 Z 3 W 4 P 5 R 6", {"field X", "in mm"});
  ExpectParseError(fanuc, "X 1 X 2 Y 2 Z 3 W 4 P 5 R 6", {"field X", "twice"});
  ExpectParseError(fanuc, "X 1 Y 2 Z 3 W 4 P 5 R", {"field R", "missing number"});
  ExpectParseError(fanuc, "X 1 Y 2 Z 3 W 4 P 5.0.0 R 6", {"field P", "'5.0.0'"});
  ExpectParseError(PoseConvention::kYaskawa, "X 1 Y 2 Z 3 W 4 P 5 R 6",
                   {"unknown key 'W'", "Rx, Ry, Rz"});

  const PoseConvention ur = PoseConvention::kUr;
  ExpectParseError(ur, "p[600,0,300,0,0,0]", {"field x", "UR poses are in metres"});
  ExpectParseError(ur, "p[0.6,0,-250.5,0,0,0]", {"field z", "UR poses are in metres"});
  ExpectParseError(ur, "p[0.6,0,0.3,0,180,0]", {"radians"});
  ExpectParseError(ur, "p[0.6,0,0.3,0,0]", {"5 numbers"});
  ExpectParseError(ur, "[0.6,0,0.3,0,0,0]", {"joint angles"});
  ExpectParseError(ur, "p[0.6,0,0.3,0,0,0", {"expected ']'"});
  ExpectParseError(ur, "p[0.6,0,0.3,0,0,abc]", {"field rz", "'abc'"});
  ExpectParseError(ur, "set_tcp(p[0.6,0,0.3,0,0,0]", {"expected ')'"});
  ExpectParseError(ur, "q[0.6,0,0.3,0,0,0]", {"expected '='"});
}

TEST(VendorPoseTest, NumberErrors) {
  ExpectInputError(
      [] {
        FromVendorPoseNumbers(PoseConvention::kKuka, std::vector<double>{1, 2, 3}, "row 3");
      },
      {"row 3: KUKA pose", "expected 6 numbers (X, Y, Z, A, B, C), got 3"});
  ExpectInputError(
      [] {
        FromVendorPoseNumbers(PoseConvention::kFanuc, {1, 2, 3, std::nan(""), 5, 6}, "row 4");
      },
      {"row 4: Fanuc pose: field W", "finite"});
  ExpectInputError(
      [] {
        FromVendorPoseNumbers(PoseConvention::kAbb, {0, 0, 0, 1, 1, 0, 0}, "row 5");
      },
      {"row 5: ABB pose", "norm 1.41421"});
  // Within the tolerance: accepted and normalised.
  const Rigid3 almost = FromVendorPoseNumbers(PoseConvention::kAbb, {0, 0, 0, 1.0009, 0, 0, 0});
  EXPECT_DOUBLE_EQ(almost.rotation.norm(), 1.0);
  ExpectInputError(
      [] {
        FromVendorPoseNumbers(PoseConvention::kUr, {0, 5.2, 0, 0, 0, 0}, "row 6");
      },
      {"row 6: UR pose: field y", "UR poses are in metres"});
}

}  // namespace
}  // namespace tcpcal

namespace tcpcal {
namespace {

std::string ParseError(PoseConvention convention, const std::string& text) {
  try {
    ParseVendorPose(convention, text, "poses.txt:3");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Finite but absurd numbers are refused where they are read, naming the field and the limit:
// 1e308 mm used to pass and overflow inside the solvers.
TEST(VendorPoseLimitsTest, HugePositionsAreRefusedWithTheField) {
  EXPECT_EQ(ParseError(PoseConvention::kAbb, "[[1e308,0,0],[1,0,0,0]]"),
            "poses.txt:3: ABB pose: field x: 1e+308 mm is beyond +-100000 mm: no robot cell is "
            "larger than 100 m (a unit slip or a corrupt number?)");
  EXPECT_NE(ParseError(PoseConvention::kKuka, "{X 0,Y -1e308,Z 0,A 0,B 0,C 0}")
                .find("field Y: -1e+308 mm is beyond"),
            std::string::npos);
  EXPECT_NE(ParseError(PoseConvention::kFanuc, "X 0 Y 0 Z 100001 W 0 P 0 R 0").find("field Z"),
            std::string::npos);
  EXPECT_EQ(ParseError(PoseConvention::kAbb, "[[1e-320,0,0],[1,0,0,0]]"), "");
  EXPECT_EQ(ParseError(PoseConvention::kAbb, "[[-100000,0,0],[1,0,0,0]]"), "");
}

TEST(VendorPoseLimitsTest, HugeAnglesAndQuaternionsAreRefused) {
  EXPECT_NE(ParseError(PoseConvention::kKuka, "{X 0,Y 0,Z 0,A 1e308,B 0,C 0}")
                .find("field A: 1e+308 deg is beyond +-3600 deg"),
            std::string::npos);
  EXPECT_NE(ParseError(PoseConvention::kAbb, "[[0,0,0],[1e308,0,0,0]]").find("unit quaternion"),
            std::string::npos);
  EXPECT_NE(ParseError(PoseConvention::kAbb, "[[0,0,0],[1e-320,0,0,0]]").find("unit quaternion"),
            std::string::npos);
  EXPECT_NE(ParseError(PoseConvention::kUr, "p[0,0,0,1e308,0,0]").find("rotation vector"),
            std::string::npos);
  EXPECT_NE(ParseError(PoseConvention::kUr, "p[nan,0,0,0,0,0]").find("not"), std::string::npos);
  EXPECT_NE(ParseError(PoseConvention::kAbb, "[[inf,0,0],[1,0,0,0]]").find("not"),
            std::string::npos);
}

}  // namespace
}  // namespace tcpcal
