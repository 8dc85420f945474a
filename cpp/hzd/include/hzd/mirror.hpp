// gaitopt HZD core: the left/right mirror map about the sagittal (x-z) plane.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "hzd/robot_model.hpp"

namespace hzd {

/// Mirror about the world x-z plane, relabelling left and right.
///
/// Joints: `left_X` <-> `right_X`; roll and yaw angles change sign, pitch angles do not.
/// Base (x, y, z, yaw, pitch, roll): y, yaw and roll change sign. Velocities and
/// accelerations map the same way (the map is linear). Contact wrenches in a sole's
/// LOCAL frame (fx, fy, fz, mx, my, mz) map to (fx, -fy, fz, -mx, my, -mz).
/// The map is an involution: apply(apply(x)) == x.
struct MirrorMap {
  std::vector<int> perm;      ///< dim nu: mirrored joint i takes joint perm[i]
  std::vector<double> sign;   ///< dim nu: times sign[i]

  /// Derive the map from joint names: a name containing "roll" or "yaw" flips sign;
  /// "left"/"right" in a name are swapped to find its partner. Throws ModelError if a
  /// partner is missing.
  static MirrorMap fromJointNames(const std::vector<std::string>& names);
  /// The map given as (perm, sign) (the robot's own, e.g. gaitopt.robot's RobotSpec
  /// mirror_perm / mirror_sign): same sizes, perm a permutation of 0..n-1, sign +-1, an
  /// involution (perm[perm[i]] == i, sign[perm[i]] == sign[i]); else ModelError.
  static MirrorMap fromPermutation(std::vector<int> perm, std::vector<double> sign);

  /// Configuration / velocity / acceleration, dim nq == nv == 6 + nu.
  Eigen::VectorXd state(const Eigen::VectorXd& x) const;
  /// Joint-space vector (torques, joint positions), dim nu.
  Eigen::VectorXd joints(const Eigen::VectorXd& u) const;
  /// Contact wrench in a sole frame, dim 6.
  static Eigen::Matrix<double, 6, 1> wrench(const Eigen::Matrix<double, 6, 1>& w);
  /// Matrix form of state(): S (n x n) with state(x) == S x.
  Eigen::MatrixXd stateMatrix() const;
};

}  // namespace hzd
