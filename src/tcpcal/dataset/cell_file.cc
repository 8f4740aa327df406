#include "tcpcal/dataset/cell_file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "tcpcal/dataset/json_values.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/input_limits.h"
#include "tcpcal/util/linear_algebra.h"

namespace tcpcal {
namespace {

using nlohmann::ordered_json;

ordered_json Matrix(const Eigen::MatrixXd& m) {
  ordered_json rows = ordered_json::array();
  for (int r = 0; r < m.rows(); ++r) {
    ordered_json row = ordered_json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

ordered_json CameraJson(const Camera& c) {
  return {{"width", c.width},
          {"height", c.height},
          {"fx", c.fx},
          {"fy", c.fy},
          {"cx", c.cx},
          {"cy", c.cy},
          {"dist_k1_k2_p1_p2_k3", Matrix(c.dist.transpose())[0]}};
}

// Reading: every accessor names the key path in its error.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw InputError(file_ + ": key " + key + ": " + what);
  }
  const ordered_json& At(const ordered_json& j, const std::string& parent,
                         const std::string& key) const {
    if (!j.is_object()) Fail(parent, "expected an object");
    const auto it = j.find(key);
    if (it == j.end()) Fail(Path(parent, key), "missing");
    return *it;
  }
  double Number(const ordered_json& j, const std::string& key) const {
    if (!j.is_number()) Fail(key, "expected a number, got " + j.dump());
    const double x = j.get<double>();
    if (!std::isfinite(x)) Fail(key, "not finite");
    return x;
  }
  // Number with |x| <= limit (util/input_limits.h), `why` saying what the limit stands for.
  double Bounded(const ordered_json& j, const std::string& key, double limit,
                 const std::string& unit, const std::string& why) const {
    const double x = Number(j, key);
    if (!(std::abs(x) <= limit)) {
      char buffer[160];
      std::snprintf(buffer, sizeof(buffer), "%g %s is beyond +-%g %s: ", x, unit.c_str(), limit,
                    unit.c_str());
      Fail(key, buffer + why);
    }
    return x;
  }
  std::string String(const ordered_json& j, const std::string& key) const {
    if (!j.is_string()) Fail(key, "expected a string, got " + j.dump());
    return j.get<std::string>();
  }
  Eigen::MatrixXd MatrixOf(const ordered_json& j, const std::string& key, int rows,
                           int cols) const {
    const std::string shape = std::to_string(rows) + "x" + std::to_string(cols);
    if (!j.is_array() || static_cast<int>(j.size()) != rows)
      Fail(key, "expected a " + shape + " array of arrays");
    Eigen::MatrixXd m(rows, cols);
    for (int r = 0; r < rows; ++r) {
      if (!j[r].is_array() || static_cast<int>(j[r].size()) != cols)
        Fail(key, "expected a " + shape + " array of arrays (row " + std::to_string(r) + ")");
      for (int c = 0; c < cols; ++c) m(r, c) = Number(j[r][c], key);
    }
    return m;
  }
  Eigen::VectorXd VectorOf(const ordered_json& j, const std::string& key, int n) const {
    if (!j.is_array() || static_cast<int>(j.size()) != n)
      Fail(key, "expected an array of " + std::to_string(n) + " numbers");
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v(i) = Number(j[i], key);
    return v;
  }
  Rigid3 TransformOf(const ordered_json& j, const std::string& key) const {
    const Eigen::VectorXd q = VectorOf(At(j, key, "rotation_wxyz"), key + ".rotation_wxyz", 4);
    if (std::abs(q.norm() - 1.0) > 1e-6)
      Fail(key + ".rotation_wxyz", "not a unit quaternion (norm " + std::to_string(q.norm()) + ")");
    const Eigen::Vector3d t = VectorOf(At(j, key, "translation_mm"), key + ".translation_mm", 3);
    for (int i = 0; i < 3; ++i) {
      if (!(std::abs(t[i]) <= kMaxInputPosition_mm)) {
        Bounded(At(j, key, "translation_mm")[i], key + ".translation_mm", kMaxInputPosition_mm,
                "mm", "no robot cell is larger than 100 m");
      }
    }
    return Rigid3(Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized(), t);
  }
  Eigen::MatrixXd Covariance(const ordered_json& j, const std::string& key, int n) const {
    const Eigen::MatrixXd m = MatrixOf(j, key, n, n);
    // Variances of mm and rad: a standard deviation beyond 100 m (or 1e5 rad) is no estimate.
    constexpr double kMaxCovariance = kMaxInputPosition_mm * kMaxInputPosition_mm;
    if (!(m.cwiseAbs().maxCoeff() <= kMaxCovariance)) {
      Fail(key, "an entry's magnitude " + std::to_string(m.cwiseAbs().maxCoeff()) +
                    " is beyond 1e10 (a standard deviation beyond 100 m)");
    }
    const double scale = std::max(m.cwiseAbs().maxCoeff(), 1e-300);
    if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) Fail(key, "not symmetric");
    const SymmetricEigen<Eigen::Dynamic> eig(m);
    if (eig.eigenvalues().minCoeff() < -1e-9 * scale)
      Fail(key, "not positive semi-definite (an eigenvalue is " +
                    std::to_string(eig.eigenvalues().minCoeff()) + ")");
    return m;
  }
  Camera CameraOf(const ordered_json& j, const std::string& key) const {
    Camera c;
    for (const auto& [name, field] :
         {std::pair{"width", &c.width}, std::pair{"height", &c.height}}) {
      const double x = Number(At(j, key, name), key + "." + name);
      if (x < 0 || x != std::floor(x)) Fail(key + "." + name, "expected a whole number >= 0");
      if (x > kMaxInputImageSide_px)
        Fail(key + "." + name, std::to_string(static_cast<long long>(std::min(x, 9e18))) +
                                   " px is beyond " + std::to_string(kMaxInputImageSide_px) +
                                   " px: no camera has so large an image");
      *field = static_cast<int>(x);
    }
    const std::string focal_why = "beyond any lens and sensor (a 1 degree field of view)";
    const std::string pixel_why = "far outside any image";
    c.fx = Bounded(At(j, key, "fx"), key + ".fx", kMaxInputFocal_px, "px", focal_why);
    c.fy = Bounded(At(j, key, "fy"), key + ".fy", kMaxInputFocal_px, "px", focal_why);
    c.cx = Bounded(At(j, key, "cx"), key + ".cx", kMaxInputPixel_px, "px", pixel_why);
    c.cy = Bounded(At(j, key, "cy"), key + ".cy", kMaxInputPixel_px, "px", pixel_why);
    if (c.fx <= 0 || c.fy <= 0) Fail(key + ".fx", "focal lengths must be positive");
    const std::string dist_key = key + ".dist_k1_k2_p1_p2_k3";
    c.dist = VectorOf(At(j, key, "dist_k1_k2_p1_p2_k3"), dist_key, 5);
    for (int i = 0; i < 5; ++i)
      Bounded(At(j, key, "dist_k1_k2_p1_p2_k3")[i], dist_key, kMaxInputDistortion, "",
              "no lens has so large a distortion coefficient");
    return c;
  }

 private:
  static std::string Path(const std::string& parent, const std::string& key) {
    return parent.empty() ? key : parent + "." + key;
  }
  std::string file_;
};

}  // namespace

KnownCell CellFile::Known() const {
  return KnownCell{sensor_from_base, sensor_from_base_covariance};
}

TcpEstimate CellFile::Estimate() const {
  TcpEstimate e;
  e.tcp_in_flange = tool.flange_from_tool.translation;
  e.sensor_from_base = sensor_from_base;
  Matrix9d cov = Matrix9d::Zero();
  cov.topLeftCorner<6, 6>() = sensor_from_base_covariance;
  cov.block<6, 3>(0, kTcpIndex) = tool.cell_tcp_covariance;
  cov.block<3, 6>(kTcpIndex, 0) = tool.cell_tcp_covariance.transpose();
  cov.block<3, 3>(kTcpIndex, kTcpIndex) = tool.tcp_covariance_mm2;
  e.SetCovariance(cov);
  return e;
}

CellFile MakeCellFile(const TcpEstimate& estimate, const std::optional<StereoRig>& rig,
                      const std::string& tool_name, const std::string& input,
                      const std::string& utc) {
  TCPCAL_CHECK(!estimate.sensor_from_base_fixed);
  CellFile cell;
  cell.rig = rig;
  if (cell.rig) cell.rig->notes.clear();
  cell.sensor_from_base = estimate.sensor_from_base;
  cell.sensor_from_base_covariance = estimate.covariance.topLeftCorner<6, 6>();
  cell.created_utc = utc;
  cell.tool.name = tool_name;
  cell.tool.flange_from_tool = Rigid3::Translation(estimate.tcp_in_flange);
  cell.tool.tcp_covariance_mm2 = estimate.tcp_covariance_mm2;
  cell.tool.cell_tcp_covariance = estimate.covariance.block<6, 3>(0, kTcpIndex);
  cell.tool.method = TcpMethodName(estimate.method);
  cell.tool.calibrated_utc = utc;
  cell.tool.input = input;
  return cell;
}

void SetToolFrame(const ToolFrameEstimate& frame, CellTool* tool) {
  tool->frame = ToolFrameObservabilityName(frame.observability);
  tool->axis_in_tool = frame.axis_in_tool;
  tool->flange_from_tool = frame.flange_from_tool;
  tool->flange_from_tool_covariance = frame.flange_from_tool_covariance;
}

std::string FormatCellJson(const CellFile& cell) {
  ordered_json j;
  j["format"] = "tcpcal-cell";
  j["version"] = kCellFileVersion;
  j["created_utc"] = cell.created_utc;
  if (cell.rig) {
    j["rig"] = {{"name", cell.rig->name},
                {"left", CameraJson(cell.rig->left)},
                {"right", CameraJson(cell.rig->right)},
                {"right_from_left", TransformJson(cell.rig->right_from_left)}};
  } else {
    j["rig"] = nullptr;
  }
  j["sensor_from_base"] = TransformJson(cell.sensor_from_base);
  j["sensor_from_base_covariance"] = Matrix(cell.sensor_from_base_covariance);
  j["tool"] = {{"name", cell.tool.name},
               {"flange_from_tool", TransformJson(cell.tool.flange_from_tool)},
               {"tcp_covariance_mm2", Matrix(cell.tool.tcp_covariance_mm2)},
               {"cell_tcp_covariance", Matrix(cell.tool.cell_tcp_covariance)},
               {"frame", cell.tool.frame},
               {"method", cell.tool.method},
               {"calibrated_utc", cell.tool.calibrated_utc},
               {"input", cell.tool.input}};
  if (cell.tool.frame != "position") {
    j["tool"]["axis_in_tool"] = Matrix(cell.tool.axis_in_tool.transpose())[0];
    j["tool"]["flange_from_tool_covariance"] = Matrix(cell.tool.flange_from_tool_covariance);
  }
  if (!cell.tool.z_from.empty()) j["tool"]["z_from"] = cell.tool.z_from;
  if (!cell.tool.x_toward.empty()) j["tool"]["x_toward"] = cell.tool.x_toward;
  return j.dump(2) + "\n";
}

CellFile ParseCellJson(const std::string& text, const std::string& file) {
  ordered_json j = ParseOrderedJsonText(text, file);
  const Reader r(file);
  if (r.String(r.At(j, "", "format"), "format") != "tcpcal-cell")
    r.Fail("format", "expected \"tcpcal-cell\"");
  // A cell file without a version key is version 1 (the first format had one, but a
  // hand-written file may not); newer versions come from a newer tcpcal and are refused whole,
  // since a key this build does not know may change what the others mean.
  if (j.contains("version")) {
    const ordered_json& version = j.at("version");
    if (!version.is_number_integer() || version.get<long long>() < 1)
      r.Fail("version", "expected a whole number >= 1, got " + version.dump());
    if (version.get<long long>() > kCellFileVersion)
      throw InputError(file + ": format version " + version.dump() +
                       " is newer than this build of tcpcal reads (versions 1 to " +
                       std::to_string(kCellFileVersion) +
                       "): a newer tcpcal wrote it; use that "
                       "version");
  }
  CellFile cell;
  cell.created_utc = r.String(r.At(j, "", "created_utc"), "created_utc");
  const ordered_json& rig = r.At(j, "", "rig");
  if (!rig.is_null()) {
    StereoRig s;
    s.name = r.String(r.At(rig, "rig", "name"), "rig.name");
    s.left = r.CameraOf(r.At(rig, "rig", "left"), "rig.left");
    s.right = r.CameraOf(r.At(rig, "rig", "right"), "rig.right");
    s.right_from_left = r.TransformOf(r.At(rig, "rig", "right_from_left"), "rig.right_from_left");
    cell.rig = s;
  }
  cell.sensor_from_base = r.TransformOf(r.At(j, "", "sensor_from_base"), "sensor_from_base");
  cell.sensor_from_base_covariance =
      r.Covariance(r.At(j, "", "sensor_from_base_covariance"), "sensor_from_base_covariance", 6);
  const ordered_json& tool = r.At(j, "", "tool");
  cell.tool.name = r.String(r.At(tool, "tool", "name"), "tool.name");
  if (cell.tool.name.empty()) r.Fail("tool.name", "empty");
  cell.tool.flange_from_tool =
      r.TransformOf(r.At(tool, "tool", "flange_from_tool"), "tool.flange_from_tool");
  cell.tool.tcp_covariance_mm2 =
      r.Covariance(r.At(tool, "tool", "tcp_covariance_mm2"), "tool.tcp_covariance_mm2", 3);
  cell.tool.cell_tcp_covariance =
      r.MatrixOf(r.At(tool, "tool", "cell_tcp_covariance"), "tool.cell_tcp_covariance", 6, 3);
  // Cells written before tool frames have no "frame": the TCP only.
  if (tool.contains("frame")) cell.tool.frame = r.String(tool.at("frame"), "tool.frame");
  if (cell.tool.frame != "position" && cell.tool.frame != "axis" && cell.tool.frame != "full")
    r.Fail("tool.frame",
           "expected \"position\", \"axis\" or \"full\", got \"" + cell.tool.frame + "\"");
  if (cell.tool.frame != "position") {
    cell.tool.axis_in_tool = r.VectorOf(r.At(tool, "tool", "axis_in_tool"), "tool.axis_in_tool", 3);
    if (std::abs(cell.tool.axis_in_tool.norm() - 1.0) > 1e-6)
      r.Fail("tool.axis_in_tool", "not a unit vector");
    cell.tool.flange_from_tool_covariance = r.Covariance(
        r.At(tool, "tool", "flange_from_tool_covariance"), "tool.flange_from_tool_covariance", 6);
  }
  if (tool.contains("z_from")) cell.tool.z_from = r.String(tool.at("z_from"), "tool.z_from");
  if (tool.contains("x_toward"))
    cell.tool.x_toward = r.String(tool.at("x_toward"), "tool.x_toward");
  cell.tool.method = r.String(r.At(tool, "tool", "method"), "tool.method");
  cell.tool.calibrated_utc = r.String(r.At(tool, "tool", "calibrated_utc"), "tool.calibrated_utc");
  cell.tool.input = r.String(r.At(tool, "tool", "input"), "tool.input");
  return cell;
}

CellFile ReadCellFile(const std::filesystem::path& path) {
  return ParseCellJson(ReadFileToString(path), path.string());
}

void WriteCellFile(const CellFile& cell, const std::filesystem::path& path) {
  WriteFileAtomically(path, FormatCellJson(cell));
}

}  // namespace tcpcal
