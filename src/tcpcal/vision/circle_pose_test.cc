#include "tcpcal/vision/circle_pose.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/util/units.h"
#include "tcpcal/vision/ellipse.h"

namespace tcpcal {
namespace {

Eigen::Vector3d RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

// A circle in front of the camera, within ~25 deg of the axis, tilted up to 70 deg from the
// line of sight, its normal towards the camera.
void RandomCircle(std::mt19937_64& rng, Eigen::Vector3d* center, Eigen::Vector3d* normal) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  *center = Eigen::Vector3d(60 * u(rng), 50 * u(rng), 165 + 40 * u(rng));
  const double tilt = 70.0 * kDegToRad * std::abs(u(rng));
  Eigen::Vector3d axis = center->cross(RandomUnit(rng)).normalized();
  *normal = Eigen::AngleAxisd(tilt, axis) * (-center->normalized());
}

Camera PaperLeft() { return StereoRigPreset("paper-2015")->left; }

TEST(CirclePoseTest, ProjectCircleContainsTheCirclesImage) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector3d c, n;
    RandomCircle(rng, &c, &n);
    const Eigen::Matrix3d q = *ProjectCircle(c, n, 3.0);
    const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
    for (double t = 0; t < 6.28; t += 0.5) {
      const Eigen::Vector3d p = c + 3.0 * (std::cos(t) * u + std::sin(t) * v);
      const Eigen::Vector3d x = p / p.z();
      EXPECT_NEAR(x.dot(q * x) / q.norm(), 0.0, 1e-12);
    }
  }
  EXPECT_EQ(
      ProjectCircle(Eigen::Vector3d(0, 0, 100), Eigen::Vector3d::UnitX(), 3.0).status().code(),
      StatusCode::kDegenerate);
}

TEST(CirclePoseTest, OneOfTheTwoPosesIsTheTruth) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 500; ++i) {
    Eigen::Vector3d c, n;
    RandomCircle(rng, &c, &n);
    const double scale = (i % 2 ? -1.0 : 1.0) * std::pow(10.0, i % 5 - 2);
    const Eigen::Matrix3d q = scale * *ProjectCircle(c, n, 3.0);
    const auto poses = DiskPosesFromConic(q, 3.0);
    ASSERT_TRUE(poses.ok()) << poses.status().ToString();
    const int k = ChooseDiskPoseByNormal(*poses, n);
    const DiskPoseCandidate& p = (*poses)[k];
    EXPECT_LT((p.normal_in_cam - n).norm(), 1e-7);
    EXPECT_LT((p.center_xn - c.head<2>() / c.z()).norm(), 1e-9);
    EXPECT_LT((p.center_dir_in_cam - c.normalized()).norm(), 1e-9);
    ASSERT_TRUE(p.center_in_cam.has_value());
    EXPECT_LT((*p.center_in_cam - c).norm(), 1e-6);
    // The other pose is a real circle of the same radius with the same image.
    const DiskPoseCandidate& o = (*poses)[1 - k];
    const Eigen::Matrix3d q_other = *ProjectCircle(*o.center_in_cam, o.normal_in_cam, 3.0);
    const Eigen::Matrix3d a = q / q.norm(), b = q_other / q_other.norm();
    EXPECT_LT(std::min((a - b).norm(), (a + b).norm()), 1e-7);
    EXPECT_LT((o.center_xn - o.center_in_cam->head<2>() / o.center_in_cam->z()).norm(), 1e-9);
    // Without a radius, the same image centres but no 3-D centre.
    const auto no_radius = DiskPosesFromConic(q);
    ASSERT_TRUE(no_radius.ok());
    EXPECT_FALSE((*no_radius)[k].center_in_cam.has_value());
    EXPECT_LT(((*no_radius)[k].center_xn - p.center_xn).norm(), 1e-12);
  }
}

TEST(CirclePoseTest, ConesOfTheWrongSignatureAreDegenerate) {
  EXPECT_EQ(DiskPosesFromConic(Eigen::Matrix3d::Identity()).status().code(),
            StatusCode::kDegenerate);
  EXPECT_EQ(
      DiskPosesFromConic(Eigen::Vector3d(1, 0, -1).asDiagonal().toDenseMatrix()).status().code(),
      StatusCode::kDegenerate);
  EXPECT_EQ(SphereCentreFromConic(Eigen::Matrix3d::Zero()).status().code(),
            StatusCode::kDegenerate);
}

// The size of the bias at the paper's geometry against the reference approximation
// f (r/d)^2 sin(w) cos(w) (docs/vision.md): 0.34 px at 30 deg, and zero head-on.
TEST(CirclePoseTest, DiskBiasAtThePapersGeometry) {
  Camera camera = PaperLeft();
  camera.dist.setZero();
  const Eigen::Vector3d c(0.0, 0.0, 165.0);
  for (double tilt_deg : {0.0, 10.0, 30.0, 50.0}) {
    const double w = tilt_deg * kDegToRad;
    const Eigen::Vector2d bias = *DiskBiasPx(camera, c, TiltedNormal(c, w), 3.0);
    const double approx = camera.fy * std::pow(3.0 / 165.0, 2) * std::sin(w) * std::cos(w);
    EXPECT_NEAR(bias.norm(), approx, 0.05 * approx + 1e-12) << tilt_deg;
  }
  // TiltedNormal tilts about the horizontal axis: the bias is vertical on the axis.
  const Eigen::Vector2d bias30 = *DiskBiasPx(camera, c, TiltedNormal(c, M_PI / 6), 3.0);
  EXPECT_NEAR(bias30.norm(), 0.34, 0.02);
  EXPECT_LT(std::abs(bias30.x()), 1e-9);
}

TEST(CirclePoseTest, StereoChoiceFindsTheCommonNormal) {
  const StereoRig rig = *StereoRigPreset("paper-2015");
  std::mt19937_64 rng(3);
  int resolved = 0;
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector3d c, n;
    RandomCircle(rng, &c, &n);
    const Eigen::Vector3d c_right = rig.right_from_left * c;
    const Eigen::Vector3d n_right = rig.right_from_left.rotation * n;
    if (n_right.dot(c_right) >= 0.0) continue;  // the right camera sees the disk's back
    const auto left = DiskPosesFromConic(*ProjectCircle(c, n, 3.0), 3.0);
    const auto right = DiskPosesFromConic(*ProjectCircle(c_right, n_right, 3.0), 3.0);
    ASSERT_TRUE(left.ok() && right.ok());
    const StereoDiskChoice choice = ChooseDiskPosesByStereo(*left, *right, rig.right_from_left);
    EXPECT_LT(choice.angle_rad, 1e-6);
    EXPECT_LT(((*left)[choice.left].normal_in_cam - n).norm(), 1e-6);
    EXPECT_LT(((*right)[choice.right].normal_in_cam - n_right).norm(), 1e-6);
    EXPECT_GT(choice.runner_up_angle_rad, choice.angle_rad);
    ++resolved;
  }
  EXPECT_GT(resolved, 50);
}

TEST(CirclePoseTest, SphereCentreFromItsOutline) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d s(60 * u(rng), 50 * u(rng), 165 + 40 * u(rng));
    const double radius = 5.0;
    const Eigen::Matrix3d q = (i % 2 ? -3.0 : 0.5) * *ProjectSphere(s, radius);
    const StatusOr<SphereCentre> centre = SphereCentreFromConic(q, radius);
    ASSERT_TRUE(centre.ok()) << centre.status().ToString();
    EXPECT_LT((centre->center_xn - s.head<2>() / s.z()).norm(), 1e-12);
    EXPECT_NEAR(centre->half_angle_rad, std::asin(radius / s.norm()), 1e-12);
    EXPECT_LT(centre->pair_eigenvalue_mismatch, 1e-12);
    ASSERT_TRUE(centre->center_in_cam.has_value());
    EXPECT_LT((*centre->center_in_cam - s).norm(), 1e-9);
    // The outline's ellipse centre lies farther out than the image of the sphere centre.
    const Ellipse e = *EllipseFromConic(q);
    EXPECT_GE(e.center.norm(), centre->center_xn.norm() - 1e-15);
  }
  Camera camera = PaperLeft();
  camera.dist.setZero();
  EXPECT_LT(SphereBiasPx(camera, Eigen::Vector3d(0, 0, 165), 5.0)->norm(), 1e-9);
  // Off axis by 40 mm at 165 mm, a 10 mm sphere: bias ~ f tan(t) tan^2(alpha) ~ 0.5 px.
  EXPECT_GT(SphereBiasPx(camera, Eigen::Vector3d(40, 0, 165), 5.0)->norm(), 0.3);
}

TEST(CirclePoseTest, PixelAndNormalisedConicsRoundTrip) {
  const Camera camera = PaperLeft();
  Ellipse e;
  e.center = Eigen::Vector2d(700, 400);
  e.semi_major = 40;
  e.semi_minor = 30;
  e.angle_rad = 0.3;
  const Eigen::Matrix3d c = ConicFromEllipse(e);
  const Eigen::Matrix3d q = NormalizedConic(c, camera);
  EXPECT_LT((PixelConic(q, camera) - c).norm(), 1e-9 * c.norm());
  const Eigen::Vector2d xn = EllipseFromConic(q)->center;
  EXPECT_LT(
      (camera.K() * Eigen::Vector3d(xn.x(), xn.y(), 1.0)).head<2>().isApprox(e.center) ? 0.0 : 1.0,
      0.5);
  EXPECT_LT((PixelFromNormalized(camera, xn) - *camera.Project(Eigen::Vector3d(xn.x(), xn.y(), 1)))
                .norm(),
            1e-9);
}

}  // namespace
}  // namespace tcpcal
