// What every binding file of the Python module shares: NumPy arrays checked and converted to
// the library's types (a TypeError for a wrong dtype, a ValueError naming the argument and the
// expected shape), the library's types back as arrays, and the library's failures as the
// module's exceptions (InputError, DegenerateDesignError, CalibrationError).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/util/status.h"

namespace tcpcal::python {

namespace py = pybind11;

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// "(N, 4)" for {-1, 4}: -1 is any length.
std::string ShapeText(const std::vector<py::ssize_t>& shape);

// `obj` (an array or anything numpy.asarray takes) as a C-contiguous float64 array of `shape`
// (-1: any length, at least one). TypeError when its dtype is not a real number (bool, complex,
// text, objects); ValueError when the shape differs or an entry is not finite. `name` is the
// argument's name in every message.
DoubleArray CheckedDoubles(const py::handle& obj, const std::string& name,
                           const std::vector<py::ssize_t>& shape);

// A 4x4 homogeneous transform (mm): its last row must be [0 0 0 1] and its rotation orthonormal
// within the rotation files' tolerance; ValueError naming `name` otherwise.
Rigid3 RigidFromMatrix(const double* m, const std::string& name);
Rigid3 RigidFromArray(const py::handle& obj, const std::string& name);

// A rotation given as a 3x3 matrix or a unit quaternion q_wxyz (4 numbers); ValueError
// otherwise.
Eigen::Quaterniond RotationFromArray(const py::handle& obj, const std::string& name);

Eigen::Vector3d Vector3FromArray(const py::handle& obj, const std::string& name);

// A 2-D uint8 or uint16 NumPy array as the detector's CV_8UC1 image. A uint8 array whose rows
// are contiguous is wrapped, not copied: the caller keeps `obj` alive while the Mat is used. A
// uint16 array gives its high byte (as a 16-bit PNG is read), other layouts a copy. TypeError
// for another type or dtype, ValueError for another number of dimensions.
cv::Mat GreyImageFromArray(const py::handle& obj, const std::string& name);

// Copies into new NumPy arrays.
py::array_t<double> ToArray(const Eigen::Vector2d& v);
py::array_t<double> ToArray(const Eigen::Vector3d& v);
py::array_t<double> ToArray(const Eigen::Matrix2d& m);
py::array_t<double> ToArray(const Eigen::Matrix3d& m);
py::array_t<double> ToArray(const Eigen::Matrix4d& m);
py::array_t<double> ToArray(const Eigen::MatrixXd& m);
py::array_t<double> ToArray(const Rigid3& t);  // 4x4

// The module's exceptions (registered by BindErrors in module.cc).
struct Errors {
  py::object input_error;
  py::object degenerate_design_error;
  py::object calibration_error;
};
const Errors& ModuleErrors();
Errors& MutableErrors();  // module.cc fills it in once

// Raises the exception a failed Status means, with `prefix` + status.ToString() as the message
// (the CLI's wording after "tcpcal: "): kDegenerate -> DegenerateDesignError, kInvalidArgument
// -> InputError, anything else -> CalibrationError.
[[noreturn]] void RaiseStatus(const Status& status, const std::string& prefix = "");

// Raises InputError(message).
[[noreturn]] void RaiseInputError(const std::string& message);

}  // namespace tcpcal::python
