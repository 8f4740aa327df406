#include "binding_util.h"

#include <cmath>
#include <string>

#include "tcpcal/util/check.h"
#include "tcpcal/vision/image_file.h"

namespace tcpcal::python {

std::string ShapeText(const std::vector<py::ssize_t>& shape) {
  std::string text = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) text += ", ";
    text += shape[i] < 0 ? "N" : std::to_string(shape[i]);
  }
  return text + (shape.size() == 1 ? ",)" : ")");
}

DoubleArray CheckedDoubles(const py::handle& obj, const std::string& name,
                           const std::vector<py::ssize_t>& shape) {
  const py::array a = py::module_::import("numpy").attr("asarray")(obj);
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::type_error(name + ": expected an array of real numbers, got dtype " +
                         py::str(a.dtype()).cast<std::string>());
  }
  std::vector<py::ssize_t> got(a.shape(), a.shape() + a.ndim());
  bool same = got.size() == shape.size();
  for (size_t i = 0; same && i < shape.size(); ++i)
    same = shape[i] < 0 ? got[i] > 0 : got[i] == shape[i];
  if (!same) {
    throw py::value_error(name + ": expected shape " + ShapeText(shape) + ", got " +
                          ShapeText(got));
  }
  DoubleArray d = DoubleArray::ensure(a);
  for (py::ssize_t i = 0; i < d.size(); ++i) {
    if (!std::isfinite(d.data()[i])) throw py::value_error(name + ": every entry must be finite");
  }
  return d;
}

Rigid3 RigidFromMatrix(const double* m, const std::string& name) {
  if (m[12] != 0.0 || m[13] != 0.0 || m[14] != 0.0 || m[15] != 1.0)
    throw py::value_error(name + ": the last row of a 4x4 transform must be [0, 0, 0, 1]");
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = m[4 * i + j];
  }
  const StatusOr<Rigid3> t =
      Rigid3::FromRotationMatrix(r, Eigen::Vector3d(m[3], m[7], m[11]), kRotationFileTolerance);
  if (!t.ok()) throw py::value_error(name + ": " + t.status().message());
  return *t;
}

Rigid3 RigidFromArray(const py::handle& obj, const std::string& name) {
  return RigidFromMatrix(CheckedDoubles(obj, name, {4, 4}).data(), name);
}

Eigen::Quaterniond RotationFromArray(const py::handle& obj, const std::string& name) {
  const py::array a = py::module_::import("numpy").attr("asarray")(obj);
  if (a.ndim() == 1) {
    const DoubleArray q = CheckedDoubles(obj, name, {4});
    const Eigen::Quaterniond quat(q.data()[0], q.data()[1], q.data()[2], q.data()[3]);
    if (std::abs(quat.norm() - 1.0) > 1e-6)
      throw py::value_error(name + ": a quaternion q_wxyz must be unit (norm " +
                            std::to_string(quat.norm()) + ")");
    return quat.normalized();
  }
  const DoubleArray m = CheckedDoubles(obj, name, {3, 3});
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = m.data()[3 * i + j];
  }
  const StatusOr<Rigid3> t = Rigid3::FromRotationMatrix(r, Eigen::Vector3d::Zero());
  if (!t.ok()) throw py::value_error(name + ": " + t.status().message());
  return t->rotation;
}

Eigen::Vector3d Vector3FromArray(const py::handle& obj, const std::string& name) {
  const DoubleArray v = CheckedDoubles(obj, name, {3});
  return Eigen::Vector3d(v.data()[0], v.data()[1], v.data()[2]);
}

cv::Mat GreyImageFromArray(const py::handle& obj, const std::string& name) {
  if (!py::isinstance<py::array>(obj)) {
    throw py::type_error(name + ": expected a 2-D NumPy array of uint8 or uint16, got " +
                         py::str(py::type::of(obj).attr("__name__")).cast<std::string>());
  }
  py::array a = py::reinterpret_borrow<py::array>(obj);
  const bool eight = a.dtype().is(py::dtype::of<uint8_t>());
  const bool sixteen = a.dtype().is(py::dtype::of<uint16_t>());
  if (!eight && !sixteen) {
    throw py::type_error(name + ": expected dtype uint8 or uint16, got " +
                         py::str(a.dtype()).cast<std::string>());
  }
  if (a.ndim() != 2) {
    throw py::value_error(name +
                          ": expected a 2-D grey image of shape (height, width), got shape " +
                          ShapeText(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim())));
  }
  if (a.shape(0) == 0 || a.shape(1) == 0) throw py::value_error(name + ": empty image");
  const py::ssize_t item = a.itemsize();
  const bool rows_contiguous =
      a.strides(1) == item && a.strides(0) >= a.shape(1) * item && a.strides(0) % item == 0;
  const int type = eight ? CV_8UC1 : CV_16UC1;
  const int rows = static_cast<int>(a.shape(0));
  const int cols = static_cast<int>(a.shape(1));
  cv::Mat view;
  if (rows_contiguous) {
    view =
        cv::Mat(rows, cols, type, const_cast<void*>(a.data()), static_cast<size_t>(a.strides(0)));
  } else {
    const py::array c = py::module_::import("numpy").attr("ascontiguousarray")(a);
    view = cv::Mat(rows, cols, type, const_cast<void*>(c.data())).clone();
  }
  return EightBitImage(view);
}

py::array_t<double> ToArray(const Eigen::MatrixXd& m) {
  py::array_t<double> a({m.rows(), m.cols()});
  auto w = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) w(i, j) = m(i, j);
  }
  return a;
}

py::array_t<double> ToArray(const Eigen::Vector2d& v) {
  py::array_t<double> a(2);
  a.mutable_data()[0] = v.x();
  a.mutable_data()[1] = v.y();
  return a;
}

py::array_t<double> ToArray(const Eigen::Vector3d& v) {
  py::array_t<double> a(3);
  for (int i = 0; i < 3; ++i) a.mutable_data()[i] = v[i];
  return a;
}

py::array_t<double> ToArray(const Eigen::Matrix2d& m) { return ToArray(Eigen::MatrixXd(m)); }
py::array_t<double> ToArray(const Eigen::Matrix3d& m) { return ToArray(Eigen::MatrixXd(m)); }
py::array_t<double> ToArray(const Eigen::Matrix4d& m) { return ToArray(Eigen::MatrixXd(m)); }
py::array_t<double> ToArray(const Rigid3& t) { return ToArray(t.ToMatrix4d()); }

Errors& MutableErrors() {
  static Errors* errors = new Errors();  // outlives the interpreter's teardown
  return *errors;
}

const Errors& ModuleErrors() { return MutableErrors(); }

void RaiseStatus(const Status& status, const std::string& prefix) {
  TCPCAL_CHECK(!status.ok());
  const Errors& e = ModuleErrors();
  const py::object& type = status.code() == StatusCode::kDegenerate ? e.degenerate_design_error
                           : status.code() == StatusCode::kInvalidArgument ? e.input_error
                                                                           : e.calibration_error;
  PyErr_SetString(type.ptr(), (prefix + status.ToString()).c_str());
  throw py::error_already_set();
}

void RaiseInputError(const std::string& message) {
  PyErr_SetString(ModuleErrors().input_error.ptr(), message.c_str());
  throw py::error_already_set();
}

}  // namespace tcpcal::python
