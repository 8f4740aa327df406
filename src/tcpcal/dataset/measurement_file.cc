#include "tcpcal/dataset/measurement_file.h"

#include <map>
#include <set>

#include "tcpcal/dataset/csv_table.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/input_limits.h"

namespace tcpcal {
namespace {

void CheckUniqueIds(const CsvTable& table, int id_column) {
  std::map<std::string, int> seen;
  for (const CsvRow& row : table.rows()) {
    const std::string& id = table.Id(row, id_column);
    const auto [it, inserted] = seen.emplace(id, row.line);
    if (!inserted)
      ThrowInputError(
          table.file(), row.line, "id",
          "duplicate id '" + id + "' (first on line " + std::to_string(it->second) + ")");
  }
  if (table.rows().empty()) ThrowInputError(table.file(), 0, "", "no rows after the header");
}

template <class Measurement, class Sample, class Fill>
std::vector<Sample> Join(const std::vector<RobotPose>& poses,
                         const std::vector<Measurement>& measurements, const std::string& file,
                         std::vector<std::string>* skipped, Fill&& fill) {
  std::map<std::string, const Measurement*> by_id;
  for (const Measurement& m : measurements) by_id[m.id] = &m;
  std::set<std::string> pose_ids;
  for (const RobotPose& p : poses) pose_ids.insert(p.id);
  for (const Measurement& m : measurements)
    if (!pose_ids.count(m.id))
      ThrowInputError(file, m.line, "id", "no pose with id '" + m.id + "' in the pose file");
  std::vector<Sample> samples;
  for (const RobotPose& p : poses) {
    const auto it = by_id.find(p.id);
    if (it == by_id.end()) {
      if (skipped != nullptr) skipped->push_back(p.id);
      continue;
    }
    Sample s;
    s.id = p.id;
    s.base_from_flange = p.base_from_flange;
    s.kind = p.kind;
    fill(*it->second, &s);
    samples.push_back(s);
  }
  return samples;
}

}  // namespace

std::vector<StereoObservation> ParseObservationsCsv(std::string_view contents,
                                                    const std::string& file) {
  const CsvTable table = CsvTable::Parse(contents, file);
  table.RejectUnknownColumns({"id", "u_left", "v_left", "u_right", "v_right"});
  const int id = table.RequireColumn("id");
  const int ul = table.RequireColumn("u_left"), vl = table.RequireColumn("v_left");
  const int ur = table.RequireColumn("u_right"), vr = table.RequireColumn("v_right");
  CheckUniqueIds(table, id);
  std::vector<StereoObservation> out;
  for (const CsvRow& row : table.rows()) {
    StereoObservation o;
    o.id = table.Id(row, id);
    const auto pixel = [&](int column) {
      return table.BoundedNumber(row, column, kMaxInputPixel_px, "px",
                                 "far outside any image (kMaxInputImageSide_px is 16384)");
    };
    o.uv_left = Eigen::Vector2d(pixel(ul), pixel(vl));
    o.uv_right = Eigen::Vector2d(pixel(ur), pixel(vr));
    o.line = row.line;
    out.push_back(o);
  }
  return out;
}

std::vector<StereoObservation> ReadObservationsCsv(const std::filesystem::path& path) {
  return ParseObservationsCsv(ReadFileToString(path), path.string());
}

std::vector<PointObservation> ParsePointsCsv(std::string_view contents, const std::string& file) {
  const CsvTable table = CsvTable::Parse(contents, file);
  table.RejectUnknownColumns({"id", "x_mm", "y_mm", "z_mm"});
  const int id = table.RequireColumn("id");
  const int x = table.RequireColumn("x_mm"), y = table.RequireColumn("y_mm"),
            z = table.RequireColumn("z_mm");
  CheckUniqueIds(table, id);
  std::vector<PointObservation> out;
  for (const CsvRow& row : table.rows()) {
    PointObservation p;
    p.id = table.Id(row, id);
    const auto position = [&](int column) {
      return table.BoundedNumber(row, column, kMaxInputPosition_mm, "mm",
                                 "no sensor measures beyond 100 m (a unit slip or a corrupt "
                                 "number?)");
    };
    p.p_in_sensor = Eigen::Vector3d(position(x), position(y), position(z));
    p.line = row.line;
    out.push_back(p);
  }
  return out;
}

std::vector<PointObservation> ReadPointsCsv(const std::filesystem::path& path) {
  return ParsePointsCsv(ReadFileToString(path), path.string());
}

std::vector<PixelSample> JoinByPoseId(const std::vector<RobotPose>& poses,
                                      const std::vector<StereoObservation>& observations,
                                      const std::string& observations_file,
                                      std::vector<std::string>* skipped) {
  return Join<StereoObservation, PixelSample>(poses, observations, observations_file, skipped,
                                              [](const StereoObservation& o, PixelSample* s) {
                                                s->uv_left = o.uv_left;
                                                s->uv_right = o.uv_right;
                                              });
}

std::vector<PointSample> JoinByPoseId(const std::vector<RobotPose>& poses,
                                      const std::vector<PointObservation>& points,
                                      const std::string& points_file,
                                      std::vector<std::string>* skipped) {
  return Join<PointObservation, PointSample>(
      poses, points, points_file, skipped,
      [](const PointObservation& p, PointSample* s) { s->p_in_sensor = p.p_in_sensor; });
}

}  // namespace tcpcal
