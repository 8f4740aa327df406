#include "tcpcal/sim/simulation_request.h"

#include <gtest/gtest.h>

#include <string>

#include "tcpcal/util/input_error.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

std::string AsFlag(const std::string& field) { return "<" + field + ">"; }

// The message a request gives, or "" when it converts.
std::string RequestError(const SimulationRequest& r) {
  try {
    ToSimulationOptions(r, AsFlag);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SimulationRequestTest, DefaultsAreTheSimulatorsPaperCell) {
  const SimulationOptions s = ToSimulationOptions(SimulationRequest{}, AsFlag);
  EXPECT_EQ(s.trajectory.num_translations, 6);
  EXPECT_EQ(s.trajectory.num_orientations, 6);
  EXPECT_DOUBLE_EQ(s.trajectory.tilt_rad, 25.0 * kDegToRad);
  EXPECT_EQ(s.cell.gt_flange_from_tool.translation, kPaperTcpInFlangeMm);
  ASSERT_EQ(s.cell.markers.size(), 1u);
  EXPECT_EQ(s.cell.markers[0].type, TargetType::kDisk);
  EXPECT_DOUBLE_EQ(s.cell.markers[0].diameter_mm, 6.0);
  EXPECT_DOUBLE_EQ(s.repeatability.rotation_sigma_rad, 0.002 * kDegToRad);
}

TEST(SimulationRequestTest, ConvertsDegreesAndTheToolRotation) {
  SimulationRequest r;
  r.tool_rotation_deg = Eigen::Vector3d(0, 0, 90);
  r.bump_deg = 1.5;
  r.marker = "sphere";
  const SimulationOptions s = ToSimulationOptions(r, AsFlag);
  const Eigen::Vector3d x_in_flange =
      s.cell.gt_flange_from_tool.rotation * Eigen::Vector3d::UnitX();
  EXPECT_NEAR((x_in_flange - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.bump_rotation_x_rad, 1.5 * kDegToRad);
  EXPECT_EQ(s.cell.markers[0].type, TargetType::kSphere);
  EXPECT_DOUBLE_EQ(s.cell.markers[0].diameter_mm, 10.0);
}

TEST(SimulationRequestTest, BadValuesNameTheirFieldAsTheCallerCallsIt) {
  SimulationRequest r;
  r.tilt_deg = 90;
  EXPECT_EQ(RequestError(r), "<tilt_deg>: must be in (0, 90) deg, got 90.000000");
  r = SimulationRequest{};
  r.translations = 0;
  r.orientations = 0;
  EXPECT_EQ(RequestError(r),
            "<translations/orientations>: need at least one pose in total, got 0.000000");
  r = SimulationRequest{};
  r.tcp_mm.y() = std::nan("");
  EXPECT_EQ(RequestError(r), "<tcp_mm>: must be finite, got nan");
  r = SimulationRequest{};
  r.tool = "three-disks";
  r.marker = "sphere";
  EXPECT_EQ(RequestError(r),
            "<marker>: only with <tool> disk (the default); <tool> three-disks brings its own "
            "targets");
  r = SimulationRequest{};
  r.tool = "hammer";
  EXPECT_EQ(RequestError(r).rfind("<tool>: expected one of disk", 0), 0u) << RequestError(r);
  r = SimulationRequest{};
  r.image_noise_dn = -1;
  EXPECT_EQ(RequestError(r), "<image_noise_dn>: must be >= 0 DN, got -1.000000");
}

}  // namespace
}  // namespace tcpcal
