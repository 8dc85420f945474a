// Helpers shared by the C++ unit tests: the bundled humanoid, random states, placing a
// sole flat on the ground.
#pragma once

#include <boost/test/unit_test.hpp>

#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include <Eigen/Geometry>
#include <pinocchio/multibody/data.hpp>

#include "hzd/dynamics.hpp"
#include "hzd/robot_model.hpp"

namespace test_utils {

/// The bundled humanoid (GAITOPT_TEST_ROBOT), armature 0.05 on every joint.
inline const hzd::RobotModel& humanoid() {
  static const hzd::RobotModel r = [] {
    BOOST_TEST_REQUIRE(std::ifstream(GAITOPT_TEST_ROBOT).good());
    return hzd::RobotModel::fromUrdf(GAITOPT_TEST_ROBOT, {}, Eigen::VectorXd::Constant(23, 0.05));
  }();
  return r;
}

/// Random configuration inside the joint limits, base near the origin, dim nq.
inline Eigen::VectorXd randomQ(const hzd::RobotModel& r, std::mt19937& gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), s(0.0, 1.0);
  Eigen::VectorXd q(r.nq());
  for (int i = 0; i < 6; ++i) q[i] = (i < 3 ? 0.5 : 0.4) * u(gen);
  const auto lo = r.positionLower(), hi = r.positionUpper();
  for (int j = 0; j < r.nu(); ++j) q[6 + j] = lo[j] + s(gen) * (hi[j] - lo[j]);
  return q;
}

/// Uniform random vector in [-scale, scale]^n.
inline Eigen::VectorXd randomV(int n, std::mt19937& gen, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(gen);
  return v;
}

/// Set the base of q so that `sole` is flat on the ground at (x, y, 0) with heading yaw.
inline void placeSoleFlat(const hzd::RobotModel& r, Eigen::VectorXd& q, const std::string& sole,
                          double x, double y, double yaw) {
  pinocchio::Data data(r.model);
  Eigen::VectorXd q0 = q;
  q0.head(6).setZero();
  Eigen::Vector3d p_rel;
  Eigen::Matrix3d R_rel;
  hzd::framePlacement(r.model, data, q0, r.frameId(sole), p_rel, R_rel);  // base at identity
  const Eigen::Matrix3d Rs = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d Rb = Rs * R_rel.transpose();
  q[3] = std::atan2(Rb(1, 0), Rb(0, 0));
  q[4] = std::asin(-Rb(2, 0));
  q[5] = std::atan2(Rb(2, 1), Rb(2, 2));
  q.head(3) = Eigen::Vector3d(x, y, 0.0) - Rb * p_rel;
}

}  // namespace test_utils
