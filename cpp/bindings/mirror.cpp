// Binding of the left/right mirror map (the robot's, handed to GaitProblem; or derived
// from the joint names).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "hzd/mirror.hpp"

namespace py = pybind11;

namespace gaitopt_bindings {

void bindMirror(py::module_& m) {
  py::class_<hzd::MirrorMap>(m, "MirrorMap")
      .def(py::init(&hzd::MirrorMap::fromPermutation), py::arg("perm"), py::arg("sign"),
           "The map as (perm, sign): mirrored joint i takes joint perm[i] times sign[i]; "
           "ModelError unless an involution.")
      .def_static("from_joint_names", &hzd::MirrorMap::fromJointNames, py::arg("names"))
      .def_readonly("perm", &hzd::MirrorMap::perm)
      .def_readonly("sign", &hzd::MirrorMap::sign)
      .def("state", &hzd::MirrorMap::state, py::arg("x"))
      .def("joints", &hzd::MirrorMap::joints, py::arg("u"))
      .def_static("wrench", &hzd::MirrorMap::wrench, py::arg("w"));
}

}  // namespace gaitopt_bindings
