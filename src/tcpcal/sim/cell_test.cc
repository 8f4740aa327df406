#include "tcpcal/sim/cell.h"

#include <gtest/gtest.h>

#include "tcpcal/camera/stereo_geometry.h"
#include "tcpcal/robot/irb2400.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

// Construction of the cell is closed-form (no iteration): agreement to rounding.
constexpr double kGeometryToleranceMm = 1e-9;
constexpr double kDirectionTolerance = 1e-12;

TEST(Cell, DefaultPutsTheTcpWhereTheOpticalAxesMeetFacingBothCameras) {
  const StatusOr<Cell> cell = MakeCell(CellOptions{});
  ASSERT_TRUE(cell.ok()) << cell.status().ToString();
  EXPECT_EQ(cell->rig.name, "paper-2015");
  EXPECT_EQ(cell->markers.size(), 1u);
  EXPECT_EQ(cell->markers[0].type, TargetType::kDisk);
  EXPECT_EQ(cell->markers[0].diameter_mm, 6.0);
  EXPECT_TRUE(cell->gt_flange_from_tool.translation.isApprox(kPaperTcpInFlangeMm, 0.0));

  // The start pose is the nominal FK of the start joints.
  const Rigid3 fk = Irb2400().BaseFromFlange(cell->start_q_serial);
  EXPECT_LT(TranslationDistance(fk, cell->start_base_from_flange), kGeometryToleranceMm);

  const StereoGeometry geometry = DescribeStereoRig(cell->rig);
  ASSERT_TRUE(geometry.closest_approach.has_value());
  const Eigen::Vector3d tcp = cell->TcpInSensor(cell->start_base_from_flange);
  EXPECT_LT((tcp - geometry.closest_approach->midpoint_in_sensor).norm(), kGeometryToleranceMm);
  // ~165 mm in front of the left camera for paper-2015 (the paper's working distance).
  EXPECT_NEAR(tcp.z(), 165.0, 5.0);

  // The disk normal (tool z) makes the same angle with the direction to either camera centre:
  // half the angle between the optical axes.
  const Rigid3 sensor_from_tool = cell->SensorFromTool(cell->start_base_from_flange);
  const Eigen::Vector3d normal = sensor_from_tool.rotation * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d to_left = (-tcp).normalized();
  const Eigen::Vector3d to_right = (geometry.right_centre_in_sensor - tcp).normalized();
  const double to_left_angle = std::acos(normal.dot(to_left));
  const double to_right_angle = std::acos(normal.dot(to_right));
  EXPECT_NEAR(normal.dot((-Eigen::Vector3d::UnitZ() -
                          cell->rig.right_from_left.rotation.inverse() * Eigen::Vector3d::UnitZ())
                             .normalized()),
              1.0, kDirectionTolerance);
  // The axes meet at the midpoint only to the rig's gap, so the two angles agree to ~0.1 deg.
  EXPECT_NEAR(to_left_angle, to_right_angle, 0.2 * kDegToRad);
  EXPECT_NEAR(to_left_angle + to_right_angle, geometry.optical_axes_angle_rad, 0.2 * kDegToRad);

  // Upright sensor: base up, seen in the sensor, has no component along the roll-free axis
  // normal x (-y) and points to image-up (-y) rather than down.
  const Eigen::Vector3d up_in_sensor =
      cell->gt_sensor_from_base.rotation * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d minus_y = -Eigen::Vector3d::UnitY();
  EXPECT_NEAR(up_in_sensor.dot(normal.cross(minus_y).normalized()), 0.0, kDirectionTolerance);
  EXPECT_GT(up_in_sensor.dot(minus_y), 0.0);
}

TEST(Cell, ToolAlongUpHasNoRoll) {
  const Rigid3 base_from_tool(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1000, 0, 1000));
  const StatusOr<Rigid3> s =
      SensorFromBaseFacing(base_from_tool, Eigen::Vector3d(0, 0, 165), -Eigen::Vector3d::UnitZ(),
                           Eigen::Vector3d::UnitZ());
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kDegenerate);
  EXPECT_NE(s.status().message().find("up direction"), std::string::npos);
}

TEST(Cell, SensorFromBaseFacingMapsTheToolAsAsked) {
  const Rigid3 base_from_tool =
      Rigid3::FromRotationVector(Eigen::Vector3d(0.3, -1.1, 0.4), Eigen::Vector3d(900, -50, 1200));
  const Eigen::Vector3d p_in_sensor(3, -2, 170);
  const Eigen::Vector3d toward = Eigen::Vector3d(0.2, 0.1, -1).normalized();
  const StatusOr<Rigid3> s =
      SensorFromBaseFacing(base_from_tool, p_in_sensor, toward, Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(s.ok());
  const Rigid3 sensor_from_tool = *s * base_from_tool;
  EXPECT_LT((sensor_from_tool.translation - p_in_sensor).norm(), kGeometryToleranceMm);
  EXPECT_LT((sensor_from_tool.rotation * Eigen::Vector3d::UnitZ() - toward).norm(),
            kDirectionTolerance);
}

TEST(Cell, UnknownPresetAndOutOfLimitStartFail) {
  CellOptions options;
  options.rig_preset = "no-such-rig";
  EXPECT_EQ(MakeCell(options).status().code(), StatusCode::kNotFound);

  options = CellOptions{};
  options.start_q_controller[2] = 80.0 * kDegToRad;  // J3 stops at 65 deg
  const StatusOr<Cell> cell = MakeCell(options);
  ASSERT_FALSE(cell.ok());
  EXPECT_EQ(cell.status().code(), StatusCode::kOutOfRange);
  EXPECT_NE(cell.status().message().find("start joints"), std::string::npos);
  EXPECT_NE(cell.status().message().find("joint 3"), std::string::npos);
}

}  // namespace
}  // namespace tcpcal
