#include "tcpcal/camera/stereo_rig.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "tcpcal/camera/stereo_geometry.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("tcpcal_rig_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  fs::path Write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name) << text;
    return path_ / name;
  }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

// A file as OpenCV's stereo_calib sample writes it (intrinsics part), with a 1x14 D1.
const char kIntrinsicsYaml[] = R"(%YAML:1.0
---
M1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1000., 0., 640., 0., 1001., 512., 0., 0., 1. ]
D1: !!opencv-matrix
   rows: 1
   cols: 14
   dt: d
   data: [ -0.1, 0.05, 0.001, -0.002, 0.01, 0., 0., 0., 0., 0., 0., 0., 0., 0. ]
M2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1002., 0., 630., 0., 1003., 500., 0., 0., 1. ]
D2: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.2, 0.1, 0., 0., 0. ]
)";

// The extrinsics part, R rounded to six decimals (a 30 degree rotation about y) and the
// rectification keys the sample also writes.
const char kExtrinsicsYaml[] = R"(%YAML:1.0
---
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 0.866025, 0., 0.5, 0., 1., 0., -0.5, 0., 0.866025 ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -100., 0.5, 20. ]
R1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
)";

std::string OneFile(const std::string& extra = "") {
  std::string extrinsics = kExtrinsicsYaml;
  extrinsics = extrinsics.substr(extrinsics.find("R:"));
  return std::string(kIntrinsicsYaml) + extrinsics + extra;
}

std::string LoadError(const fs::path& path) {
  try {
    LoadStereoRig(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

TEST(StereoRigTest, Paper2015PresetHasThePapersValues) {
  const StatusOr<StereoRig> rig = StereoRigPreset("paper-2015");
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  EXPECT_EQ(rig->left.fx, 2370.725801);
  EXPECT_EQ(rig->left.fy, 2372.156414);
  EXPECT_EQ(rig->left.cx, 650.453050);
  EXPECT_EQ(rig->left.cy, 529.987091);
  EXPECT_EQ(
      rig->left.dist,
      (Eigen::Matrix<double, 5, 1>() << -0.143073, 0.552133, 0.000064, 0.002567, 0.0).finished());
  EXPECT_EQ(rig->right.fx, 2369.462036);
  EXPECT_EQ(rig->right.fy, 2371.719548);
  EXPECT_EQ(rig->right.cx, 635.957169);
  EXPECT_EQ(rig->right.cy, 511.977788);
  EXPECT_EQ(
      rig->right.dist,
      (Eigen::Matrix<double, 5, 1>() << -0.098341, -0.230219, 0.000775, 0.000736, 0.0).finished());
  EXPECT_EQ(rig->left.width, 1280);
  EXPECT_EQ(rig->right.height, 1024);
  EXPECT_EQ(rig->right_from_left.translation, Eigen::Vector3d(-99.297460, 3.343065, 33.998575));
  Eigen::Matrix3d printed_r;
  printed_r << 0.799958, 0.009838, 0.599975, -0.016505, 0.999848, 0.005611, -0.599829, -0.014391,
      0.799999;
  const Eigen::Matrix3d r = rig->right_from_left.RotationMatrix();
  EXPECT_LT(OrthonormalityError(r), 1e-14);
  // The fit moves each printed entry by about the rounding, no more.
  EXPECT_LT((r - printed_r).cwiseAbs().maxCoeff(), 2e-5);
  EXPECT_GT(OrthonormalityError(printed_r), 1e-7);
  ASSERT_EQ(rig->notes.size(), 2u);
  EXPECT_THAT(rig->notes[1], HasSubstr("orthonormal only to"));
  EXPECT_THAT(rig->notes[1], HasSubstr("fitted onto SO(3)"));
}

TEST(StereoRigTest, UnknownPresetIsNotFoundAndListsTheKnownOnes) {
  EXPECT_THAT(StereoRigPresetNames(), ::testing::Contains("paper-2015"));
  const StatusOr<StereoRig> rig = StereoRigPreset("paper-2016");
  ASSERT_FALSE(rig.ok());
  EXPECT_EQ(rig.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(rig.status().message(), HasSubstr("paper-2015"));
}

TEST(StereoRigTest, Paper2015GeometryMatchesThePaper) {
  const StereoGeometry g = DescribeStereoRig(*StereoRigPreset("paper-2015"));
  EXPECT_NEAR(g.baseline_mm, 105.0, 0.05);
  // The calibration piece is ~165 mm from the sensor (the paper's Pe z is 165.5 mm).
  ASSERT_TRUE(g.closest_approach.has_value());
  EXPECT_NEAR(g.closest_approach->distance_along_left_mm, 165.0, 2.0);
  EXPECT_LT(g.closest_approach->gap_mm, 5.0);
  EXPECT_NEAR(g.optical_axes_angle_rad, std::acos(0.799999), 1e-4);
  ASSERT_TRUE(g.left_field_of_view.has_value());
  ASSERT_TRUE(g.right_field_of_view.has_value());
  // Pinhole estimate 1280 / fx * depth ~ 89 mm; barrel distortion widens it slightly.
  EXPECT_NEAR(g.left_field_of_view->width_mm,
              1280.0 / 2370.725801 * g.closest_approach->distance_along_left_mm, 3.0);
}

TEST(StereoRigTest, DescribeSymmetricConvergingRig) {
  // Two pinhole cameras 100 mm apart, each turned by 20 degrees toward the other: their axes
  // meet on the bisector at 50 / tan(20 deg) from the baseline.
  const double theta = 20.0 * kDegToRad;
  StereoRig rig;
  rig.left.width = rig.right.width = 1000;
  rig.left.height = rig.right.height = 800;
  rig.left.fx = rig.left.fy = rig.right.fx = rig.right.fy = 1000.0;
  rig.left.cx = rig.right.cx = 499.5;
  rig.left.cy = rig.right.cy = 399.5;
  // The sensor frame is the left camera's, turned by +theta about y relative to the baseline.
  const Rigid3 world_from_left =
      Rigid3::FromRotationVector(Eigen::Vector3d(0, theta, 0), Eigen::Vector3d(-50, 0, 0));
  const Rigid3 world_from_right =
      Rigid3::FromRotationVector(Eigen::Vector3d(0, -theta, 0), Eigen::Vector3d(50, 0, 0));
  rig.right_from_left = world_from_right.Inverse() * world_from_left;
  const StereoGeometry g = DescribeStereoRig(rig);
  EXPECT_NEAR(g.baseline_mm, 100.0, 1e-12);
  EXPECT_NEAR(g.optical_axes_angle_rad, 2.0 * theta, 1e-12);
  ASSERT_TRUE(g.closest_approach.has_value());
  const double along_axis_mm = 50.0 / std::sin(theta);
  EXPECT_NEAR(g.closest_approach->distance_along_left_mm, along_axis_mm, 1e-9);
  EXPECT_NEAR(g.closest_approach->distance_along_right_mm, along_axis_mm, 1e-9);
  EXPECT_NEAR(g.closest_approach->gap_mm, 0.0, 1e-9);
  const Eigen::Vector3d meeting_point_in_sensor =
      world_from_left.Inverse() * Eigen::Vector3d(0, 0, 50.0 / std::tan(theta));
  EXPECT_LT((g.closest_approach->midpoint_in_sensor - meeting_point_in_sensor).norm(), 1e-9);
  ASSERT_TRUE(g.left_field_of_view.has_value());
  EXPECT_NEAR(g.left_field_of_view->width_mm, 1000.0 / 1000.0 * along_axis_mm, 1e-9);
  EXPECT_NEAR(g.left_field_of_view->height_mm, 800.0 / 1000.0 * along_axis_mm, 1e-9);

  // Parallel axes have no closest point.
  rig.right_from_left = Rigid3::Translation(Eigen::Vector3d(-100, 0, 0));
  const StereoGeometry parallel = DescribeStereoRig(rig);
  EXPECT_NEAR(parallel.baseline_mm, 100.0, 1e-12);
  EXPECT_FALSE(parallel.closest_approach.has_value());
  EXPECT_FALSE(parallel.left_field_of_view.has_value());
}

TEST(StereoRigTest, SaveAndLoadRoundTripExactly) {
  const TempDir dir;
  const StereoRig rig = *StereoRigPreset("paper-2015");
  SaveStereoRig(rig, dir / "rig.yml");
  const StereoRig loaded = LoadStereoRig(dir / "rig.yml");
  EXPECT_EQ(loaded.left.GetParams(), rig.left.GetParams());
  EXPECT_EQ(loaded.right.GetParams(), rig.right.GetParams());
  EXPECT_EQ(loaded.left.width, 1280);
  EXPECT_EQ(loaded.right.height, 1024);
  EXPECT_EQ(loaded.right_from_left.translation, rig.right_from_left.translation);
  EXPECT_LT(RotationDistance(loaded.right_from_left, rig.right_from_left), 1e-15);
  // A rotation written at full precision is orthonormal to rounding: nothing to report.
  EXPECT_TRUE(loaded.notes.empty()) << loaded.notes.front();
  EXPECT_EQ(loaded.name, (dir / "rig.yml").string());

  // Overwriting leaves a complete file, no temporaries.
  SaveStereoRig(loaded, dir / "rig.yml");
  int entries = 0;
  for ([[maybe_unused]] const auto& e :
       fs::directory_iterator(fs::path(dir / "rig.yml").parent_path()))
    ++entries;
  EXPECT_EQ(entries, 1);

  StereoRig no_size = rig;
  no_size.left.width = no_size.left.height = no_size.right.width = no_size.right.height = 0;
  SaveStereoRig(no_size, dir / "no_size.yml");
  const StereoRig loaded_no_size = LoadStereoRig(dir / "no_size.yml");
  EXPECT_FALSE(loaded_no_size.left.HasImageSize());
  ASSERT_EQ(loaded_no_size.notes.size(), 1u);
  EXPECT_THAT(loaded_no_size.notes[0], HasSubstr("will come from the images"));
}

TEST(StereoRigTest, ReadsOpenCvSampleOneAndTwoFileForms) {
  const TempDir dir;
  const StereoRig one =
      LoadStereoRig(dir.Write("stereo.yml", OneFile("imageSize: [ 1280, 1024 ]\n")));
  EXPECT_EQ(one.left.fx, 1000.0);
  EXPECT_EQ(one.left.fy, 1001.0);
  EXPECT_EQ(one.left.cx, 640.0);
  EXPECT_EQ(one.right.cy, 500.0);
  EXPECT_EQ(one.left.dist[4], 0.01);
  EXPECT_EQ(one.right.dist[0], -0.2);
  EXPECT_EQ(one.left.width, 1280);
  EXPECT_EQ(one.right.height, 1024);
  EXPECT_EQ(one.right_from_left.translation, Eigen::Vector3d(-100, 0.5, 20));
  EXPECT_NEAR(one.right_from_left.RotationVector().y(), M_PI / 6.0, 1e-6);
  ASSERT_EQ(one.notes.size(), 1u);
  EXPECT_THAT(one.notes[0], HasSubstr("orthonormal only to"));

  const StereoRig two = LoadStereoRig(dir.Write("intrinsics.yml", kIntrinsicsYaml),
                                      dir.Write("extrinsics.yml", kExtrinsicsYaml));
  EXPECT_EQ(two.left.GetParams(), one.left.GetParams());
  EXPECT_EQ(two.right.GetParams(), one.right.GetParams());
  EXPECT_EQ(two.right_from_left.translation, one.right_from_left.translation);
  EXPECT_FALSE(two.left.HasImageSize());
  ASSERT_EQ(two.notes.size(), 2u);
  EXPECT_THAT(two.notes[1], HasSubstr("will come from the images"));

  const StereoRig snake =
      LoadStereoRig(dir.Write("snake.yml", OneFile("image_size: [ 640, 480 ]\n")));
  EXPECT_EQ(snake.left.width, 640);
  EXPECT_EQ(snake.left.height, 480);
}

TEST(StereoRigTest, BadFilesNameTheFileAndTheKey) {
  const TempDir dir;
  const fs::path missing = dir / "missing.yml";
  EXPECT_THAT(LoadError(missing), HasSubstr(missing.string()));

  const fs::path malformed = dir.Write("malformed.yml", "%YAML:1.0\nM1: [1, 2\nD1: {\n");
  EXPECT_THAT(LoadError(malformed), HasSubstr("malformed.yml: malformed"));
  EXPECT_THAT(LoadError(malformed), HasSubstr("malformed.yml("));  // with the line
  // OpenCV's parser throws std::length_error here, not a cv::Exception (found by fuzz_rig_yaml).
  const fs::path empty_key =
      dir.Write("empty_key.yml", "%YAML:1.0\n---\nR: !!opencv-matrix\n   rows: 3\n   :t dd\n");
  EXPECT_THAT(LoadError(empty_key), HasSubstr("empty_key.yml: malformed file"));
  // A top level that is not a map made every key's lookup a cv::Exception (fuzz_rig_yaml).
  EXPECT_EQ(
      LoadError(dir.Write("list.yml", "%YAML:1.0\n- 1\n- 2\n")),
      (dir / "list.yml").string() + ": expected keys (M1, D1, ...) at the top level, not a list");

  std::string no_m2 = OneFile();
  no_m2.replace(no_m2.find("M2:"), 3, "X2:");
  EXPECT_THAT(LoadError(dir.Write("no_m2.yml", no_m2)), HasSubstr("no_m2.yml: field M2: missing"));

  std::string short_t = OneFile();
  short_t.replace(short_t.find("rows: 3\n   cols: 1\n   dt: d\n   data: [ -100., 0.5, 20. ]"),
                  std::string("rows: 3\n   cols: 1\n   dt: d\n   data: [ -100., 0.5, 20. ]").size(),
                  "rows: 2\n   cols: 1\n   dt: d\n   data: [ -100., 0.5 ]");
  EXPECT_THAT(LoadError(dir.Write("short_t.yml", short_t)),
              HasSubstr("short_t.yml: field T: expected a 3x1 vector, got 2x1"));

  std::string scaled_r = OneFile();
  scaled_r.replace(scaled_r.find("0.866025, 0., 0.5, 0., 1., 0., -0.5, 0., 0.866025"),
                   std::string("0.866025, 0., 0.5, 0., 1., 0., -0.5, 0., 0.866025").size(),
                   "0.88, 0., 0.5, 0., 1., 0., -0.5, 0., 0.866025");
  EXPECT_THAT(LoadError(dir.Write("scaled_r.yml", scaled_r)),
              HasSubstr("scaled_r.yml: field R: not a rotation"));

  std::string k4 = OneFile();
  k4.replace(k4.find("0.01, 0., 0."), std::string("0.01, 0., 0.").size(), "0.01, 0.3, 0.");
  const std::string k4_error = LoadError(dir.Write("k4.yml", k4));
  EXPECT_THAT(k4_error, HasSubstr("k4.yml: field D1: entry 5 (k4)"));
  EXPECT_THAT(k4_error, HasSubstr("not supported"));

  std::string six = OneFile();
  six.replace(six.find("cols: 5\n   dt: d\n   data: [ -0.2, 0.1, 0., 0., 0. ]"),
              std::string("cols: 5\n   dt: d\n   data: [ -0.2, 0.1, 0., 0., 0. ]").size(),
              "cols: 6\n   dt: d\n   data: [ -0.2, 0.1, 0., 0., 0., 0. ]");
  EXPECT_THAT(LoadError(dir.Write("six.yml", six)),
              HasSubstr("six.yml: field D2: expected a distortion vector of 4, 5, 8, 12 or 14"));

  std::string skew = OneFile();
  skew.replace(skew.find("1000., 0., 640."), std::string("1000., 0., 640.").size(),
               "1000., 0.5, 640.");
  EXPECT_THAT(LoadError(dir.Write("skew.yml", skew)), HasSubstr("skew.yml: field M1: skew"));

  EXPECT_THAT(LoadError(dir.Write("bad_size.yml", OneFile("image_width: 1280\n"))),
              HasSubstr("bad_size.yml: field image_height: missing"));
  EXPECT_THAT(LoadError(dir.Write("neg_size.yml", OneFile("imageSize: [ -4, 1024 ]\n"))),
              HasSubstr("neg_size.yml: field imageSize: not a positive whole number"));

  // The two-file form names the file that lacks the key.
  const fs::path intrinsics = dir.Write("intrinsics.yml", kIntrinsicsYaml);
  try {
    LoadStereoRig(intrinsics, intrinsics);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("intrinsics.yml: field R: missing"));
  }
}

std::string Replaced(std::string text, const std::string& from, const std::string& to) {
  text.replace(text.find(from), from.size(), to);
  return text;
}

// Finite but absurd numbers are refused with the key and the limit, in both forms: a huge image
// size would be allocated by the first renderer, a huge T overflows the triangulation.
TEST(StereoRigTest, AbsurdNumbersAreRefusedWithTheLimit) {
  const TempDir dir;
  EXPECT_THAT(LoadError(dir.Write("huge.yml", OneFile("imageSize: [ 1000000, 1024 ]\n"))),
              HasSubstr("huge.yml: field imageSize: 1e+06 px is beyond 16384 px"));
  EXPECT_THAT(LoadError(dir.Write("huge2.yml", OneFile("image_width: 1280\nimage_height: "
                                                       "1e308\n"))),
              HasSubstr("huge2.yml: field image_height: 1e+308 px is beyond 16384 px"));
  EXPECT_THAT(
      LoadError(dir.Write("fx.yml", Replaced(OneFile(), "1000., 0., 640.", "1e308, 0., 640."))),
      HasSubstr("fx.yml: field M1: focal length fx=1e+308"));
  EXPECT_THAT(
      LoadError(dir.Write("cx.yml", Replaced(OneFile(), "1000., 0., 640.", "1000., 0., -1e308"))),
      HasSubstr("cx.yml: field M1: principal point cx=-1e+308"));
  EXPECT_THAT(
      LoadError(dir.Write("t.yml", Replaced(OneFile(), "-100., 0.5, 20.", "-1e308, 0.5, 20."))),
      HasSubstr("t.yml: field T: entry 0 = -1e+308 mm is beyond +-100000 mm"));
  EXPECT_THAT(LoadError(dir.Write("d.yml", Replaced(OneFile(), "-0.2, 0.1, 0., 0., 0.",
                                                    "-0.2, 1e308, 0., 0., 0."))),
              HasSubstr("d.yml: field D2: entry 1 = 1e+308 is beyond"));
  EXPECT_THAT(
      LoadError(dir.Write("inf.yml", Replaced(OneFile(), "-100., 0.5, 20.", "-1e400, 0.5, 20."))),
      HasSubstr("inf.yml: field T"));
  // A denormal is a number like any other where it does no harm.
  EXPECT_EQ(LoadError(dir.Write("tiny.yml",
                                Replaced(OneFile(), "-100., 0.5, 20.", "-100., 1e-320, 20."))),
            "no InputError");
  // The two-file form: the extrinsics file is named.
  const fs::path intrinsics = dir.Write("intr.yml", kIntrinsicsYaml);
  const fs::path extrinsics =
      dir.Write("extr.yml", Replaced(kExtrinsicsYaml, "-100., 0.5, 20.", "1e308, 0.5, 20."));
  try {
    LoadStereoRig(intrinsics, extrinsics);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("extr.yml: field T: entry 0 = 1e+308 mm"));
  }
}

// Layouts on which OpenCV 4.6's YAML parser loops for ever (found by fuzz_rig_yaml) are refused
// with the line; the same keys in the first column read as ever.
TEST(StereoRigTest, YamlLayoutsOpenCvCannotEndAreRefused) {
  const TempDir dir;
  EXPECT_EQ(LoadError(dir.Write("indented.yml", "%YAML:1.0\n a: 1\nb: -\n")),
            (dir / "indented.yml").string() +
                ":2: the top-level keys must start in the first column (M1: ..., not '  M1: ...')");
  EXPECT_EQ(LoadError(dir.Write("same_line.yml", "%YAML:1.0\n--- a: 1\nb: -\n")),
            (dir / "same_line.yml").string() +
                ":2: the first key must be on the line after '---', in the first column");
  EXPECT_EQ(LoadError(dir.Write("end.yml", "%YAML:1.0\na:\n  b: 1\n...\n-\n")),
            (dir / "end.yml").string() +
                ":4: a YAML document end '...': a rig file is one YAML "
                "document");
  // Comments, blank lines, directives and "---" before the first key are fine.
  EXPECT_EQ(LoadError(dir.Write("fine.yml", "%YAML:1.0\n# a comment\n\n---  # rig\n" +
                                                OneFile().substr(OneFile().find("M1:")))),
            "no InputError");
}

// A NUL inside a line makes OpenCV 4.6's YAML parser loop for ever (found by fuzz_rig_yaml): any
// control character is refused with its line before OpenCV reads the file.
TEST(StereoRigTest, AControlCharacterIsRefusedWithItsLine) {
  const TempDir dir;
  EXPECT_EQ(LoadError(dir.Write("nul.yml", std::string("%YAML:1.0\nM1:\0 1\n", 17))),
            (dir / "nul.yml").string() + ":2: a control character (byte 0x00): a rig file is text");
  EXPECT_EQ(LoadError(dir.Write("ctl.yml", "%YAML:1.0\n\x01M1: 1\n")),
            (dir / "ctl.yml").string() + ":2: a control character (byte 0x01): a rig file is text");
}

// A matrix header that does not match its data is refused before OpenCV allocates rows x cols
// (a "cols" that is a string read as INT_MAX: 48 GiB asked for; found by fuzz_rig_yaml).
TEST(StereoRigTest, MatrixHeadersAreCheckedAgainstTheirData) {
  const TempDir dir;
  const std::string r_header = "rows: 3\n   cols: 3\n   dt: d\n   data: [ 0.866025,";
  EXPECT_THAT(LoadError(dir.Write("str.yml", Replaced(OneFile(), r_header,
                                                      "rows: 3\n   cols:(3\n   dt: d\n"
                                                      "   data: [ 0.866025,"))),
              HasSubstr("str.yml: field R: not a matrix: cols is not a positive whole number"));
  EXPECT_THAT(LoadError(dir.Write("zero.yml", Replaced(OneFile(), r_header,
                                                       "rows: 0\n   cols: 3\n   dt: d\n"
                                                       "   data: [ 0.866025,"))),
              HasSubstr("zero.yml: field R: not a matrix: rows is not a positive whole number"));
  EXPECT_THAT(LoadError(dir.Write("big.yml", Replaced(OneFile(), r_header,
                                                      "rows: 3\n   cols: 2000000000\n   dt: d\n"
                                                      "   data: [ 0.866025,"))),
              HasSubstr("big.yml: field R: not a matrix: data holds 9 numbers, rows x cols = "
                        "3x2000000000 needs 6000000000"));
  EXPECT_THAT(
      LoadError(dir.Write("nodata.yml", Replaced(OneFile(), "   data: [ -100., 0.5, 20. ]", ""))),
      HasSubstr("nodata.yml: field T: not a matrix: no data list"));
  EXPECT_THAT(LoadError(dir.Write("scalar.yml", Replaced(OneFile(),
                                                         "T: !!opencv-matrix\n   rows: 3\n"
                                                         "   cols: 1\n   dt: d\n"
                                                         "   data: [ -100., 0.5, 20. ]",
                                                         "T: 7"))),
              HasSubstr("scalar.yml: field T: not a matrix (expected !!opencv-matrix"));
}

TEST(StereoRigTest, SaveToUnwritablePathThrowsInputError) {
  EXPECT_THROW(SaveStereoRig(*StereoRigPreset("paper-2015"), "/nonexistent_dir_for_tcpcal/r.yml"),
               InputError);
}

}  // namespace
}  // namespace tcpcal
