// gaitopt._core: compiled core of gaitopt (see docs/architecture.md).
#include "bindings.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "gaitopt compiled core: robot model, dynamics and HZD optimization (C++)";
  m.attr("__version__") = GAITOPT_VERSION;
  gaitopt_bindings::bindRobotModel(m);
  gaitopt_bindings::bindDynamics(m);
  gaitopt_bindings::bindMirror(m);
  gaitopt_bindings::bindOptions(m);
  gaitopt_bindings::bindVariant(m);
  gaitopt_bindings::bindGait(m);
  gaitopt_bindings::bindKernels(m);
}
