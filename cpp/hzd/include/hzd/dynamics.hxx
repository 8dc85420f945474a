// Implementation of dynamics.hpp. Include only from the explicit-instantiation units.
#pragma once

#include "hzd/dynamics.hpp"

#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

namespace hzd {

template <typename Scalar>
VectorX<Scalar> inverseDynamics(const pinocchio::ModelTpl<Scalar>& model,
                                pinocchio::DataTpl<Scalar>& data, const VectorX<Scalar>& q,
                                const VectorX<Scalar>& v, const VectorX<Scalar>& a) {
  // Pinocchio (>= 3) adds model.armature .* a to the joint rows itself; the unit test
  // rnea_includes_armature pins that behaviour.
  return pinocchio::rnea(model, data, q, v, a);
}

template <typename Scalar>
void framePlacement(const pinocchio::ModelTpl<Scalar>& model, pinocchio::DataTpl<Scalar>& data,
                    const VectorX<Scalar>& q, pinocchio::FrameIndex frame,
                    Vector3<Scalar>& position, Matrix3<Scalar>& rotation) {
  pinocchio::forwardKinematics(model, data, q);
  const auto& oMf = pinocchio::updateFramePlacement(model, data, frame);
  position = oMf.translation();
  rotation = oMf.rotation();
}

template <typename Scalar>
void frameKinematics(const pinocchio::ModelTpl<Scalar>& model, pinocchio::DataTpl<Scalar>& data,
                     const VectorX<Scalar>& q, const VectorX<Scalar>& v,
                     const VectorX<Scalar>& a, pinocchio::FrameIndex frame,
                     Vector3<Scalar>& position, Matrix3<Scalar>& rotation, Matrix6X<Scalar>& J,
                     Vector6<Scalar>& velocity, Vector6<Scalar>& acceleration) {
  pinocchio::forwardKinematics(model, data, q, v, a);
  const auto& oMf = pinocchio::updateFramePlacement(model, data, frame);
  position = oMf.translation();
  rotation = oMf.rotation();
  velocity = pinocchio::getFrameVelocity(model, data, frame, pinocchio::LOCAL).toVector();
  acceleration = pinocchio::getFrameAcceleration(model, data, frame, pinocchio::LOCAL).toVector();
  J.setZero(6, model.nv);
  pinocchio::computeJointJacobians(model, data, q);
  pinocchio::getFrameJacobian(model, data, frame, pinocchio::LOCAL, J);
}

template <typename Scalar>
Vector3<Scalar> centerOfMass(const pinocchio::ModelTpl<Scalar>& model,
                             pinocchio::DataTpl<Scalar>& data, const VectorX<Scalar>& q) {
  return pinocchio::centerOfMass(model, data, q, false);
}

}  // namespace hzd

/// Explicit instantiation of every algorithm of dynamics.hpp for one scalar type.
#define HZD_INSTANTIATE_DYNAMICS(S)                                                        \
  template hzd::VectorX<S> hzd::inverseDynamics<S>(                                        \
      const pinocchio::ModelTpl<S>&, pinocchio::DataTpl<S>&, const hzd::VectorX<S>&,       \
      const hzd::VectorX<S>&, const hzd::VectorX<S>&);                                     \
  template void hzd::framePlacement<S>(const pinocchio::ModelTpl<S>&,                      \
                                       pinocchio::DataTpl<S>&, const hzd::VectorX<S>&,     \
                                       pinocchio::FrameIndex, hzd::Vector3<S>&,            \
                                       hzd::Matrix3<S>&);                                  \
  template void hzd::frameKinematics<S>(                                                    \
      const pinocchio::ModelTpl<S>&, pinocchio::DataTpl<S>&, const hzd::VectorX<S>&,       \
      const hzd::VectorX<S>&, const hzd::VectorX<S>&, pinocchio::FrameIndex,               \
      hzd::Vector3<S>&, hzd::Matrix3<S>&, hzd::Matrix6X<S>&, hzd::Vector6<S>&,             \
      hzd::Vector6<S>&);                                                                   \
  template hzd::Vector3<S> hzd::centerOfMass<S>(const pinocchio::ModelTpl<S>&,             \
                                                pinocchio::DataTpl<S>&, const hzd::VectorX<S>&);
