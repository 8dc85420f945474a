#include "hzd/gait/context.hpp"

#include "hzd/symbolic.hpp"

namespace hzd::gait {

Context::Context(RobotModel r, GaitOptions o) : robot(std::move(r)), opt(std::move(o)) {
  opt.validate();
  robot.frameId(opt.left_sole);
  robot.frameId(opt.right_sole);
  mirror = MirrorMap::fromJointNames(robot.joint_names);
  rnea = symbolicInverseDynamics(robot);
  kin_left = symbolicFrameKinematics(robot, opt.left_sole);
  kin_right = symbolicFrameKinematics(robot, opt.right_sole);
}

}  // namespace hzd::gait
