// gaitopt HZD core (internal): what every part of the gait problem reads: the robot, the
// options, the mirror map and the robot's symbolic functions.
#pragma once

#include <casadi/casadi.hpp>

#include "hzd/gait_options.hpp"
#include "hzd/mirror.hpp"
#include "hzd/robot_model.hpp"

namespace hzd::gait {

constexpr double kGravity = 9.81;

/// Immutable after construction (validates the options and the sole frames).
struct Context {
  RobotModel robot;
  GaitOptions opt;
  MirrorMap mirror;
  /// (q, v, a) -> tau (dim nv): inverse dynamics (RNEA) on casadi::SX.
  casadi::Function rnea;
  /// (q, v, a) -> sole kinematics (hzd/symbolic.hpp, symbolicFrameKinematics).
  casadi::Function kin_left, kin_right;

  /// `mirror` empty (no joints): MirrorMap::fromJointNames of the robot's joints.
  Context(RobotModel r, GaitOptions o, MirrorMap mirror = {});
  double mg() const { return robot.totalMass() * kGravity; }
  /// Square of the output gain: the scale of the output-dynamics rows.
  double eps2() const { return opt.output_gain * opt.output_gain; }
};

}  // namespace hzd::gait
