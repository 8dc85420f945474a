// Binding of the gait options: GaitOptions' attributes and the option descriptors, both
// generated from hzd::optionDescriptors() (one list of fields, in C++).
#include <cstdlib>
#include <sstream>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "hzd/gait_options.hpp"

namespace py = pybind11;

namespace gaitopt_bindings {

namespace {

std::string floatText(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

/// The typed Python value of an option's text.
py::object value(const hzd::OptionDescriptor& d, const std::string& text) {
  if (d.type == "int") return py::int_(std::strtol(text.c_str(), nullptr, 10));
  if (d.type == "float") return py::float_(std::strtod(text.c_str(), nullptr));
  if (d.type == "bool") return py::bool_(text == "true");
  return py::str(text);
}

/// A typed attribute of GaitOptions for descriptor d.
void addAttribute(py::class_<hzd::GaitOptions>& cls, const hzd::OptionDescriptor& d) {
  const auto get = d.get;
  const auto set = d.set;
  const char* name = d.name.c_str();  // descriptors live for the whole process
  const std::string doc = d.help + " (" + d.group + (d.stored ? ", stored" : "") + ")";
  if (d.type == "int") {
    cls.def_property(
        name, [get](const hzd::GaitOptions& o) { return static_cast<int>(std::strtol(get(o).c_str(), nullptr, 10)); },
        [set](hzd::GaitOptions& o, int v) { set(o, std::to_string(v)); }, doc.c_str());
  } else if (d.type == "float") {
    cls.def_property(
        name, [get](const hzd::GaitOptions& o) { return std::strtod(get(o).c_str(), nullptr); },
        [set](hzd::GaitOptions& o, double v) { set(o, floatText(v)); }, doc.c_str());
  } else if (d.type == "bool") {
    cls.def_property(
        name, [get](const hzd::GaitOptions& o) { return get(o) == "true"; },
        [set](hzd::GaitOptions& o, bool v) { set(o, v ? "true" : "false"); }, doc.c_str());
  } else {
    cls.def_property(
        name, [get](const hzd::GaitOptions& o) { return get(o); },
        [set](hzd::GaitOptions& o, const std::string& v) { set(o, v); }, doc.c_str());
  }
}

}  // namespace

void bindOptions(py::module_& m) {
  py::class_<hzd::OptionDescriptor>(m, "OptionDescriptor",
                                    "One field of GaitOptions (see option_descriptors()).")
      .def_readonly("name", &hzd::OptionDescriptor::name)
      .def_readonly("type", &hzd::OptionDescriptor::type, "'int', 'float', 'bool' or 'str'")
      .def_readonly("group", &hzd::OptionDescriptor::group,
                    "'formulation', 'contact', 'solver', 'warm_start' or 'derivatives'")
      .def_readonly("help", &hzd::OptionDescriptor::help)
      .def_readonly("choices", &hzd::OptionDescriptor::choices,
                    "admissible values of a 'str' option (empty: any)")
      .def_readonly("stored", &hzd::OptionDescriptor::stored,
                    "stored with every gait (formulation, contact, tol, max_iter)")
      .def_readonly("flag", &hzd::OptionDescriptor::flag, "a command-line flag")
      .def_property_readonly(
          "default", [](const hzd::OptionDescriptor& d) { return value(d, d.default_text); },
          "the default value (typed)")
      .def("__repr__", [](const hzd::OptionDescriptor& d) {
        return "<OptionDescriptor " + d.name + ": " + d.type + " = " + d.default_text + " (" +
               d.group + ")>";
      });

  py::class_<hzd::GaitOptions> o(
      m, "GaitOptions",
      "Options of the HZD gait problem (see docs/hzd.md): the formulation (stored with each "
      "gait) and the solver's; attributes as listed by option_descriptors().");
  o.def(py::init<>());
  for (const auto& d : hzd::optionDescriptors()) addAttribute(o, d);
  o.def("mesh_fractions", &hzd::GaitOptions::meshFractions)
      .def("step_time_bounds", &hzd::GaitOptions::stepTimeBounds, py::arg("vx"), py::arg("vy") = 0.0,
           "(lo, hi) [s] of each step duration at the command (vx, vy): [min_step_time, "
           "max_step_time], in the human style narrowed by the walk-ratio window.")
      .def("validate", &hzd::GaitOptions::validate, "Raise ModelError on an out-of-range option.");

  m.def(
      "option_descriptors", []() { return hzd::optionDescriptors(); },
      "Every field of GaitOptions once, in declaration order: name, type, default, group, help, "
      "choices, stored, flag.");
}

}  // namespace gaitopt_bindings
