// gaitopt HZD core: rigid plastic impact map (numeric).
#pragma once

#include <string>

#include <Eigen/Core>

#include "hzd/robot_model.hpp"

namespace hzd {

/// Post-impact state of a rigid, perfectly plastic impact of frame `contact_frame`.
struct ImpactResult {
  Eigen::VectorXd v_plus;   ///< post-impact velocity, dim nv
  Eigen::VectorXd impulse;  ///< contact impulse in the frame's LOCAL axes, dim contact_dim
};

/// Solve the impact equations
///   M(q) (v+ - v-) = J(q)^T Lambda,   J(q) v+ = 0
/// with J the LOCAL frame Jacobian of `contact_frame` restricted to its first
/// `contact_dim` rows: 6 = flat foot (force and moment), 3 = point foot (force only).
/// q: configuration, dim nq; v_minus: pre-impact velocity, dim nv. The other foot is
/// assumed to lift off (no impulse on it). M includes the rotor armature.
ImpactResult impactMap(const RobotModel& robot, const Eigen::VectorXd& q,
                       const Eigen::VectorXd& v_minus, const std::string& contact_frame,
                       int contact_dim = 6);

/// Joint-space mass matrix M(q) (nv x nv), armature included.
Eigen::MatrixXd massMatrix(const RobotModel& robot, const Eigen::VectorXd& q);

/// LOCAL 6 x nv Jacobian of a frame at q.
Eigen::MatrixXd frameJacobian(const RobotModel& robot, const Eigen::VectorXd& q,
                              const std::string& frame);

}  // namespace hzd
