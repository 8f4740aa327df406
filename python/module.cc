// The extension module tcpcal._tcpcal, which python/tcpcal/__init__.py re-exports as `tcpcal`:
// a thin layer over the library's public API (docs/python.md). Units and frames are the
// library's: mm, px, transforms named target_from_source as 4x4 NumPy arrays.
#include <pybind11/pybind11.h>

#include "binding_util.h"
#include "bindings.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal::python {
namespace {

void BindErrors(py::module_& m) {
  Errors& errors = MutableErrors();
  errors.input_error = py::exception<InputError>(m, "InputError", PyExc_Exception);
  errors.input_error.attr("__doc__") =
      "Bad input: a file, a value or a combination of arguments the library refuses. The "
      "message is the CLI's (which prints it after 'tcpcal: error: '), naming file, line and "
      "field.";
  errors.degenerate_design_error = py::exception<void>(m, "DegenerateDesignError", PyExc_Exception);
  errors.degenerate_design_error.attr("__doc__") =
      "The poses cannot determine the answer (too few, or their rotations do not span enough "
      "axes); the message names the fix. The CLI refuses the same design with exit code 2.";
  errors.calibration_error = py::exception<void>(m, "CalibrationError", PyExc_RuntimeError);
  errors.calibration_error.attr("__doc__") =
      "A calibration, triangulation or detection that failed on valid input (no convergence, "
      "no target found, ...); the message is the library's status.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(ModuleErrors().input_error.ptr(), e.what());
    }
  });
}

}  // namespace
}  // namespace tcpcal::python

PYBIND11_MODULE(_tcpcal, m) {
  using namespace tcpcal::python;  // NOLINT: the module's one entry point
  m.doc() =
      "tcpcal: robot tool centre point (TCP) calibration with a stereo camera. Units: mm, px, "
      "degrees where a name says _deg; transforms are 4x4 arrays named target_from_source "
      "(base_from_flange, sensor_from_base); the sensor frame is the left camera's.";
  m.attr("__version__") = TCPCAL_VERSION;
  BindErrors(m);
  BindRig(m);
  BindDetect(m);
  BindCalibrate(m);
  BindSimulate(m);
  BindController(m);
  BindCheck(m);
}
