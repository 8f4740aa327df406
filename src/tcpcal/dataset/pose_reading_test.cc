#include "tcpcal/dataset/pose_reading.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "tcpcal/controller/vendor_pose.h"
#include "tcpcal/geometry/euler.h"

namespace tcpcal {
namespace {

// Rotations agree to the six decimals the files carry.
constexpr double kReadingToleranceRad = 1e-5;

const PoseReading& ReadingNamed(const std::vector<PoseReading>& readings,
                                const std::string& description) {
  for (const PoseReading& r : readings)
    if (r.description == description) return r;
  ADD_FAILURE() << "no reading '" << description << "'";
  return readings.front();
}

TEST(PoseReading, AbbXyzwFormatReadsTheQuaternionInThatOrder) {
  // The same pose written w, x, y, z and x, y, z, w.
  const std::string wxyz =
      "id,x_mm,y_mm,z_mm,q1,q2,q3,q4\np1,600,-500,225.3,0.951549,0.038135,"
      "0.189308,0.239298\n";
  const std::string xyzw =
      "id,x_mm,y_mm,z_mm,q1,q2,q3,q4\np1,600,-500,225.3,0.038135,0.189308,"
      "0.239298,0.951549\n";
  const Rigid3 a =
      ParsePoseFile(wxyz, ParsePoseFileFormat("abb"), "a.csv").front().base_from_flange;
  const Rigid3 b =
      ParsePoseFile(xyzw, ParsePoseFileFormat("abb-xyzw"), "b.csv").front().base_from_flange;
  EXPECT_LT(RotationDistance(a, b), kReadingToleranceRad);
  EXPECT_LT(TranslationDistance(a, b), 1e-9);
  EXPECT_EQ(PoseFileFormatName(ParsePoseFileFormat("abb-xyzw")), "abb-xyzw");
  EXPECT_EQ(PoseFileFormatName(ParsePoseFileFormat("abb")), "abb");
  // --start of `tcpcal plan` reads the same way.
  const Rigid3 c = ParsePoseString("[[600,-500,225.3],[0.038135,0.189308,0.239298,0.951549]]",
                                   ParsePoseFileFormat("abb-xyzw"), "--start");
  EXPECT_LT(RotationDistance(a, c), kReadingToleranceRad);
}

TEST(PoseReading, TheQuaternionReadingUndoesTheSlip) {
  // A pose whose quaternion numbers were written x, y, z, w but read as w, x, y, z: the reading
  // "the quaternion read as x, y, z, w" gives the true pose back, and names abb-xyzw.
  const Eigen::Quaterniond q_true = QuaternionFromEulerZyxDeg({30, 20, 10});
  const Eigen::Quaterniond misread(q_true.x(), q_true.y(), q_true.z(), q_true.w());
  const Rigid3 read(misread.normalized(), Eigen::Vector3d(1, 2, 3));
  const std::vector<PoseReading> readings = PlausiblePoseReadings(ParsePoseFileFormat("abb"));
  const PoseReading& xyzw = ReadingNamed(readings, "the quaternion read as x, y, z, w");
  ASSERT_TRUE(xyzw.format.has_value());
  EXPECT_EQ(PoseFileFormatName(*xyzw.format), "abb-xyzw");
  EXPECT_LT(RotationDistance(xyzw.reread(read), Rigid3(q_true, read.translation)),
            kReadingToleranceRad);
  // And back: abb-xyzw's reading as w, x, y, z names abb.
  const std::vector<PoseReading> back = PlausiblePoseReadings(ParsePoseFileFormat("abb-xyzw"));
  EXPECT_EQ(PoseFileFormatName(*ReadingNamed(back, "the quaternion read as w, x, y, z").format),
            "abb");
}

TEST(PoseReading, EulerReadingsUndoTheirSlips) {
  const Eigen::Vector3d abc_deg(30, 20, 10);  // KUKA A, B, C: R = Rz(A) Ry(B) Rx(C)
  const Rigid3 truth(QuaternionFromEulerZyxDeg(abc_deg), Eigen::Vector3d(600, -500, 225.3));
  const std::vector<PoseReading> readings = PlausiblePoseReadings(ParsePoseFileFormat("kuka"));

  // A and C exchanged in the file.
  const Rigid3 exchanged(QuaternionFromEulerZyxDeg({10, 20, 30}), truth.translation);
  EXPECT_LT(RotationDistance(ReadingNamed(readings, "A and C exchanged").reread(exchanged), truth),
            kReadingToleranceRad);
  // Radians in the file, read as degrees.
  const Rigid3 radians(QuaternionFromEulerZyxDeg(abc_deg * (M_PI / 180.0)), truth.translation);
  EXPECT_LT(
      RotationDistance(ReadingNamed(readings, "the angles read as radians").reread(radians), truth),
      kReadingToleranceRad);
  // The angles of R = Rx(C) Ry(B) Rz(A) written as KUKA's.
  const Eigen::Quaterniond xyz = Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitZ());
  const Rigid3 reversed_truth(xyz.normalized(), truth.translation);
  EXPECT_LT(RotationDistance(ReadingNamed(readings,
                                          "the angles composed in the opposite order (R = Rx Ry "
                                          "Rz)")
                                 .reread(truth),
                             reversed_truth),
            kReadingToleranceRad);
  // Metres.
  const Rigid3 metres(truth.rotation, truth.translation / 1000.0);
  EXPECT_LT(TranslationDistance(
                ReadingNamed(readings, "the positions read as metres").reread(metres), truth),
            1e-9);
  // Fanuc names its own letters.
  const std::vector<PoseReading> fanuc = PlausiblePoseReadings(ParsePoseFileFormat("fanuc"));
  ReadingNamed(fanuc, "W and R exchanged");
  EXPECT_TRUE(PlausiblePoseReadings(ParsePoseFileFormat("joints")).empty());
}

}  // namespace
}  // namespace tcpcal
