// Binding of the numeric dynamics (inverse dynamics, impact map, mass matrix, frame
// Jacobian, Bezier polynomials) and the symbolic (CasADi) functions. CasADi functions
// cross the boundary serialized (same casadi version on both sides, pinned in pyproject).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <pinocchio/multibody/data.hpp>

#include "bindings.hpp"
#include "hzd/bezier.hpp"
#include "hzd/dynamics.hpp"
#include "hzd/impact.hpp"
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

  py::class_<hzd::ImpactResult>(m, "ImpactResult")
      .def_readonly("v_plus", &hzd::ImpactResult::v_plus)
      .def_readonly("impulse", &hzd::ImpactResult::impulse);
  m.def("impact_map", &hzd::impactMap, py::arg("robot"), py::arg("q"), py::arg("v_minus"),
        py::arg("contact_frame"), py::arg("contact_dim") = 6,
        "Rigid plastic impact of a frame: (v_plus (nv), impulse (contact_dim, LOCAL)).");
  m.def("mass_matrix", &hzd::massMatrix, py::arg("robot"), py::arg("q"));
  m.def("frame_jacobian", &hzd::frameJacobian, py::arg("robot"), py::arg("q"), py::arg("frame"));
  m.def(
      "bezier",
      [](const std::vector<double>& alpha, double tau) {
        const auto b = hzd::bezier<double>(alpha, static_cast<int>(alpha.size()) - 1, tau);
        return std::make_tuple(b[0], b[1], b[2]);
      },
      py::arg("alpha"), py::arg("tau"), "(b, db/dtau, d2b/dtau2) of a Bezier polynomial.");
}

}  // namespace gaitopt_bindings
