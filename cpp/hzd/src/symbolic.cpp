// The one translation unit that instantiates Pinocchio on casadi::SX.
// pinocchio/autodiff/casadi.hpp must come before any other Pinocchio header.
#include <pinocchio/autodiff/casadi.hpp>

#include "hzd/dynamics.hxx"
#include "hzd/symbolic.hpp"

HZD_INSTANTIATE_DYNAMICS(casadi::SX)

namespace hzd {
namespace {

using SX = casadi::SX;
using ModelSX = pinocchio::ModelTpl<SX>;
using DataSX = pinocchio::DataTpl<SX>;

/// A column of n scalar symbols and the Eigen vector holding the same symbols.
struct SymVec {
  SX sx;
  VectorX<SX> eig;
  SymVec(const std::string& name, int n) : sx(SX::sym(name, n)), eig(n) {
    for (int i = 0; i < n; ++i) eig[i] = sx(i);
  }
};

template <typename Derived>
SX toSX(const Eigen::MatrixBase<Derived>& m) {
  SX out = SX::zeros(static_cast<casadi_int>(m.rows()), static_cast<casadi_int>(m.cols()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) out(i, j) = m(i, j);
  return out;
}

}  // namespace

casadi::Function symbolicInverseDynamics(const RobotModel& robot) {
  const ModelSX model = robot.model.cast<SX>();
  DataSX data(model);
  SymVec q("q", model.nq), v("v", model.nv), a("a", model.nv);
  const VectorX<SX> tau = inverseDynamics(model, data, q.eig, v.eig, a.eig);
  return casadi::Function("rnea", {q.sx, v.sx, a.sx}, {toSX(tau)}, {"q", "v", "a"}, {"tau"});
}

casadi::Function symbolicFramePlacement(const RobotModel& robot, const std::string& frame) {
  const auto id = robot.frameId(frame);
  const ModelSX model = robot.model.cast<SX>();
  DataSX data(model);
  SymVec q("q", model.nq);
  Vector3<SX> p;
  Matrix3<SX> R;
  framePlacement(model, data, q.eig, id, p, R);
  return casadi::Function("pose_" + frame, {q.sx}, {toSX(p), toSX(R)}, {"q"}, {"p", "R"});
}

casadi::Function symbolicFrameKinematics(const RobotModel& robot, const std::string& frame) {
  const auto id = robot.frameId(frame);
  const ModelSX model = robot.model.cast<SX>();
  DataSX data(model);
  SymVec q("q", model.nq), v("v", model.nv), a("a", model.nv);
  Vector3<SX> p;
  Matrix3<SX> R;
  Matrix6X<SX> J(6, model.nv);
  Vector6<SX> vel, acc;
  frameKinematics(model, data, q.eig, v.eig, a.eig, id, p, R, J, vel, acc);
  return casadi::Function("kin_" + frame, {q.sx, v.sx, a.sx},
                          {toSX(p), toSX(R), toSX(J), toSX(vel), toSX(acc)}, {"q", "v", "a"},
                          {"p", "R", "J", "vel", "acc"});
}

casadi::Function symbolicCenterOfMass(const RobotModel& robot) {
  const ModelSX model = robot.model.cast<SX>();
  DataSX data(model);
  SymVec q("q", model.nq);
  const Vector3<SX> c = centerOfMass(model, data, q.eig);
  return casadi::Function("com", {q.sx}, {toSX(c)}, {"q"}, {"c"});
}

}  // namespace hzd
