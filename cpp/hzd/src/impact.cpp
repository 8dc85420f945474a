#include "hzd/impact.hpp"

#include <Eigen/Dense>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/multibody/data.hpp>

namespace hzd {

Eigen::MatrixXd massMatrix(const RobotModel& robot, const Eigen::VectorXd& q) {
  pinocchio::Data data(robot.model);
  pinocchio::crba(robot.model, data, q, pinocchio::Convention::WORLD);
  Eigen::MatrixXd M = data.M;
  M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
  return M;
}

Eigen::MatrixXd frameJacobian(const RobotModel& robot, const Eigen::VectorXd& q,
                              const std::string& frame) {
  pinocchio::Data data(robot.model);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, robot.nv());
  pinocchio::computeFrameJacobian(robot.model, data, q, robot.frameId(frame), pinocchio::LOCAL, J);
  return J;
}

ImpactResult impactMap(const RobotModel& robot, const Eigen::VectorXd& q,
                       const Eigen::VectorXd& v_minus, const std::string& contact_frame,
                       int contact_dim) {
  if (contact_dim != 3 && contact_dim != 6)
    throw ModelError("impactMap: contact_dim must be 3 (point) or 6 (flat)");
  const int nv = robot.nv();
  const Eigen::MatrixXd M = massMatrix(robot, q);
  const Eigen::MatrixXd J = frameJacobian(robot, q, contact_frame).topRows(contact_dim);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nv + contact_dim, nv + contact_dim);
  K.topLeftCorner(nv, nv) = M;
  K.topRightCorner(nv, contact_dim) = -J.transpose();
  K.bottomLeftCorner(contact_dim, nv) = J;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nv + contact_dim);
  rhs.head(nv) = M * v_minus;
  const Eigen::VectorXd sol = K.partialPivLu().solve(rhs);
  return {sol.head(nv), sol.tail(contact_dim)};
}

}  // namespace hzd
