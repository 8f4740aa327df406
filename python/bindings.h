// The parts of the Python module, one binding file each; module.cc calls them in order.
#pragma once

#include <pybind11/pybind11.h>

namespace tcpcal::python {

void BindRig(pybind11::module_& m);         // rig_bindings.cc: StereoRig, Camera, triangulate
void BindDetect(pybind11::module_& m);      // detect_bindings.cc: detect
void BindCalibrate(pybind11::module_& m);   // calibrate_bindings.cc: calibrate, calibrate_dataset
void BindSimulate(pybind11::module_& m);    // simulate_bindings.cc: simulate
void BindController(pybind11::module_& m);  // controller_bindings.cc: tool_data, contact, plan
void BindCheck(pybind11::module_& m);       // check_bindings.cc: check

}  // namespace tcpcal::python
