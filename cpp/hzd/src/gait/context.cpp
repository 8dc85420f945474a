#include "hzd/gait/context.hpp"

#include "hzd/symbolic.hpp"

namespace hzd::gait {

Context::Context(RobotModel r, GaitOptions o, MirrorMap m)
    : robot(std::move(r)), opt(std::move(o)), mirror(std::move(m)) {
  opt.validate();
  robot.frameId(opt.left_sole);
  robot.frameId(opt.right_sole);
  if (mirror.perm.empty()) mirror = MirrorMap::fromJointNames(robot.joint_names);
  if (static_cast<int>(mirror.perm.size()) != robot.nu())
    throw ModelError("mirror map: " + std::to_string(mirror.perm.size()) + " joints, the robot has " +
                     std::to_string(robot.nu()));
  rnea = symbolicInverseDynamics(robot);
  kin_left = symbolicFrameKinematics(robot, opt.left_sole);
  kin_right = symbolicFrameKinematics(robot, opt.right_sole);
}

}  // namespace hzd::gait
