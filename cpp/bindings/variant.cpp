// Binding of the typed NLP variant and the kinds of start. A Variant equals (and hashes
// as) its text form, so stored strings ("2d-state+") and Variants compare and key dicts
// alike; strings convert implicitly where a Variant is expected.
#include <pybind11/operators.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "hzd/robot_model.hpp"
#include "hzd/variant.hpp"

namespace py = pybind11;

namespace gaitopt_bindings {

namespace {

/// a == b for a Variant b or its text; False for anything else (unparsable text included).
bool equals(const hzd::Variant& a, const py::object& b) {
  if (py::isinstance<hzd::Variant>(b)) return a == b.cast<hzd::Variant>();
  if (py::isinstance<py::str>(b)) {
    try {
      return a == hzd::Variant::parse(b.cast<std::string>());
    } catch (const hzd::ModelError&) {
      return false;
    }
  }
  return false;
}

}  // namespace

void bindVariant(py::module_& m) {
  py::enum_<hzd::PhaseKind>(m, "PhaseKind", "Phase variable of the virtual constraints.")
      .value("time", hzd::PhaseKind::Time)
      .value("state", hzd::PhaseKind::State);

  py::enum_<hzd::StartKind>(m, "StartKind",
                            "How a solve started (GaitResult.start); each kind has its own "
                            "Ipopt instance per variant.")
      .value("cold", hzd::StartKind::Cold)
      .value("resolve", hzd::StartKind::Resolve)
      .value("new_command", hzd::StartKind::NewCommand)
      .value("lifted", hzd::StartKind::Lifted)
      .value("slower", hzd::StartKind::Slower)
      .value("retry", hzd::StartKind::Retry);

  py::class_<hzd::Variant>(m, "Variant",
                           "An NLP variant of the gait problem: domains (1: one step, mirrored; "
                           "2), phase and direction (+1/-1 for the state phase, 0 for time). "
                           "Text form '1d-time', '2d-state+', ...; '' (falsy) is no variant.")
      .def(py::init<>())
      .def(py::init(&hzd::Variant::parse), py::arg("text"),
           "From the text form ('1d-time', '2d-state+', '1d-state-'; '' is no variant); "
           "ModelError otherwise.")
      .def(py::init([](int domains, hzd::PhaseKind phase, int direction) {
             hzd::Variant v;
             v.domains = domains;
             v.phase = phase;
             v.direction = direction;
             return v;
           }),
           py::arg("domains"), py::arg("phase"), py::arg("direction") = 0)
      .def_static("parse", &hzd::Variant::parse, py::arg("text"))
      .def_readwrite("domains", &hzd::Variant::domains)
      .def_readwrite("phase", &hzd::Variant::phase)
      .def_readwrite("direction", &hzd::Variant::direction)
      .def_property_readonly("two_domain", &hzd::Variant::twoDomain)
      .def_property_readonly("state_phase", &hzd::Variant::statePhase)
      .def("with_domains", &hzd::Variant::withDomains, py::arg("domains"))
      .def("can_warm", &hzd::Variant::canWarm, py::arg("source"),
           "Whether a result of variant `source` gives this one a primal-dual warm start: the "
           "same variant, or the one-step variant of the same phase (through its lift) when "
           "this one has two domains.")
      .def("lifts_from", &hzd::Variant::liftsFrom, py::arg("source"),
           "Whether a result of `source` reaches this variant through a lift.")
      .def("__str__", &hzd::Variant::str)
      .def("__repr__", [](const hzd::Variant& v) { return "Variant('" + v.str() + "')"; })
      .def("__format__", [](const hzd::Variant& v, const py::str& spec) {
        return py::str(v.str()).attr("__format__")(spec);
      })
      .def("__bool__", &hzd::Variant::valid)
      .def("__eq__", &equals, py::is_operator())
      .def("__ne__", [](const hzd::Variant& a, const py::object& b) { return !equals(a, b); },
           py::is_operator())
      .def("__lt__", [](const hzd::Variant& a, const hzd::Variant& b) { return a < b; },
           py::is_operator())
      .def("__hash__", [](const hzd::Variant& v) { return py::hash(py::str(v.str())); })
      .def(py::pickle([](const hzd::Variant& v) { return v.str(); },
                      [](const std::string& s) { return hzd::Variant::parse(s); }));
  py::implicitly_convertible<py::str, hzd::Variant>();
}

}  // namespace gaitopt_bindings
