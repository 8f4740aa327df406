#include "tcpcal/dataset/pose_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "tcpcal/robot/irb2400.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/testing/input_error_message.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using testing::ErrorOf;
using ::testing::HasSubstr;

// Six printed decimals round each number by at most h = 5e-7 of its unit
// (docs/vendor-poses.md): translations by sqrt(3) h (mm; metres for UR), rotations by 4 h rad
// (ABB quaternion), 3 h deg (Euler) and sqrt(3) h rad (UR rotation vector).
constexpr double kHalfUlp6 = 5e-7;
const double kSlack = 1.0 + 1e-6;

double TranslationTolMm(PoseConvention c) {
  return std::sqrt(3.0) * kHalfUlp6 * kSlack * (c == PoseConvention::kUr ? 1000.0 : 1.0);
}
double RotationTolRad(PoseConvention c) {
  switch (c) {
    case PoseConvention::kAbb:
      return 4.0 * kHalfUlp6 * kSlack;
    case PoseConvention::kUr:
      return std::sqrt(3.0) * kHalfUlp6 * kSlack + 2e-9;
    default:
      return 3.0 * kHalfUlp6 * kDegToRad * kSlack;
  }
}

constexpr PoseConvention kAll[] = {PoseConvention::kAbb, PoseConvention::kKuka,
                                   PoseConvention::kFanuc, PoseConvention::kYaskawa,
                                   PoseConvention::kUr};

// Flange poses of a robot cell: positions within 1.5 m, any rotation.
std::vector<RobotPose> RandomPoses(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> position(-1500.0, 1500.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<RobotPose> poses;
  for (int i = 0; i < n; ++i) {
    RobotPose pose;
    pose.id = "p" + std::to_string(i);
    const Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
    pose.base_from_flange =
        Rigid3(q.normalized(), Eigen::Vector3d(position(rng), position(rng), position(rng)));
    if (i % 3 == 1) pose.kind = PoseKind::kTranslation;
    if (i % 3 == 2) pose.kind = PoseKind::kOrientation;
    poses.push_back(pose);
  }
  return poses;
}

// The message of the InputError `f` throws ("" when it does not throw).
std::string CsvError(const std::string& contents, const std::string& format = "abb",
                     const SerialChain* robot = nullptr) {
  return ErrorOf([&] {
    ParsePoseFile(contents, ParsePoseFileFormat(format), "poses.csv", PoseFileOptions{robot});
  });
}

TEST(PoseFileFormat, NamesRoundTripAndAliases) {
  for (const std::string& name : PoseFileFormatNames()) {
    EXPECT_EQ(PoseFileFormatName(ParsePoseFileFormat(name)), name);
  }
  EXPECT_EQ(PoseFileFormatName(ParsePoseFileFormat("RAPID")), "abb-text");
  EXPECT_EQ(PoseFileFormatName(ParsePoseFileFormat("krl")), "kuka-text");
  EXPECT_EQ(PoseFileFormatName(ParsePoseFileFormat("urscript")), "ur-text");
  EXPECT_THAT(ErrorOf([] { ParsePoseFileFormat("abbb", "--pose-format"); }),
              HasSubstr("--pose-format: unknown pose format 'abbb' (expected abb, kuka"));
}

TEST(PoseFileFormat, DocumentedColumnHeaders) {
  auto header = [](const char* name) {
    std::string h;
    for (const std::string& c : PoseCsvColumns(ParsePoseFileFormat(name))) h += c + ",";
    return h;
  };
  // The dataset folder's poses.csv (sim/dataset_writer.cc writes this header).
  EXPECT_EQ(header("abb"), "id,x_mm,y_mm,z_mm,q1,q2,q3,q4,");
  EXPECT_EQ(header("kuka"), "id,x_mm,y_mm,z_mm,a_deg,b_deg,c_deg,");
  EXPECT_EQ(header("fanuc"), "id,x_mm,y_mm,z_mm,w_deg,p_deg,r_deg,");
  EXPECT_EQ(header("yaskawa"), "id,x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg,");
  EXPECT_EQ(header("ur"), "id,x_m,y_m,z_m,rx_rad,ry_rad,rz_rad,");
  EXPECT_EQ(header("joints"), "id,j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg,");
}

// Every convention's CSV, written and read back: same ids, kinds and order, poses to the
// printed precision.
TEST(PoseFileCsv, RoundTripEveryConvention) {
  const std::vector<RobotPose> poses = RandomPoses(300, 7);
  for (PoseConvention c : kAll) {
    SCOPED_TRACE(PoseConventionName(c));
    const std::string csv = FormatPoseCsv(poses, c);
    const std::vector<RobotPose> back =
        ParsePoseFile(csv, {PoseFileFormat::Layout::kCsv, c}, "poses.csv");
    ASSERT_EQ(back.size(), poses.size());
    for (size_t i = 0; i < poses.size(); ++i) {
      EXPECT_EQ(back[i].id, poses[i].id);
      EXPECT_EQ(back[i].kind, poses[i].kind);
      EXPECT_EQ(back[i].line, static_cast<int>(i) + 2);
      EXPECT_LE(TranslationDistance(back[i].base_from_flange, poses[i].base_from_flange),
                TranslationTolMm(c));
      EXPECT_LE(RotationDistance(back[i].base_from_flange, poses[i].base_from_flange),
                RotationTolRad(c));
    }
  }
}

// Hand-written files: any column order, case, blank and comment lines, CRLF, no kind column.
TEST(PoseFileCsv, ReadsHandWrittenFiles) {
  const std::string abb =
      "# exported from the pendant\r\n"
      "ID,Q1,Q2,Q3,Q4,X_MM,Y_MM,Z_MM,Kind\r\n"
      "\r\n"
      "a1,0.707107,0,0.707107,0,940,0,1455,translation\r\n"
      "a2,1,0,0,0,+1.5e2,-2,3,\r\n";
  const std::vector<RobotPose> p = ParsePoseFile(abb, ParsePoseFileFormat("abb"), "poses.csv");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].id, "a1");
  EXPECT_EQ(p[0].line, 4);
  EXPECT_EQ(p[0].kind, PoseKind::kTranslation);
  EXPECT_FALSE(p[1].kind.has_value());
  EXPECT_TRUE(p[1].base_from_flange.translation.isApprox(Eigen::Vector3d(150, -2, 3)));
  EXPECT_NEAR(p[0].base_from_flange.RotationMatrix()(0, 2), 1.0, 1e-6);  // Ry(90): z_f -> +x

  // The worked example of docs/vendor-poses.md in each convention: the same pose.
  const Rigid3 expected = ParseVendorPose(
      PoseConvention::kAbb, "[[600,-500,225.3],[0.951549,0.038135,0.189308,0.239298]]");
  const std::vector<std::pair<std::string, std::string>> files = {
      {"kuka", "id,x_mm,y_mm,z_mm,a_deg,b_deg,c_deg\nk,600,-500,225.3,30,20,10\n"},
      {"fanuc", "id,x_mm,y_mm,z_mm,w_deg,p_deg,r_deg\nf,600,-500,225.3,10,20,30\n"},
      {"yaskawa", "id,x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg\ny,600,-500,225.3,10,20,30\n"},
      {"ur", "id,x_m,y_m,z_m,rx_rad,ry_rad,rz_rad\nu,0.6,-0.5,0.2253,0.077525,0.384852,0.486479\n"},
  };
  for (const auto& [format, contents] : files) {
    SCOPED_TRACE(format);
    const std::vector<RobotPose> q = ParsePoseFile(contents, ParsePoseFileFormat(format), "f");
    ASSERT_EQ(q.size(), 1u);
    EXPECT_LT(TranslationDistance(q[0].base_from_flange, expected), 1e-9);
    EXPECT_LT(RotationDistance(q[0].base_from_flange, expected), 3e-6);
  }
}

TEST(PoseFileJoints, ControllerJointsThroughNominalForwardKinematics) {
  const SerialChain robot = Irb2400();
  const std::string csv =
      "id,j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg,kind\n"
      "zero,0,0,0,0,0,0,\n"
      "start,0,10,0,0,45,0,orientation\n"
      "j23,5,20,-15,30,-40,60,translation\n";
  const std::vector<RobotPose> p =
      ParsePoseFile(csv, ParsePoseFileFormat("joints"), "joints.csv", PoseFileOptions{&robot});
  ASSERT_EQ(p.size(), 3u);
  // irb2400.h: at all-zero joints tool0 is at [940, 0, 1455] mm, rotation Ry(90 deg).
  EXPECT_LT((p[0].base_from_flange.translation - Eigen::Vector3d(940, 0, 1455)).norm(), 1e-9);
  EXPECT_LT(RotationDistance(p[0].base_from_flange, Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(
                                                               M_PI / 2, Eigen::Vector3d::UnitY())),
                                                           Eigen::Vector3d::Zero())),
            1e-12);
  // Controller joints, not serial: the parallel linkage (q_serial_3 = q_ctrl_3 - q_ctrl_2).
  const Joints q_ctrl_deg = (Joints() << 5, 20, -15, 30, -40, 60).finished();
  Joints q_serial = q_ctrl_deg * kDegToRad;
  q_serial[2] -= q_serial[1];
  EXPECT_LT(TranslationDistance(p[2].base_from_flange, robot.BaseFromFlange(q_serial)), 1e-9);
  EXPECT_EQ(*p[2].q_controller_deg, q_ctrl_deg);
  EXPECT_EQ(p[1].kind, PoseKind::kOrientation);
}

TEST(PoseFileText, AbbRobtargetsAndPoses) {
  const std::string mod =
      "! robtargets copied from a module\n"
      "CONST robtarget p10 := [[600,-500,225.3],[0.951549,0.038135,0.189308,0.239298],\n"
      "                        [0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];\n"
      "LOCAL PERS robtarget pHome:=[[940,0,1455],[0.707107,0,0.707107,0],[0,0,0,0],"
      "[9E9,9E9,9E9,9E9,9E9,9E9]]; ! home\n"
      "\n"
      "[[1,2,3],[1,0,0,0]]\n";
  const std::vector<RobotPose> p =
      ParsePoseFile(mod, ParsePoseFileFormat("abb-text"), "targets.mod");
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].id, "p10");
  EXPECT_EQ(p[0].line, 2);
  EXPECT_EQ(p[1].id, "pHome");
  EXPECT_EQ(p[2].id, "6");  // a bare literal is named after its line
  EXPECT_FALSE(p[0].kind.has_value());
  EXPECT_TRUE(p[1].base_from_flange.translation.isApprox(Eigen::Vector3d(940, 0, 1455)));
  EXPECT_TRUE(p[2].base_from_flange.translation.isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(PoseFileText, KukaUrFanucYaskawaLines) {
  const std::vector<RobotPose> kuka = ParsePoseFile(
      "DECL E6POS XP1={X 600,Y -500,Z 225.3,A 30,B 20,C 10,S 2,T 35,E1 0}\n"
      "; a comment line\n"
      "{X 1,Y 2,Z 3,A 0,B 0,C 0} ; bare\n",
      ParsePoseFileFormat("krl"), "poses.dat");
  ASSERT_EQ(kuka.size(), 2u);
  EXPECT_EQ(kuka[0].id, "XP1");
  EXPECT_EQ(kuka[1].id, "3");

  const std::vector<RobotPose> ur = ParsePoseFile(
      "home = p[0.6,-0.5,0.2253,0.077525,0.384852,0.486479]\n"
      "p[0.1,0.2,0.3,0,0,0]  # second\n",
      ParsePoseFileFormat("urscript"), "poses.script");
  ASSERT_EQ(ur.size(), 2u);
  EXPECT_EQ(ur[0].id, "home");
  EXPECT_EQ(ur[1].id, "2");
  EXPECT_LT(TranslationDistance(ur[0].base_from_flange, kuka[0].base_from_flange), 1e-9);
  EXPECT_LT(RotationDistance(ur[0].base_from_flange, kuka[0].base_from_flange), 3e-6);

  const std::vector<RobotPose> fanuc = ParsePoseFile(
      "X = 600.000 mm, Y = -500.000 mm, Z = 225.300 mm, W = 10 deg, P = 20 deg, "
      "R = 30 deg\n",
      ParsePoseFileFormat("fanuc-text"), "p.ls");
  const std::vector<RobotPose> yaskawa = ParsePoseFile(
      "X 600 Y -500 Z 225.3 Rx 10 Ry 20 Rz 30\n", ParsePoseFileFormat("yaskawa-text"), "p.txt");
  EXPECT_LT(RotationDistance(fanuc[0].base_from_flange, kuka[0].base_from_flange), 1e-12);
  EXPECT_LT(RotationDistance(yaskawa[0].base_from_flange, kuka[0].base_from_flange), 1e-12);
}

// Every bad-input class names the file, the line and the field.
TEST(PoseFileErrors, CsvStructure) {
  EXPECT_THAT(CsvError(""), HasSubstr("poses.csv: empty file"));
  EXPECT_THAT(CsvError("id,x_mm,y_mm,z_mm,q1,q2,q3,q4\n"), HasSubstr("no poses after the header"));
  EXPECT_THAT(CsvError("id,x_mm,y_mm,q1,q2,q3,q4\na,1,2,1,0,0,0\n"),
              HasSubstr("poses.csv:1: field z_mm: missing column (pose format abb, expected "
                        "header id,x_mm,y_mm,z_mm,q1,q2,q3,q4[,kind])"));
  EXPECT_THAT(CsvError("id,x_mm,y_mm,z_mm,q1,q2,q3,q4,speed\n"),
              HasSubstr("poses.csv:1: field speed: unknown column 'speed'"));
  EXPECT_THAT(CsvError("id,x_mm,x_mm,z_mm,q1,q2,q3,q4\n"),
              HasSubstr("poses.csv:1: field x_mm: column given twice"));
  EXPECT_THAT(CsvError("id,x_mm,y_mm,z_mm,q1,q2,q3,q4\na,1,2,3,1,0,0\n"),
              HasSubstr("poses.csv:2: row has 7 cells, the header 8"));
  EXPECT_THAT(CsvError("id,x_mm,y_mm,z_mm,q1,q2,q3,q4\na,1,2,3x,1,0,0,0\n"),
              HasSubstr("poses.csv:2: field z_mm: not a number '3x'"));
  EXPECT_THAT(CsvError("id,x_mm,y_mm,z_mm,q1,q2,q3,q4\na,1,,3,1,0,0,0\n"),
              HasSubstr("poses.csv:2: field y_mm: empty cell"));
  EXPECT_THAT(CsvError("id,x_mm,y_mm,z_mm,q1,q2,q3,q4\na,1,2,inf,1,0,0,0\n"),
              HasSubstr("poses.csv:2: field z_mm: not a finite number"));
  EXPECT_THAT(CsvError("id,x_mm,y_mm,z_mm,q1,q2,q3,q4,kind\na,1,2,3,1,0,0,0,tilt\n"),
              HasSubstr("poses.csv:2: field kind: unknown kind 'tilt'"));
  EXPECT_THAT(CsvError("id,x_mm,y_mm,z_mm,q1,q2,q3,q4\n,1,2,3,1,0,0,0\n"),
              HasSubstr("poses.csv:2: field id: empty id"));
  EXPECT_THAT(CsvError("id,x_mm,y_mm,z_mm,q1,q2,q3,q4\n../a,1,2,3,1,0,0,0\n"),
              HasSubstr("poses.csv:2: field id: id '../a' must be"));
  EXPECT_THAT(CsvError("id,x_mm,y_mm,z_mm,q1,q2,q3,q4\na,1,2,3,1,0,0,0\n\na,1,2,3,1,0,0,0\n"),
              HasSubstr("poses.csv:4: field id: duplicate id 'a' (first on line 2)"));
}

TEST(PoseFileErrors, ValuesOutOfRangeOrInTheWrongUnit) {
  EXPECT_THAT(CsvError("id,x_mm,y_mm,z_mm,q1,q2,q3,q4\na,1,2,3,0.9,0,0,0\n"),
              HasSubstr("poses.csv:2: ABB pose: quaternion [q1,q2,q3,q4] = [0.9,0,0,0] has norm "
                        "0.9; it must be a unit quaternion"));
  // UR in millimetres: by value ...
  EXPECT_THAT(CsvError("id,x_m,y_m,z_m,rx_rad,ry_rad,rz_rad\nu,600,-500,225.3,0,0,0\n", "ur"),
              HasSubstr("poses.csv:2: UR pose: field x: 600 m is beyond 5 m: UR poses are in "
                        "metres"));
  // ... and by header.
  EXPECT_THAT(CsvError("id,x_mm,y_mm,z_mm,rx_rad,ry_rad,rz_rad\nu,600,-500,225.3,0,0,0\n", "ur"),
              HasSubstr("poses.csv:1: field x_mm: unknown column 'x_mm': pose format ur has x_m "
                        "(UR poses are in metres and radians)"));
  EXPECT_THAT(CsvError("id,x_m,y_m,z_m,rx_deg,ry_deg,rz_deg\n", "ur"),
              HasSubstr("field rx_deg: unknown column 'rx_deg': pose format ur has rx_rad"));
  EXPECT_THAT(CsvError("id,x_m,y_m,z_m,rx_rad,ry_rad,rz_rad\nu,0.6,0,0,180,0,0\n", "ur"),
              HasSubstr("poses.csv:2: UR pose: rotation vector (rx,ry,rz) has length 180 rad"));
  EXPECT_THAT(CsvError("id,x_m,y_m,z_m,a_deg,b_deg,c_deg\n", "kuka"),
              HasSubstr("field x_m: unknown column 'x_m': pose format kuka has x_mm"));
}

// 1e308 used to pass the parser and abort the calibration with a CHECK in FitToRotation: every
// format refuses it (and its relatives) at the line and field that hold it.
TEST(PoseFileErrors, AbsurdNumbersInEveryFormat) {
  const SerialChain robot = Irb2400();
  for (const char* bad : {"1e308", "-1e308", "nan", "inf", "-inf", "1e400"}) {
    const std::string b = bad;
    EXPECT_THAT(CsvError("id,x_mm,y_mm,z_mm,q1,q2,q3,q4\na,1," + b + ",3,1,0,0,0\n"),
                HasSubstr("poses.csv:2:"))
        << bad;
    EXPECT_THAT(CsvError("id,x_mm,y_mm,z_mm,q1,q2,q3,q4\na,1," + b + ",3,1,0,0,0\n"),
                HasSubstr("y"))
        << bad;
    EXPECT_THAT(CsvError("id,x_mm,y_mm,z_mm,a_deg,b_deg,c_deg\na,1,2,3,0," + b + ",0\n", "kuka"),
                HasSubstr("poses.csv:2:"))
        << bad;
    EXPECT_THAT(CsvError("id,x_mm,y_mm,z_mm,w_deg,p_deg,r_deg\na," + b + ",2,3,0,0,0\n", "fanuc"),
                HasSubstr("poses.csv:2:"))
        << bad;
    EXPECT_THAT(
        CsvError("id,x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg\na,1,2," + b + ",0,0,0\n", "yaskawa"),
        HasSubstr("poses.csv:2:"))
        << bad;
    EXPECT_THAT(CsvError("id,x_m,y_m,z_m,rx_rad,ry_rad,rz_rad\na,0.1,0,0," + b + ",0,0\n", "ur"),
                HasSubstr("poses.csv:2:"))
        << bad;
    EXPECT_THAT(CsvError("id,j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg\na,0,0,0," + b + ",0,0\n",
                         "joints", &robot),
                HasSubstr("poses.csv:2: field j4_deg"))
        << bad;
    EXPECT_THAT(CsvError("p1 := [[0,0," + b + "],[1,0,0,0]];\n", "abb-text"),
                HasSubstr("poses.csv:1: ABB pose: field z"))
        << bad;
  }
  EXPECT_EQ(CsvError("id,x_mm,y_mm,z_mm,q1,q2,q3,q4\na,1,1e308,3,1,0,0,0\n"),
            "poses.csv:2: ABB pose: field y: 1e+308 mm is beyond +-100000 mm: no robot cell is "
            "larger than 100 m (a unit slip or a corrupt number?)");
}

TEST(PoseFileString, VendorTextOrJoints) {
  const SerialChain robot = Irb2400();
  const Rigid3 abb = ParsePoseString("[[1,2,3],[1,0,0,0]]", ParsePoseFileFormat("abb"), "--start");
  EXPECT_EQ(abb.translation, Eigen::Vector3d(1, 2, 3));
  const Rigid3 joints =
      ParsePoseString("0,0,0,0,0,0", ParsePoseFileFormat("joints"), "--start", {&robot});
  EXPECT_GT(joints.translation.norm(), 100.0);
  EXPECT_THAT(ErrorOf([&] {
                ParsePoseString("0,0,0,0,0,0\nb,1,2,3,4,5,6", ParsePoseFileFormat("joints"),
                                "--start", {&robot});
              }),
              HasSubstr("--start: expected one line"));
  EXPECT_THAT(
      ErrorOf([&] { ParsePoseString("0,0,0,0,0,0", ParsePoseFileFormat("joints"), "--start"); }),
      HasSubstr("--start: joint angles need a robot model"));
  EXPECT_THAT(ErrorOf([&] {
                ParsePoseString("{X 1e308,Y 0,Z 0,A 0,B 0,C 0}", ParsePoseFileFormat("kuka"),
                                "--start");
              }),
              HasSubstr("--start: KUKA pose: field X: 1e+308 mm is beyond"));
}

TEST(PoseFileErrors, Joints) {
  const SerialChain robot = Irb2400();
  const std::string header = "id,j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg\n";
  EXPECT_THAT(CsvError(header + "a,0,0,0,0,0,0\n", "joints"),
              HasSubstr("poses.csv: pose format joints needs a robot model (such as irb2400)"));
  // J3 of the IRB 2400 works in [-60, 65] deg.
  EXPECT_THAT(CsvError(header + "a,0,0,0,0,0,0\nb,0,10,70,0,45,0\n", "joints", &robot),
              HasSubstr("poses.csv:3: field j3_deg: 70 deg is outside the ABB IRB 2400's "
                        "controller limits [-60.0, 65.0] deg"));
  // Radians where degrees belong pass the limits but a value in radians typed as degrees of
  // a full turn does not: 200 deg on J2.
  EXPECT_THAT(CsvError(header + "a,0,200,0,0,0,0\n", "joints", &robot),
              HasSubstr("poses.csv:2: field j2_deg: 200 deg is outside"));
  EXPECT_THAT(CsvError("id,j1_rad,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg\n", "joints", &robot),
              HasSubstr("field j1_rad: unknown column 'j1_rad': pose format joints has j1_deg"));
}

TEST(PoseFileErrors, Text) {
  auto text_error = [](const std::string& contents, const std::string& format) {
    return ErrorOf([&] { ParsePoseFile(contents, ParsePoseFileFormat(format), "t.txt"); });
  };
  EXPECT_THAT(text_error("[[1,2,3],[1,0,0,0]]\nMoveL p10, v100, fine, tool0;\n", "abb-text"),
              HasSubstr("t.txt:2: ABB pose:"));
  EXPECT_THAT(text_error("CONST robtarget p1 := [[1,2,3],[1,0,0,0],\n[0,0,0,0]\n", "abb-text"),
              HasSubstr("t.txt:1: unclosed '[' in"));
  EXPECT_THAT(text_error("[[1,2,3],[0.5,0,0,0]]\n", "abb-text"),
              HasSubstr("t.txt:1: ABB pose: quaternion"));
  EXPECT_THAT(text_error("CONST pose p1:=[[1,2,3],[1,0,0,0]];\n"
                         "CONST pose p1:=[[1,2,3],[1,0,0,0]];\n",
                         "abb-text"),
              HasSubstr("t.txt:2: field id: duplicate id 'p1' (first on line 1)"));
  EXPECT_THAT(text_error("{X 1,Y 2,Z 3,A 4,B 5}\n", "kuka-text"),
              HasSubstr("t.txt:1: KUKA pose: field C: missing"));
  EXPECT_THAT(text_error("p[600,-500,225.3,0,0,0]\n", "ur-text"),
              HasSubstr("t.txt:1: UR pose: field x: 600 m is beyond 5 m"));
  EXPECT_THAT(text_error("X 1 Y 2 Z 3 W 4 P 5 R 6 rad\n", "fanuc-text"),
              HasSubstr("t.txt:1: Fanuc pose:"));
  EXPECT_THAT(text_error("! nothing here\n\n", "abb-text"), HasSubstr("t.txt: no poses"));
  EXPECT_THAT(text_error("}\n", "kuka-text"), HasSubstr("t.txt:1: unbalanced '}'"));
}

TEST(PoseFileErrors, UnreadableFile) {
  EXPECT_THAT(ErrorOf([] { ReadPoseFile("/nonexistent/poses.csv", ParsePoseFileFormat("abb")); }),
              HasSubstr("/nonexistent/poses.csv"));
}

}  // namespace
}  // namespace tcpcal
