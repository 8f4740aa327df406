// The checks of `tcpcal plan`'s settings (pipeline/calibration_program.h ToCalibrationPlanOptions,
// ToDesignSigmaOptions, ToRobotProgramOptions), worded with the caller's names for the fields.
#include <gtest/gtest.h>

#include <string>

#include "tcpcal/pipeline/calibration_program.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

std::string Bracketed(const std::string& field) { return "<" + field + ">"; }

CalibrationProgramRequest Valid() {
  CalibrationProgramRequest r;
  r.tcp_mm = {0.0, 0.0, 165.0};
  return r;
}

// The message the request gives, or "" when all three conversions accept it.
std::string ProgramRequestError(const CalibrationProgramRequest& r) {
  try {
    ToCalibrationPlanOptions(r, Bracketed);
    ToDesignSigmaOptions(r, Bracketed);
    ToRobotProgramOptions(r, "header", Bracketed);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CalibrationProgramRequestTest, ConvertsUnitsAndTheServer) {
  CalibrationProgramRequest r = Valid();
  r.marker = "sphere";
  r.capture = "socket";
  r.server = "10.1.2.3:50711";
  const CalibrationPlanOptions plan = ToCalibrationPlanOptions(r, Bracketed);
  EXPECT_DOUBLE_EQ(plan.trajectory.tilt_rad, 25.0 * kDegToRad);
  EXPECT_EQ(plan.trajectory.nominal_flange_from_tool.translation, Eigen::Vector3d(0, 0, 165));
  EXPECT_EQ(plan.marker.type, TargetType::kSphere);
  EXPECT_DOUBLE_EQ(plan.marker.diameter_mm, 10.0);
  const RobotProgramOptions program = ToRobotProgramOptions(r, "a header", Bracketed);
  EXPECT_EQ(program.server_host, "10.1.2.3");
  EXPECT_EQ(program.server_port, 50711);
  EXPECT_EQ(program.header_comments, std::vector<std::string>{"a header"});
  EXPECT_EQ(CalibrationProgramHeader(r, "paper-2015"),
            "6 translations of 15.000 mm, 12 tilts of 25.000 deg about the nominal TCP "
            "[0.000,0.000,165.000] mm; rig paper-2015");
}

TEST(CalibrationProgramRequestTest, BadValuesNameTheirFieldAsTheCallerCallsIt) {
  EXPECT_EQ(ProgramRequestError(Valid()), "");
  CalibrationProgramRequest r = Valid();
  r.orientations = 2;
  EXPECT_EQ(ProgramRequestError(r).rfind("<orientations>: must be >= 3", 0), 0u);
  r = Valid();
  r.tcp_mm = {0.0, 1.0};
  EXPECT_EQ(ProgramRequestError(r),
            "<tcp_mm>: expected X,Y,Z in mm (the nominal TCP in the flange frame)");
  r = Valid();
  r.sigma_px = 0.0;
  EXPECT_EQ(ProgramRequestError(r), "<sigma_px>: must be > 0 px");
  r = Valid();
  r.server = "10.0.0.1:80";
  EXPECT_EQ(ProgramRequestError(r), "<server>: needs <capture> socket");
  r.capture = "socket";
  r.server = "10.0.0.1:99999";
  EXPECT_EQ(ProgramRequestError(r), "<server>: port '99999': expected 1..65535");
  r = Valid();
  r.name = "9lives";
  EXPECT_EQ(ProgramRequestError(r),
            "<name>: '9lives' must be a letter, then letters, digits or '_', at most 24");
}

TEST(CalibrationProgramRequestTest, VerificationSettingsAreCheckedAndConverted) {
  CalibrationProgramRequest r = Valid();
  EXPECT_FALSE(ToCalibrationPlanOptions(r, Bracketed).verification.has_value());
  r.verify = true;
  r.verify_poses = 12;
  r.verify_max_deg = 20.0;
  const CalibrationPlanOptions plan = ToCalibrationPlanOptions(r, Bracketed);
  ASSERT_TRUE(plan.verification.has_value());
  EXPECT_EQ(plan.verification->num_poses, 12);
  EXPECT_DOUBLE_EQ(plan.verification->max_tilt_rad, 20.0 * kDegToRad);
  r.verify_poses = 2;
  EXPECT_NE(ProgramRequestError(r).find("<verify_poses>"), std::string::npos);
  r.verify_poses = 8;
  r.verify_max_deg = 90.0;
  EXPECT_NE(ProgramRequestError(r).find("<verify_max_deg>"), std::string::npos);
}

}  // namespace
}  // namespace tcpcal
