// tcpcal.StereoRig and tcpcal.Camera: the stereo rig as the library holds it (camera/
// stereo_rig.h), its files and presets, and triangulation with covariance (camera/
// triangulation.h).
#include <string>

#include "binding_util.h"
#include "bindings.h"
#include "pose_inputs.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/camera/triangulation.h"

namespace tcpcal::python {
namespace {

StereoRig LoadRig(const py::object& path, const py::object& extrinsics) {
  if (extrinsics.is_none()) return LoadStereoRig(PathText(path));
  return LoadStereoRig(PathText(path), PathText(extrinsics));
}

StereoRig PresetRig(const std::string& name) {
  StatusOr<StereoRig> rig = StereoRigPreset(name);
  if (!rig.ok()) RaiseInputError(rig.status().message());
  return std::move(rig).value();
}

py::tuple Triangulate(const StereoRig& rig, const py::handle& uv_left, const py::handle& uv_right,
                      double sigma_px, const std::string& method) {
  if (method != "optimal" && method != "linear")
    RaiseInputError("method: expected optimal or linear, got '" + method + "'");
  if (!(std::isfinite(sigma_px) && sigma_px > 0.0))
    RaiseInputError("sigma_px: must be a positive number of pixels, got " +
                    std::to_string(sigma_px));
  const DoubleArray left = CheckedDoubles(uv_left, "uv_left", {-1, 2});
  const DoubleArray right = CheckedDoubles(uv_right, "uv_right", {-1, 2});
  if (left.shape(0) != right.shape(0))
    throw py::value_error("uv_left, uv_right: " + std::to_string(left.shape(0)) + " and " +
                          std::to_string(right.shape(0)) + " rows: give one right pixel per left");
  const py::ssize_t n = left.shape(0);
  py::array_t<double> points({n, py::ssize_t{3}});
  py::array_t<double> covariances({n, py::ssize_t{3}, py::ssize_t{3}});
  auto p = points.mutable_unchecked<2>();
  auto c = covariances.mutable_unchecked<3>();
  TriangulationOptions options;
  options.sigma_px = sigma_px;
  for (py::ssize_t i = 0; i < n; ++i) {
    const Eigen::Vector2d l(left.at(i, 0), left.at(i, 1));
    const Eigen::Vector2d r(right.at(i, 0), right.at(i, 1));
    const StatusOr<Triangulation> t = method == "linear" ? TriangulateLinear(rig, l, r, options)
                                                         : TriangulateOptimal(rig, l, r, options);
    if (!t.ok())
      RaiseStatus(t.status(), "triangulation failed for row " + std::to_string(i) + ": ");
    for (int a = 0; a < 3; ++a) {
      p(i, a) = t->p_in_sensor[a];
      for (int b = 0; b < 3; ++b) c(i, a, b) = t->covariance_mm2(a, b);
    }
  }
  return py::make_tuple(points, covariances);
}

void BindCamera(py::module_& m) {
  py::class_<Camera>(m, "Camera",
                     "A pinhole + Brown-Conrady camera, identical to OpenCV's model (px).")
      .def_readonly("width", &Camera::width, "image width, px (0: unknown)")
      .def_readonly("height", &Camera::height, "image height, px (0: unknown)")
      .def_property_readonly(
          "K", [](const Camera& c) { return ToArray(c.K()); }, "3x3 camera matrix, px")
      .def_property_readonly(
          "distortion",
          [](const Camera& c) {
            py::array_t<double> d(5);
            for (int i = 0; i < 5; ++i) d.mutable_data()[i] = c.dist[i];
            return d;
          },
          "k1, k2, p1, p2, k3 (OpenCV's order)");
}

}  // namespace

void BindRig(py::module_& m) {
  BindCamera(m);
  py::class_<StereoRig>(m, "StereoRig",
                        "A calibrated stereo pair: the left camera is the sensor frame; "
                        "right_from_left maps left-camera points (mm) into the right camera's "
                        "frame (OpenCV's x_right = R x_left + T).")
      .def_static("load", &LoadRig, py::arg("path"), py::arg("extrinsics") = py::none(),
                  "Reads an OpenCV stereo YAML (M1 D1 M2 D2 R T, T in mm; the image size as "
                  "image_width/image_height). With `extrinsics`, `path` is the intrinsics file "
                  "of the two-file form. Raises InputError naming the file and key.")
      .def_static("preset", &PresetRig, py::arg("name"),
                  "A built-in rig: 'paper-2015' (Liu et al. 2015, two 1280x1024 cameras). "
                  "Raises InputError for an unknown name, listing the known ones.")
      .def_static("preset_names", &StereoRigPresetNames, "The built-in rigs' names.")
      .def(
          "save",
          [](const StereoRig& rig, const py::object& path) { SaveStereoRig(rig, PathText(path)); },
          py::arg("path"),
          "Writes the one-file OpenCV YAML that load() reads, atomically. Raises InputError "
          "when the file cannot be written.")
      .def_readonly("name", &StereoRig::name, "the preset's name or the file it was read from")
      .def_readonly("left", &StereoRig::left, "the left camera (the sensor frame)")
      .def_readonly("right", &StereoRig::right, "the right camera")
      .def_property_readonly(
          "right_from_left", [](const StereoRig& r) { return ToArray(r.right_from_left); },
          "4x4 transform from the left camera's frame to the right's, mm")
      .def_readonly("notes", &StereoRig::notes,
                    "what the loader had to do to the data (e.g. R fitted onto SO(3))")
      .def("triangulate", &Triangulate, py::arg("uv_left"), py::arg("uv_right"),
           py::arg("sigma_px") = TriangulationOptions{}.sigma_px, py::arg("method") = "optimal",
           "Triangulates N points from their pixels in both images.\n\n"
           "uv_left, uv_right: (N, 2) arrays of pixels (OpenCV convention: integers are pixel "
           "centres).\nsigma_px: pixel noise, 1 sigma per coordinate, for the covariance.\n"
           "method: 'optimal' (minimises the reprojection error) or 'linear' (DLT).\n\n"
           "Returns (points, covariances): (N, 3) points in the sensor (left camera) frame, mm, "
           "and their (N, 3, 3) covariances, mm^2. Raises DegenerateDesignError for near-"
           "parallel rays, CalibrationError for a point behind a camera.")
      .def("__repr__", [](const StereoRig& r) { return "<tcpcal.StereoRig '" + r.name + "'>"; });
}

}  // namespace tcpcal::python
