// gaitopt HZD core: the rigid-body quantities the optimizer needs, templated on the scalar.
//
// Declared here, implemented in dynamics.hxx, explicitly instantiated for `double`
// (dynamics.cpp) and `casadi::SX` (symbolic.cpp, the only unit that instantiates
// Pinocchio on casadi::SX). Include dynamics.hxx only from those two files.
#pragma once

#include <Eigen/Core>
#include <pinocchio/multibody/fwd.hpp>

namespace hzd {

template <typename Scalar>
using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
template <typename Scalar>
using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
template <typename Scalar>
using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;

/// Inverse dynamics by RNEA, including rotor armature on the joint diagonal:
///   tau = M(q) a + C(q, v) v + g(q)
/// q: configuration, dim nq; v: velocity, dim nv; a: acceleration, dim nv.
/// Returns tau, dim nv (generalised forces, base rows first).
template <typename Scalar>
VectorX<Scalar> inverseDynamics(const pinocchio::ModelTpl<Scalar>& model,
                                pinocchio::DataTpl<Scalar>& data, const VectorX<Scalar>& q,
                                const VectorX<Scalar>& v, const VectorX<Scalar>& a);

/// Placement of frame `frame` in the world at q (dim nq): position (3) and rotation (3x3).
template <typename Scalar>
void framePlacement(const pinocchio::ModelTpl<Scalar>& model, pinocchio::DataTpl<Scalar>& data,
                    const VectorX<Scalar>& q, pinocchio::FrameIndex frame,
                    Vector3<Scalar>& position, Matrix3<Scalar>& rotation);

template <typename Scalar>
using Matrix6X = Eigen::Matrix<Scalar, 6, Eigen::Dynamic>;
template <typename Scalar>
using Vector6 = Eigen::Matrix<Scalar, 6, 1>;

/// Kinematics of one frame at (q, v, a), all in the frame's LOCAL axes:
///   position (3) and rotation (3x3) in the world;
///   J (6 x nv): LOCAL frame Jacobian, spatial velocity = J v (linear; angular);
///   velocity (6) = J v;  acceleration (6) = J a + Jdot v (spatial acceleration).
/// q: dim nq; v, a: dim nv.
template <typename Scalar>
void frameKinematics(const pinocchio::ModelTpl<Scalar>& model, pinocchio::DataTpl<Scalar>& data,
                     const VectorX<Scalar>& q, const VectorX<Scalar>& v,
                     const VectorX<Scalar>& a, pinocchio::FrameIndex frame,
                     Vector3<Scalar>& position, Matrix3<Scalar>& rotation, Matrix6X<Scalar>& J,
                     Vector6<Scalar>& velocity, Vector6<Scalar>& acceleration);

/// Centre of mass in the world at q (dim nq), dim 3.
template <typename Scalar>
Vector3<Scalar> centerOfMass(const pinocchio::ModelTpl<Scalar>& model,
                             pinocchio::DataTpl<Scalar>& data, const VectorX<Scalar>& q);

}  // namespace hzd
