// Shared declarations of the binding units.
#pragma once

#include <pybind11/pybind11.h>

namespace gaitopt_bindings {
void bindRobotModel(pybind11::module_& m);
void bindDynamics(pybind11::module_& m);
void bindMirror(pybind11::module_& m);
void bindOptions(pybind11::module_& m);
void bindVariant(pybind11::module_& m);
void bindGait(pybind11::module_& m);
void bindKernels(pybind11::module_& m);
}  // namespace gaitopt_bindings
