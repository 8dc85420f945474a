// Binding of the numeric dynamics and the symbolic (CasADi) functions. CasADi functions
// cross the boundary serialized (same casadi version on both sides, pinned in pyproject).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <pinocchio/multibody/data.hpp>

#include "bindings.hpp"
#include "hzd/dynamics.hpp"
#include "hzd/symbolic.hpp"

namespace py = pybind11;

namespace gaitopt_bindings {

void bindDynamics(py::module_& m) {
  m.def(
      "inverse_dynamics",
      [](const hzd::RobotModel& r, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
         const Eigen::VectorXd& a) {
        if (q.size() != r.nq() || v.size() != r.nv() || a.size() != r.nv())
          throw hzd::ModelError("inverse_dynamics: expected q, v, a of size " +
                                std::to_string(r.nq()));
        pinocchio::Data data(r.model);
        return hzd::inverseDynamics(r.model, data, q, v, a);
      },
      py::arg("robot"), py::arg("q"), py::arg("v"), py::arg("a"),
      "tau = RNEA(q, v, a) + armature * a, dim nv (numeric Pinocchio).");
  m.def(
      "symbolic_inverse_dynamics",
      [](const hzd::RobotModel& r) { return py::bytes(hzd::symbolicInverseDynamics(r).serialize()); },
      py::arg("robot"), "Serialized casadi.Function rnea(q, v, a) -> tau built on casadi::SX.");
  m.def(
      "symbolic_frame_placement",
      [](const hzd::RobotModel& r, const std::string& frame) {
        return py::bytes(hzd::symbolicFramePlacement(r, frame).serialize());
      },
      py::arg("robot"), py::arg("frame"), "Serialized casadi.Function pose(q) -> (p, R).");
  m.def(
      "symbolic_center_of_mass",
      [](const hzd::RobotModel& r) { return py::bytes(hzd::symbolicCenterOfMass(r).serialize()); },
      py::arg("robot"), "Serialized casadi.Function com(q) -> c.");
}

}  // namespace gaitopt_bindings
