#include "pose_inputs.h"

#include <cmath>
#include <string>

#include "tcpcal/controller/vendor_pose.h"
#include "tcpcal/dataset/measurement_file.h"
#include "tcpcal/robot/irb2400.h"
#include "tcpcal/tool/pose_kind.h"

namespace tcpcal::python {
namespace {

std::string DefaultId(size_t i, size_t n) {
  std::string digits = std::to_string(i + 1);
  const size_t width = std::max<size_t>(2, std::to_string(n).size());
  return "p" + std::string(width - std::min(width, digits.size()), '0') + digits;
}

std::vector<Rigid3> TransformsFromArray(const py::handle& obj, const PoseFileFormat& format) {
  const py::array a = py::module_::import("numpy").attr("asarray")(obj);
  std::vector<Rigid3> out;
  if (a.ndim() == 3) {
    const DoubleArray m = CheckedDoubles(obj, "poses", {-1, 4, 4});
    for (py::ssize_t i = 0; i < m.shape(0); ++i)
      out.push_back(RigidFromMatrix(m.data(i, 0, 0), "poses[" + std::to_string(i) + "]"));
    return out;
  }
  if (format.layout == PoseFileFormat::Layout::kJoints)
    throw py::value_error(
        "poses: joint angles are read from a pose file or strings (pose_format='joints'), not "
        "an array");
  const py::ssize_t k = static_cast<py::ssize_t>(VendorPoseFieldNames(format.convention).size());
  if (a.ndim() != 2) {
    throw py::value_error("poses: expected shape (N, 4, 4) (base_from_flange, mm) or (N, " +
                          std::to_string(k) + ") (" + PoseConventionName(format.convention) +
                          " numbers), got " +
                          ShapeText(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim())));
  }
  const DoubleArray v = CheckedDoubles(obj, "poses", {-1, k});
  for (py::ssize_t i = 0; i < v.shape(0); ++i) {
    const std::vector<double> numbers(v.data(i, 0), v.data(i, 0) + k);
    out.push_back(
        FromVendorPoseNumbers(format.convention, numbers, "poses[" + std::to_string(i) + "]"));
  }
  return out;
}

void ApplyIdsAndKinds(const py::object& ids, const py::object& kinds,
                      std::vector<RobotPose>* poses) {
  const size_t n = poses->size();
  if (!ids.is_none()) {
    const auto list = ids.cast<std::vector<std::string>>();
    if (list.size() != n)
      throw py::value_error("ids: " + std::to_string(list.size()) + " ids for " +
                            std::to_string(n) + " poses");
    for (size_t i = 0; i < n; ++i) (*poses)[i].id = list[i];
  }
  if (!kinds.is_none()) {
    const auto list = kinds.cast<std::vector<std::optional<std::string>>>();
    if (list.size() != n)
      throw py::value_error("kinds: " + std::to_string(list.size()) + " kinds for " +
                            std::to_string(n) + " poses");
    for (size_t i = 0; i < n; ++i) {
      if (!list[i]) continue;
      const std::optional<PoseKind> kind = ParsePoseKind(*list[i]);
      if (!kind)
        RaiseInputError("kinds[" + std::to_string(i) +
                        "]: expected translation or orientation, got '" + *list[i] + "'");
      (*poses)[i].kind = kind;
    }
  }
}

}  // namespace

bool IsPath(const py::handle& obj) {
  return py::isinstance<py::str>(obj) ||
         py::isinstance(obj, py::module_::import("os").attr("PathLike"));
}

std::string PathText(const py::handle& obj) {
  return py::module_::import("os").attr("fspath")(obj).cast<std::string>();
}

const SerialChain* RobotByName(const py::object& name) {
  if (name.is_none()) return nullptr;
  const std::string text = py::str(name);
  if (text != "irb2400") RaiseInputError("robot: expected irb2400, got '" + text + "'");
  static const SerialChain robot = Irb2400();
  return &robot;
}

std::vector<RobotPose> PosesFromPython(const py::handle& poses, const std::string& pose_format,
                                       const SerialChain* robot, const py::object& ids,
                                       const py::object& kinds) {
  const PoseFileFormat format = ParsePoseFileFormat(pose_format, "pose_format");
  PoseFileOptions options;
  options.robot = robot;
  std::vector<RobotPose> out;
  if (IsPath(poses)) {
    out = ReadPoseFile(PathText(poses), format, options);
  } else if (py::isinstance<py::list>(poses) && py::len(poses) > 0 &&
             py::isinstance<py::str>(poses.cast<py::list>()[0])) {
    const auto texts = poses.cast<std::vector<std::string>>();
    for (size_t i = 0; i < texts.size(); ++i) {
      RobotPose p;
      p.base_from_flange =
          ParsePoseString(texts[i], format, "poses[" + std::to_string(i) + "]", options);
      out.push_back(std::move(p));
    }
  } else {
    for (const Rigid3& t : TransformsFromArray(poses, format)) {
      RobotPose p;
      p.base_from_flange = t;
      out.push_back(std::move(p));
    }
  }
  if (out.empty()) throw py::value_error("poses: no poses");
  for (size_t i = 0; i < out.size(); ++i) {
    if (out[i].id.empty()) out[i].id = DefaultId(i, out.size());
  }
  ApplyIdsAndKinds(ids, kinds, &out);
  return out;
}

std::vector<PixelSample> PixelSamples(const std::vector<RobotPose>& poses,
                                      const py::handle& observations,
                                      std::vector<std::string>* skipped) {
  if (IsPath(observations)) {
    const std::string path = PathText(observations);
    return JoinByPoseId(poses, ReadObservationsCsv(path), path, skipped);
  }
  const DoubleArray a = CheckedDoubles(observations, "observations", {-1, 4});
  if (static_cast<size_t>(a.shape(0)) != poses.size())
    throw py::value_error("observations: " + std::to_string(a.shape(0)) + " rows for " +
                          std::to_string(poses.size()) + " poses: give one row per pose");
  std::vector<PixelSample> samples;
  for (size_t i = 0; i < poses.size(); ++i) {
    PixelSample s;
    s.id = poses[i].id;
    s.base_from_flange = poses[i].base_from_flange;
    s.kind = poses[i].kind;
    s.uv_left = Eigen::Vector2d(a.at(i, 0), a.at(i, 1));
    s.uv_right = Eigen::Vector2d(a.at(i, 2), a.at(i, 3));
    samples.push_back(std::move(s));
  }
  return samples;
}

std::vector<PointSample> PointSamples(const std::vector<RobotPose>& poses, const py::handle& points,
                                      std::vector<std::string>* skipped) {
  if (IsPath(points)) {
    const std::string path = PathText(points);
    return JoinByPoseId(poses, ReadPointsCsv(path), path, skipped);
  }
  const DoubleArray a = CheckedDoubles(points, "points", {-1, 3});
  if (static_cast<size_t>(a.shape(0)) != poses.size())
    throw py::value_error("points: " + std::to_string(a.shape(0)) + " rows for " +
                          std::to_string(poses.size()) + " poses: give one row per pose");
  std::vector<PointSample> samples;
  for (size_t i = 0; i < poses.size(); ++i) {
    PointSample s;
    s.id = poses[i].id;
    s.base_from_flange = poses[i].base_from_flange;
    s.kind = poses[i].kind;
    s.p_in_sensor = Eigen::Vector3d(a.at(i, 0), a.at(i, 1), a.at(i, 2));
    samples.push_back(std::move(s));
  }
  return samples;
}

void CheckPositiveArg(const std::string& name, double value, bool allow_zero) {
  if (!std::isfinite(value) || value < 0.0 || (!allow_zero && value == 0.0))
    RaiseInputError(name + ": must be a " + (allow_zero ? "non-negative" : "positive") +
                    " number, got " + std::to_string(value));
}

}  // namespace tcpcal::python
