#include "tcpcal/sim/simulation.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "tcpcal/robot/irb2400.h"
#include "tcpcal/sim/testing/ik_tolerance.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using testing::kIkToleranceMm;

constexpr double kIkToleranceRad = 1e-11;
// cv::projectPoints and Camera::Project evaluate the same polynomial in another order.
constexpr double kProjectionAgreementPx = 1e-8;

SimulationOptions NoImages() {
  SimulationOptions options;
  options.render_images = false;
  return options;
}

// OpenCV's projection of a point in the left camera frame through one camera of the rig.
Eigen::Vector2d ProjectWithOpenCv(const Camera& camera, const Rigid3& camera_from_sensor,
                                  const Eigen::Vector3d& p_in_sensor) {
  cv::Mat k = (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  cv::Mat d = (cv::Mat_<double>(1, 5) << camera.dist[0], camera.dist[1], camera.dist[2],
               camera.dist[3], camera.dist[4]);
  const Eigen::Vector3d rvec = camera_from_sensor.RotationVector();
  cv::Mat r = (cv::Mat_<double>(3, 1) << rvec.x(), rvec.y(), rvec.z());
  cv::Mat t = (cv::Mat_<double>(3, 1) << camera_from_sensor.translation.x(),
               camera_from_sensor.translation.y(), camera_from_sensor.translation.z());
  std::vector<cv::Point3d> points = {{p_in_sensor.x(), p_in_sensor.y(), p_in_sensor.z()}};
  std::vector<cv::Point2d> uv;
  cv::projectPoints(points, r, t, k, d, uv);
  return {uv[0].x, uv[0].y};
}

TEST(Simulation, ControllerReportsNominalFkWhileTheTruthIsPerturbed) {
  SimulationOptions options = NoImages();
  options.kinematic_errors = true;
  const StatusOr<SimulatedDataset> dataset = Simulate(options);
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  ASSERT_EQ(dataset->poses.size(), 12u);
  const std::vector<TrajectoryPose> commanded =
      MakeTrajectoryPoses(dataset->cell.start_base_from_flange, options.trajectory);
  const SerialChain nominal = Irb2400();
  for (size_t i = 0; i < dataset->poses.size(); ++i) {
    const SimulatedPose& pose = dataset->poses[i];
    SCOPED_TRACE(pose.id);
    EXPECT_EQ(pose.id, commanded[i].id);
    EXPECT_TRUE(pose.q_controller.isApprox(ControllerFromSerialJoints(pose.q_serial), 0.0));
    const Rigid3 fk = nominal.BaseFromFlange(pose.q_serial);
    EXPECT_LT(TranslationDistance(fk, pose.base_from_flange), kIkToleranceMm);
    EXPECT_LT(TranslationDistance(commanded[i].base_from_flange, pose.base_from_flange),
              kIkToleranceMm);
    EXPECT_LT(RotationDistance(commanded[i].base_from_flange, pose.base_from_flange),
              kIkToleranceRad);
    // 0.1 mm / 0.01 deg kinematic errors on a 1.5 m arm move the flange by tenths of a mm.
    const double gap_mm = TranslationDistance(pose.base_from_flange, pose.gt_base_from_flange);
    EXPECT_GT(gap_mm, 0.02);
    EXPECT_LT(gap_mm, 3.0);
  }
}

TEST(Simulation, ObservationsAreTheProjectionsOfTheTrueTcp) {
  SimulationOptions options = NoImages();
  options.kinematic_errors = true;
  const StatusOr<SimulatedDataset> dataset = Simulate(options);
  ASSERT_TRUE(dataset.ok());
  const Cell& cell = dataset->cell;
  for (const SimulatedPose& pose : dataset->poses) {
    SCOPED_TRACE(pose.id);
    // The truth composed by hand, with Eigen matrices rather than Rigid3.
    const Eigen::Vector4d tcp_in_flange = cell.gt_flange_from_tool.ToMatrix4d().col(3);
    const Eigen::Vector4d tcp_in_sensor = cell.gt_sensor_from_base.ToMatrix4d() *
                                          pose.gt_base_from_flange.ToMatrix4d() * tcp_in_flange;
    EXPECT_LT((tcp_in_sensor.head<3>() - pose.gt_tcp_in_sensor).norm(), 1e-9);
    const Eigen::Vector2d left =
        ProjectWithOpenCv(cell.rig.left, Rigid3(), tcp_in_sensor.head<3>());
    const Eigen::Vector2d right =
        ProjectWithOpenCv(cell.rig.right, cell.rig.right_from_left, tcp_in_sensor.head<3>());
    EXPECT_LT((left - pose.gt_uv_left).norm(), kProjectionAgreementPx);
    EXPECT_LT((right - pose.gt_uv_right).norm(), kProjectionAgreementPx);
    EXPECT_TRUE(cell.rig.left.IsInImage(pose.gt_uv_left, 50.0));
    EXPECT_TRUE(cell.rig.right.IsInImage(pose.gt_uv_right, 50.0));
  }
}

TEST(Simulation, WithoutRobotErrorsTheTruthIsTheReport) {
  SimulationOptions options = NoImages();
  options.repeatability.position_sigma_mm = 0.0;
  options.repeatability.rotation_sigma_rad = 0.0;
  const StatusOr<SimulatedDataset> dataset = Simulate(options);
  ASSERT_TRUE(dataset.ok());
  for (const SimulatedPose& pose : dataset->poses) {
    EXPECT_LT(TranslationDistance(pose.base_from_flange, pose.gt_base_from_flange), 1e-9);
    EXPECT_LT(RotationDistance(pose.base_from_flange, pose.gt_base_from_flange), 1e-12);
  }
  for (const DhRow& row : dataset->gt_kinematic_errors.dh_delta) {
    EXPECT_EQ(row.a_mm, 0.0);
    EXPECT_EQ(row.d_mm, 0.0);
  }
}

TEST(Simulation, SameSeedSameDatasetOtherSeedOtherNoise) {
  SimulationOptions options = NoImages();
  const StatusOr<SimulatedDataset> a = Simulate(options);
  const StatusOr<SimulatedDataset> b = Simulate(options);
  options.seed = 2;
  const StatusOr<SimulatedDataset> c = Simulate(options);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  for (size_t i = 0; i < a->poses.size(); ++i) {
    EXPECT_EQ(a->poses[i].gt_base_from_flange.translation,
              b->poses[i].gt_base_from_flange.translation);
    EXPECT_EQ(a->poses[i].gt_uv_left, b->poses[i].gt_uv_left);
    EXPECT_NE(a->poses[i].gt_base_from_flange.translation,
              c->poses[i].gt_base_from_flange.translation);
    // The commanded poses do not depend on the seed.
    EXPECT_EQ(a->poses[i].base_from_flange.translation, c->poses[i].base_from_flange.translation);
  }
}

// A bump changes only the tool: same sensor and base, same commanded and reported poses,
// the TCP moved by the offset and the tool turned about its x axis.
TEST(Simulation, BumpMovesTheToolButNotTheSensor) {
  SimulationOptions options = NoImages();
  const StatusOr<SimulatedDataset> reference = Simulate(options);
  options.bump_translation_mm = Eigen::Vector3d(0.8, 0.0, 0.0);
  options.bump_rotation_x_rad = 0.5 * kDegToRad;
  const StatusOr<SimulatedDataset> bumped = Simulate(options);
  ASSERT_TRUE(reference.ok() && bumped.ok());
  EXPECT_EQ(bumped->cell.gt_sensor_from_base.translation,
            reference->cell.gt_sensor_from_base.translation);
  EXPECT_TRUE(bumped->cell.gt_flange_from_tool.translation.isApprox(
      kPaperTcpInFlangeMm + Eigen::Vector3d(0.8, 0.0, 0.0), 1e-15));
  const Eigen::AngleAxisd turn(reference->cell.gt_flange_from_tool.rotation.inverse() *
                               bumped->cell.gt_flange_from_tool.rotation);
  EXPECT_NEAR(turn.angle(), 0.5 * kDegToRad, 1e-12);
  EXPECT_NEAR(std::abs(turn.axis().x()), 1.0, 1e-9);
  ASSERT_EQ(bumped->poses.size(), reference->poses.size());
  for (size_t i = 0; i < bumped->poses.size(); ++i) {
    const SimulatedPose& a = reference->poses[i];
    const SimulatedPose& b = bumped->poses[i];
    EXPECT_EQ(a.base_from_flange.translation, b.base_from_flange.translation);
    // The TCP in the sensor moved by the offset turned into the sensor frame: 0.8 mm.
    EXPECT_NEAR((b.gt_tcp_in_sensor - a.gt_tcp_in_sensor).norm(), 0.8, 1e-9) << a.id;
  }
}

TEST(Simulation, BadTiltFailsNamingThePose) {
  SimulationOptions options = NoImages();
  options.trajectory.tilt_rad = 70.0 * kDegToRad;
  const StatusOr<SimulatedDataset> dataset = Simulate(options);
  ASSERT_FALSE(dataset.ok());
  EXPECT_EQ(dataset.status().message().rfind("pose o0", 0), 0u) << dataset.status().message();
}

// The images are rendered from the TRUE pose: with large kinematic errors the bright disk sits
// at the projection of the true TCP, not at the one the controller's report implies.
TEST(Simulation, ImagesShowTheTruePose) {
  SimulationOptions options;
  options.trajectory.num_translations = 1;
  options.trajectory.num_orientations = 1;
  options.kinematic_errors = true;
  options.kinematic_error_sizes.length_sigma_mm = 1.0;  // ~ 15 px between truth and report
  options.render.read_noise_dn = 0.0;
  const StatusOr<SimulatedDataset> dataset = Simulate(options);
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  const Cell& cell = dataset->cell;
  for (const SimulatedPose& pose : dataset->poses) {
    SCOPED_TRACE(pose.id);
    ASSERT_EQ(pose.left_image.cols, cell.rig.left.width);
    ASSERT_EQ(pose.left_image.rows, cell.rig.left.height);
    ASSERT_EQ(pose.right_image.type(), CV_8UC1);
    // Background-subtracted intensity centroid of the left image.
    cv::Mat signal;
    pose.left_image.convertTo(signal, CV_64F, 1.0, -options.render.background_dn);
    const cv::Moments m = cv::moments(cv::max(signal, 0.0));
    const Eigen::Vector2d centroid(m.m10 / m.m00, m.m01 / m.m00);
    const std::optional<Eigen::Vector2d> reported_uv =
        cell.rig.left.Project(cell.TcpInSensor(pose.base_from_flange));
    ASSERT_TRUE(reported_uv.has_value());
    // Perspective eccentricity of a 6 mm disk tilted ~20-45 deg is a few tenths of a pixel.
    EXPECT_LT((centroid - pose.gt_uv_left).norm(), 0.6);
    EXPECT_GT((*reported_uv - pose.gt_uv_left).norm(), 2.0);
  }
}

}  // namespace
}  // namespace tcpcal
