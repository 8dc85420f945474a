// Binding of hzd::RobotModel and hzd::summarize.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "hzd/robot_model.hpp"

namespace py = pybind11;

namespace gaitopt_bindings {

void bindRobotModel(py::module_& m) {
  py::register_exception<hzd::ModelError>(m, "ModelError", PyExc_ValueError);

  py::class_<hzd::RobotModel>(m, "RobotModel",
                              "Floating-base robot from a URDF: q = [p(3), yaw, pitch, roll, "
                              "joints(nu)], nq == nv == 6 + nu, qdot == v.")
      .def_static("from_urdf", &hzd::RobotModel::fromUrdf, py::arg("urdf_path"),
                  py::arg("required_joints") = std::vector<std::string>{},
                  py::arg("armature") = Eigen::VectorXd(),
                  "Load a URDF; raises ModelError (one line) on any problem.")
      .def_property_readonly("nq", &hzd::RobotModel::nq)
      .def_property_readonly("nv", &hzd::RobotModel::nv)
      .def_property_readonly("nu", &hzd::RobotModel::nu)
      .def_readonly("joint_names", &hzd::RobotModel::joint_names)
      .def_readonly("urdf_path", &hzd::RobotModel::urdf_path)
      .def_property_readonly("position_lower", &hzd::RobotModel::positionLower)
      .def_property_readonly("position_upper", &hzd::RobotModel::positionUpper)
      .def_property_readonly("velocity_limit", &hzd::RobotModel::velocityLimit)
      .def_property_readonly("effort_limit", &hzd::RobotModel::effortLimit)
      .def_property_readonly("armature", &hzd::RobotModel::armature)
      .def_property_readonly("total_mass", &hzd::RobotModel::totalMass)
      .def("joint_index", &hzd::RobotModel::jointIndex, py::arg("name"))
      .def("has_frame", &hzd::RobotModel::hasFrame, py::arg("name"))
      .def("neutral", &hzd::RobotModel::neutral)
      .def("configuration", &hzd::RobotModel::configuration, py::arg("joints"),
           py::arg("base") = Eigen::VectorXd::Zero(6))
      .def("actuation_matrix", &hzd::RobotModel::actuationMatrix);

  py::class_<hzd::BodyMass>(m, "BodyMass")
      .def_readonly("name", &hzd::BodyMass::name)
      .def_readonly("mass", &hzd::BodyMass::mass);

  py::class_<hzd::ModelSummary>(m, "ModelSummary")
      .def_readonly("urdf_path", &hzd::ModelSummary::urdf_path)
      .def_readonly("nq", &hzd::ModelSummary::nq)
      .def_readonly("nv", &hzd::ModelSummary::nv)
      .def_readonly("nu", &hzd::ModelSummary::nu)
      .def_readonly("joint_names", &hzd::ModelSummary::joint_names)
      .def_readonly("lower", &hzd::ModelSummary::lower)
      .def_readonly("upper", &hzd::ModelSummary::upper)
      .def_readonly("velocity", &hzd::ModelSummary::velocity)
      .def_readonly("effort", &hzd::ModelSummary::effort)
      .def_readonly("armature", &hzd::ModelSummary::armature)
      .def_readonly("bodies", &hzd::ModelSummary::bodies)
      .def_readonly("total_mass", &hzd::ModelSummary::total_mass)
      .def_readonly("height", &hzd::ModelSummary::height)
      .def_readonly("com_height", &hzd::ModelSummary::com_height);

  m.def("summarize", &hzd::summarize, py::arg("robot"), py::arg("top_frame"),
        py::arg("foot_frames"), py::arg("joints") = Eigen::VectorXd(),
        "Masses, limits, height (top frame over lowest foot) and CoM height at `joints`.");
}

}  // namespace gaitopt_bindings
