#include "tcpcal/robot/irb2400.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

// An independent model of the same robot, written the way the ROS-I URDF states it (joint
// origins and axes, no DH), to check the DH table against.
Rigid3 UrdfBaseFromTool0(const Joints& q_serial) {
  const Eigen::Vector3d origins[6] = {{0, 0, 0},   {100, 0, 615}, {0, 0, 705},
                                      {0, 0, 135}, {755, 0, 0},   {0, 0, 0}};
  const Eigen::Vector3d axes[6] = {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX(),
                                   Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX()};
  Rigid3 acc;
  for (int k = 0; k < 6; ++k) {
    acc = acc * Rigid3::Translation(origins[k]) *
          Rigid3::FromRotationVector(axes[k] * q_serial[k], Eigen::Vector3d::Zero());
  }
  // tool0: +85 mm along x, rpy (0, pi/2, 0).
  return acc *
         Rigid3::FromRotationVector(Eigen::Vector3d(0, M_PI / 2, 0), Eigen::Vector3d(85, 0, 0));
}

TEST(Irb2400Test, AllZeroJointsPutTool0AtTheDatasheetPose) {
  const SerialChain robot = Irb2400();
  const Rigid3 base_from_flange = robot.BaseFromFlange(Joints::Zero());
  EXPECT_LT((base_from_flange.translation - Eigen::Vector3d(940, 0, 1455)).norm(), 1e-12);
  const Eigen::Quaterniond q = CanonicalQuaternion(base_from_flange.rotation);
  EXPECT_NEAR(q.w(), 0.707107, 1e-6);
  EXPECT_NEAR(q.x(), 0.0, 1e-12);
  EXPECT_NEAR(q.y(), 0.707107, 1e-6);
  EXPECT_NEAR(q.z(), 0.0, 1e-12);
}

TEST(Irb2400Test, DhTableMatchesTheUrdfJointByJoint) {
  const SerialChain robot = Irb2400();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int i = 0; i < 1000; ++i) {
    Joints q_serial;
    for (int k = 0; k < 6; ++k) q_serial[k] = u(rng);
    const Rigid3 dh = robot.BaseFromFlange(q_serial);
    const Rigid3 urdf = UrdfBaseFromTool0(q_serial);
    EXPECT_LT(TranslationDistance(dh, urdf), 1e-9) << q_serial.transpose();
    EXPECT_LT(RotationDistance(dh, urdf), 1e-12) << q_serial.transpose();
  }
}

TEST(Irb2400Test, ControllerJoint3IsSerialQ3PlusQ2) {
  Joints q_serial;
  q_serial << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  const Joints q_controller = ControllerFromSerialJoints(q_serial);
  EXPECT_DOUBLE_EQ(q_controller[2], 0.5);
  EXPECT_DOUBLE_EQ(q_controller[1], 0.2);
  EXPECT_LT((SerialFromControllerJoints(q_controller) - q_serial).norm(), 1e-15);
  // The chain's own coupling matrix agrees with the free functions.
  const SerialChain robot = Irb2400();
  EXPECT_LT((robot.ControllerFromSerialJoints(q_serial) - q_controller).norm(), 1e-15);
  EXPECT_LT((robot.SerialFromControllerJoints(q_controller) - q_serial).norm(), 1e-15);
  // Degrees at the controller's edge.
  Joints q_controller_deg;
  q_controller_deg << 10, 20, -30, 40, 50, 60;
  const Joints q = SerialFromControllerDegrees(q_controller_deg);
  EXPECT_NEAR(q[2], -50 * kDegToRad, 1e-15);
  EXPECT_LT((ControllerDegreesFromSerial(q) - q_controller_deg).norm(), 1e-12);
}

TEST(Irb2400Test, ControllerAxis2AloneKeepsTheForearmLevel) {
  // The parallelogram: moving controller axis 2 with axis 3 fixed must not tilt the forearm,
  // so the flange orientation stays the same and its height changes only through the upper arm.
  const SerialChain robot = Irb2400();
  Joints q_controller = Joints::Zero();
  const Rigid3 before = robot.BaseFromFlange(robot.SerialFromControllerJoints(q_controller));
  q_controller[1] = 20 * kDegToRad;
  const Rigid3 after = robot.BaseFromFlange(robot.SerialFromControllerJoints(q_controller));
  EXPECT_LT(RotationDistance(before, after), 1e-12);
  EXPECT_NEAR(after.translation.z() - before.translation.z(), 705 * (std::cos(20 * kDegToRad) - 1),
              1e-9);
  EXPECT_NEAR(after.translation.x() - before.translation.x(), 705 * std::sin(20 * kDegToRad), 1e-9);
}

TEST(Irb2400Test, LimitsBoundControllerJoints) {
  const SerialChain robot = Irb2400();
  // Serial q3 = 0 with q2 = 100 deg puts controller joint 3 at 100 deg, beyond 65 deg.
  Joints q_serial = Joints::Zero();
  q_serial[1] = 100 * kDegToRad;
  const Status status = robot.CheckLimits(q_serial);
  EXPECT_EQ(status.code(), StatusCode::kOutOfRange);
  EXPECT_NE(status.message().find("controller joint 3"), std::string::npos) << status.message();
  // The same controller joint 3 (= 0) reached with serial q3 = -q2 is fine.
  q_serial[2] = -100 * kDegToRad;
  EXPECT_TRUE(robot.WithinLimits(q_serial));
}

}  // namespace
}  // namespace tcpcal
