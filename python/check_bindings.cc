// tcpcal.check: `tcpcal check` as a library call (pipeline/check.h CheckTool): has the tool
// moved since the cell file's calibration, from 1-3 poses?
#include <cmath>
#include <string>
#include <vector>

#include "binding_util.h"
#include "bindings.h"
#include "pose_inputs.h"
#include "tcpcal/dataset/cell_file.h"
#include "tcpcal/pipeline/check.h"

namespace tcpcal::python {
namespace {

CheckMeasurements Measurements(const CellFile& cell, const std::string& cell_path,
                               const py::object& poses, const py::object& observations,
                               const py::object& points, const py::object& dataset,
                               const std::string& pose_format) {
  CheckMeasurements m;
  if (!dataset.is_none()) {
    if (!poses.is_none() || !observations.is_none() || !points.is_none())
      RaiseInputError(
          "check: give either a dataset folder or poses with observations/points, not both");
    const std::string dir = PathText(dataset);
    py::gil_scoped_release release;
    m.images = LoadImageDataset(dir);
    m.notes = m.images->notes;
    for (const std::string& s : m.images->SkippedPoses()) m.notes.push_back("skipped " + s);
    return m;
  }
  if (poses.is_none() || observations.is_none() == points.is_none())
    RaiseInputError(
        "check: give a dataset folder, or poses with exactly one of observations and points");
  const std::vector<RobotPose> robot_poses =
      PosesFromPython(poses, pose_format, nullptr, py::none(), py::none());
  if (!points.is_none()) {
    m.points = PointSamples(robot_poses, points, &m.unmeasured_poses);
  } else {
    if (!cell.rig)
      RaiseInputError("observations: " + cell_path +
                      " has no stereo rig (it came from 3-D points): give points");
    m.pixels = PixelSamples(robot_poses, observations, &m.unmeasured_poses);
  }
  return m;
}

py::dict CheckDict(const ToolCheck& c) {
  const TcpDeviation& d = c.tcp;
  py::dict j;
  j["passed"] = c.passed;
  j["verdict"] = c.verdict;
  j["reference_tcp_mm"] = ToArray(d.reference_tcp_mm);
  j["current_tcp_mm"] = ToArray(d.current_tcp_mm);
  j["deviation_mm"] = ToArray(d.deviation_mm);
  j["deviation_covariance_mm2"] = ToArray(d.covariance_mm2);
  j["deviation_sigma_mm"] = ToArray(d.sigma_mm);
  j["deviation_norm_mm"] = d.deviation_norm_mm;
  j["sigma_along_deviation_mm"] = d.sigma_along_deviation_mm;
  j["mahalanobis"] = d.mahalanobis;
  j["p_value"] = d.p_value;
  j["detectable_mm"] = d.detectable_mm;
  py::list per_pose;
  for (const TcpCheck& p : c.poses) {
    py::dict e;
    e["id"] = p.id;
    e["deviation_in_sensor_mm"] = ToArray(p.deviation_in_sensor);
    e["deviation_mm"] = p.deviation_mm;
    e["sigma_along_deviation_mm"] = p.sigma_along_deviation_mm;
    e["p_value"] = p.p_value;
    per_pose.append(e);
  }
  j["poses"] = per_pose;
  if (c.axis) {
    const ToolAxisDeviation& a = c.axis->deviation;
    py::dict axis;
    axis["passed"] = a.passed;
    axis["verdict"] = a.verdict;
    axis["angle_deg"] = a.angle_deg;
    axis["sigma_along_deviation_deg"] = a.sigma_along_deviation_deg;
    axis["mahalanobis"] = a.mahalanobis;
    axis["p_value"] = a.p_value;
    axis["detectable_deg"] = a.detectable_deg;
    axis["axis_in_tool"] = ToArray(a.axis_in_tool);
    j["axis"] = axis;
  } else {
    j["axis"] = py::none();
  }
  j["notes"] = c.notes;
  j["corrected_flange_from_tool"] = ToArray(c.corrected_flange_from_tool);
  return j;
}

py::dict CheckCall(const py::object& cell_path, const py::object& poses,
                   const py::object& observations, const py::object& points,
                   const py::object& dataset, const std::string& pose_format, double tolerance_mm,
                   double tolerance_deg, double significance, double sigma_px,
                   double point_sigma_mm, double robot_sigma_mm, double robot_sigma_deg) {
  CheckPositiveArg("tolerance_mm", tolerance_mm, true);
  CheckPositiveArg("tolerance_deg", tolerance_deg, true);
  if (!(significance > 0.0 && significance < 1.0))
    RaiseInputError("significance: must be in (0, 1), got " + std::to_string(significance));
  CheckPositiveArg("sigma_px", sigma_px, false);
  CheckPositiveArg("point_sigma_mm", point_sigma_mm, false);
  CheckPositiveArg("robot_sigma_mm", robot_sigma_mm, true);
  CheckPositiveArg("robot_sigma_deg", robot_sigma_deg, true);
  const std::string path = PathText(cell_path);
  const CellFile cell = ReadCellFile(path);
  ToolCheckOptions options;
  options.tolerance_mm = tolerance_mm;
  options.tolerance_deg = tolerance_deg;
  options.significance = significance;
  options.noise.sigma_px = sigma_px;
  options.noise.point_sigma_mm = point_sigma_mm;
  options.noise.robot_sigma_mm = robot_sigma_mm;
  options.noise.robot_sigma_deg = robot_sigma_deg;
  const CheckMeasurements m =
      Measurements(cell, path, poses, observations, points, dataset, pose_format);
  StatusOr<ToolCheck> check = Status(StatusCode::kNotFound, "not run");
  {
    py::gil_scoped_release release;
    check = CheckTool(m, cell, options);
  }
  if (!check.ok()) {
    if (check.status().code() != StatusCode::kNotFound) RaiseInputError(check.status().message());
    RaiseStatus(check.status(), "check: ");
  }
  return CheckDict(*check);
}

constexpr const char* kCheckDoc =
    R"(After a collision, has the tool moved? `tcpcal check` as a library call.

cell: the cell.json of an earlier calibration (tcpcal calibrate --cell), whose sensor_from_base
  and tool are held fixed.
The check poses (1-3 suffice), one of: dataset (a dataset folder of images), or poses with
  observations ((N, 4) px) or points ((N, 3) mm, sensor frame), in the forms calibrate() takes.
Keyword arguments: pose_format, tolerance_mm (largest harmless TCP change), tolerance_deg
(largest harmless turn of the tool axis), significance (the probability of failing an unchanged
tool), sigma_px, point_sigma_mm, robot_sigma_mm, robot_sigma_deg.

Returns a dict: passed, verdict, reference_tcp_mm and current_tcp_mm (flange frame),
deviation_mm with its covariance and sigma, mahalanobis, p_value, detectable_mm, per-pose
checks, the axis check (or None), notes, corrected_flange_from_tool (4x4). Raises InputError
for bad input, CalibrationError when no pose gives a check.)";

}  // namespace

void BindCheck(py::module_& m) {
  m.def("check", &CheckCall, kCheckDoc, py::arg("cell"), py::arg("poses") = py::none(),
        py::arg("observations") = py::none(), py::arg("points") = py::none(), py::kw_only(),
        py::arg("dataset") = py::none(), py::arg("pose_format") = "abb",
        py::arg("tolerance_mm") = ToolCheckOptions{}.tolerance_mm,
        py::arg("tolerance_deg") = ToolCheckOptions{}.tolerance_deg,
        py::arg("significance") = ToolCheckOptions{}.significance,
        py::arg("sigma_px") = NoiseModel{}.sigma_px,
        py::arg("point_sigma_mm") = NoiseModel{}.point_sigma_mm, py::arg("robot_sigma_mm") = 0.02,
        py::arg("robot_sigma_deg") = 0.002);
}

}  // namespace tcpcal::python
