// gaitopt HZD core: CasADi functions of the robot's dynamics and kinematics, built once
// from Pinocchio evaluated on casadi::SX. CasADi differentiates them exactly (sparse
// Jacobians and Hessians) and can generate C code for them.
#pragma once

#include <string>

#include <casadi/casadi.hpp>

#include "hzd/robot_model.hpp"

namespace hzd {

/// Inverse dynamics with armature: Function "rnea" (q[nq], v[nv], a[nv]) -> (tau[nv]).
casadi::Function symbolicInverseDynamics(const RobotModel& robot);

/// Frame placement: Function "pose_<frame>" (q[nq]) -> (p[3], R[3x3]).
casadi::Function symbolicFramePlacement(const RobotModel& robot, const std::string& frame);

/// Frame kinematics: Function "kin_<frame>" (q[nq], v[nv], a[nv]) ->
///   (p[3], R[3x3], J[6 x nv], vel[6], acc[6]), LOCAL axes (see frameKinematics).
casadi::Function symbolicFrameKinematics(const RobotModel& robot, const std::string& frame);

/// Centre of mass: Function "com" (q[nq]) -> (c[3]).
casadi::Function symbolicCenterOfMass(const RobotModel& robot);

}  // namespace hzd
