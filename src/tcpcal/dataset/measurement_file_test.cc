#include "tcpcal/dataset/measurement_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tcpcal/dataset/csv_table.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/testing/input_error_message.h"

namespace tcpcal {
namespace {

using testing::ErrorOf;
using ::testing::HasSubstr;

TEST(CsvTable, SkipsCommentsAndNamesLinesInErrors) {
  const CsvTable t = CsvTable::Parse("# comment\nid, a ,B\n\n1,2,3\r\n2,4,x\n", "f.csv");
  ASSERT_EQ(t.rows().size(), 2u);
  EXPECT_EQ(t.rows()[0].line, 4);
  EXPECT_EQ(t.FindColumn("b"), 2);
  EXPECT_EQ(t.Number(t.rows()[0], t.RequireColumn("A")), 2.0);
  EXPECT_EQ(ErrorOf([&] { t.Number(t.rows()[1], 2); }), "f.csv:5: field B: not a number 'x'");
  EXPECT_THAT(ErrorOf([&] { t.RequireColumn("z"); }), HasSubstr("f.csv:1: missing column 'z'"));
  EXPECT_THAT(ErrorOf([] { CsvTable::Parse("id,a\n1,2,3\n", "g.csv"); }),
              HasSubstr("g.csv:2: has 3 cells, the header has 2"));
  EXPECT_THAT(ErrorOf([] { CsvTable::Parse("", "e.csv"); }), HasSubstr("e.csv: empty file"));
  EXPECT_THAT(ErrorOf([&] {
                t.RejectUnknownColumns({"id", "a"});
              }),
              HasSubstr("f.csv:1: field B: unknown column"));
}

TEST(MeasurementFile, ReadsObservationsAndPoints) {
  const std::vector<StereoObservation> obs = ParseObservationsCsv(
      "id,u_left,v_left,u_right,v_right\n1,650.5,530.25,640,512\n2,700,500,690,480\n", "obs.csv");
  ASSERT_EQ(obs.size(), 2u);
  EXPECT_EQ(obs[0].uv_left, Eigen::Vector2d(650.5, 530.25));
  EXPECT_EQ(obs[1].uv_right, Eigen::Vector2d(690, 480));
  EXPECT_EQ(obs[1].line, 3);
  const std::vector<PointObservation> pts =
      ParsePointsCsv("id,x_mm,y_mm,z_mm\na,1,2,165.5\n", "points.csv");
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_EQ(pts[0].p_in_sensor, Eigen::Vector3d(1, 2, 165.5));
}

TEST(MeasurementFile, ErrorsNameFileLineAndField) {
  EXPECT_EQ(ErrorOf([] { ParsePointsCsv("id,x_mm,y_mm,z_mm\n1,1,nan,3\n", "p.csv"); }),
            "p.csv:2: field y_mm: not finite 'nan'");
  EXPECT_THAT(ErrorOf([] { ParsePointsCsv("id,x_mm,y_mm,z_mm\n1,1,2,3\n1,1,2,3\n", "p.csv"); }),
              HasSubstr("p.csv:3: field id: duplicate id '1' (first on line 2)"));
  EXPECT_THAT(ErrorOf([] { ParsePointsCsv("id,x,y,z\n1,1,2,3\n", "p.csv"); }),
              HasSubstr("field x: unknown column"));
  EXPECT_THAT(ErrorOf([] { ParseObservationsCsv("id,u_left,v_left,u_right\n1,1,2,3\n", "o.csv"); }),
              HasSubstr("missing column 'v_right'"));
  EXPECT_THAT(ErrorOf([] { ParsePointsCsv("id,x_mm,y_mm,z_mm\n", "p.csv"); }),
              HasSubstr("no rows"));
}

TEST(MeasurementFile, AbsurdNumbersNameTheLimit) {
  EXPECT_EQ(ErrorOf([] { ParsePointsCsv("id,x_mm,y_mm,z_mm\n1,1,1e308,3\n", "p.csv"); }),
            "p.csv:2: field y_mm: 1e+308 mm is beyond +-100000 mm: no sensor measures beyond "
            "100 m (a unit slip or a corrupt number?)");
  EXPECT_THAT(ErrorOf([] { ParsePointsCsv("id,x_mm,y_mm,z_mm\n1,-1e308,1,3\n", "p.csv"); }),
              HasSubstr("p.csv:2: field x_mm: -1e+308 mm is beyond"));
  EXPECT_THAT(ErrorOf([] { ParsePointsCsv("id,x_mm,y_mm,z_mm\n1,1,inf,3\n", "p.csv"); }),
              HasSubstr("p.csv:2: field y_mm: not"));
  EXPECT_THAT(ErrorOf([] { ParsePointsCsv("id,x_mm,y_mm,z_mm\n1,1,1e400,3\n", "p.csv"); }),
              HasSubstr("p.csv:2: field y_mm: not a number"));
  EXPECT_THAT(ErrorOf([] {
                ParseObservationsCsv("id,u_left,v_left,u_right,v_right\n1,1,2,3,-2e6\n", "o.csv");
              }),
              HasSubstr("o.csv:2: field v_right: -2e+06 px is beyond +-1e+06 px"));
}

TEST(MeasurementFile, JoinsByIdAndNamesStrays) {
  std::vector<RobotPose> poses(3);
  for (int i = 0; i < 3; ++i) {
    poses[i].id = std::to_string(i + 1);
    poses[i].base_from_flange = Rigid3::Translation(Eigen::Vector3d(i, 0, 0));
    poses[i].kind = PoseKind::kOrientation;
  }
  const std::vector<PointObservation> pts =
      ParsePointsCsv("id,x_mm,y_mm,z_mm\n3,1,2,3\n1,4,5,6\n", "p.csv");
  std::vector<std::string> skipped;
  const std::vector<PointSample> s = JoinByPoseId(poses, pts, "p.csv", &skipped);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].id, "1");  // the poses' order
  EXPECT_EQ(s[0].p_in_sensor, Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(s[1].base_from_flange.translation.x(), 2.0);
  EXPECT_EQ(s[1].kind, PoseKind::kOrientation);
  EXPECT_EQ(skipped, std::vector<std::string>{"2"});
  const std::vector<PointObservation> stray =
      ParsePointsCsv("id,x_mm,y_mm,z_mm\n9,1,2,3\n", "p.csv");
  EXPECT_THAT(ErrorOf([&] { JoinByPoseId(poses, stray, "p.csv"); }),
              HasSubstr("p.csv:2: field id: no pose with id '9'"));
}

}  // namespace
}  // namespace tcpcal
