// SelectStereoRig (rig_flags.h) as a user meets it, through `tcpcal triangulate`: a preset, the
// one-file and the two-file rig, and the errors for no rig and an unknown preset.
#include <gtest/gtest.h>

#include "cli_test_support.h"

namespace tcpcal::cli::testing {
namespace {

const char kIntrinsicsYaml[] = R"(%YAML:1.0
---
M1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1000., 0., 640., 0., 1001., 512., 0., 0., 1. ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
M2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1000., 0., 640., 0., 1001., 512., 0., 0., 1. ]
D2: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
)";

const char kExtrinsicsYaml[] = R"(%YAML:1.0
---
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -100., 0., 0. ]
)";

// Pixels of the point (0, 0, 1000) mm in the rig above: the left principal point, and 100 px
// to its left in the right camera (fx 1000, baseline 100 mm).
const char kPixels[] = "--left 640,512 --right 540,512";

TEST(RigFlagsCli, PresetOneFileAndTwoFileRigs) {
  EXPECT_EQ(Tcpcal(std::string("triangulate --preset paper-2015 ") + kPixels).exit_code, 0);
  const std::filesystem::path dir = ScratchDir("rig_flags");
  std::string extrinsics = kExtrinsicsYaml;
  WriteAll(dir / "stereo.yml",
           std::string(kIntrinsicsYaml) + extrinsics.substr(extrinsics.find("R:")));
  WriteAll(dir / "intrinsics.yml", kIntrinsicsYaml);
  WriteAll(dir / "extrinsics.yml", kExtrinsicsYaml);
  for (const std::string& rig : {"--rig " + (dir / "stereo.yml").string(),
                                 "--rig " + (dir / "intrinsics.yml").string() + " --extrinsics " +
                                     (dir / "extrinsics.yml").string()}) {
    const Result r = Tcpcal("triangulate --json " + rig + " " + kPixels);
    ASSERT_EQ(r.exit_code, 0) << Describe(r);
    // z of the point, 1000 mm, as JSON prints the nearest double.
    EXPECT_TRUE(r.out.find("999.99999") != std::string::npos ||
                r.out.find("1000.0") != std::string::npos)
        << r.out;
  }
}

TEST(RigFlagsCli, NoRigAndUnknownPresetAreBadInputNamingTheFlags) {
  const Result none = Tcpcal(std::string("triangulate ") + kPixels);
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("no stereo rig: give --preset NAME or --rig FILE"), std::string::npos)
      << Describe(none);
  const Result unknown = Tcpcal(std::string("triangulate --preset nope ") + kPixels);
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("--preset: no stereo rig preset named 'nope'"), std::string::npos)
      << Describe(unknown);
}

}  // namespace
}  // namespace tcpcal::cli::testing
