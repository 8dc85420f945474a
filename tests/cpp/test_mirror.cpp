#define BOOST_TEST_MODULE mirror
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <fstream>
#include <random>

#include <Eigen/Dense>
#include <pinocchio/multibody/data.hpp>

#include "hzd/dynamics.hpp"
#include "hzd/impact.hpp"
#include "hzd/mirror.hpp"
#include "hzd/robot_model.hpp"
#include "test_utils.hpp"

using hzd::MirrorMap;
using hzd::RobotModel;

namespace {

using namespace test_utils;





Eigen::Matrix3d P() { return Eigen::Vector3d(1, -1, 1).asDiagonal(); }

}  // namespace

BOOST_AUTO_TEST_CASE(maps_left_to_right_with_signs) {
  const auto& r = humanoid();
  const MirrorMap m = MirrorMap::fromJointNames(r.joint_names);
  BOOST_TEST_REQUIRE(static_cast<int>(m.perm.size()) == r.nu());
  BOOST_TEST_REQUIRE(static_cast<int>(m.sign.size()) == r.nu());
  for (int i = 0; i < r.nu(); ++i) {
    const std::string& n = r.joint_names[i];
    const std::string& p = r.joint_names[m.perm[i]];
    std::string expect = n;
    if (n.rfind("left_", 0) == 0) expect = "right_" + n.substr(5);
    if (n.rfind("right_", 0) == 0) expect = "left_" + n.substr(6);
    BOOST_TEST(p == expect);
    const bool flip = n.find("roll") != std::string::npos || n.find("yaw") != std::string::npos;
    BOOST_TEST(m.sign[i] == (flip ? -1.0 : 1.0));
  }
  // Hand-checked entries.
  const int lhy = r.jointIndex("left_hip_yaw"), rhy = r.jointIndex("right_hip_yaw");
  const int lkp = r.jointIndex("left_knee_pitch"), rkp = r.jointIndex("right_knee_pitch");
  const int tr = r.jointIndex("torso_roll"), tp = r.jointIndex("torso_pitch");
  BOOST_TEST(m.perm[lhy] == rhy);
  BOOST_TEST(m.perm[rkp] == lkp);
  BOOST_TEST(m.sign[lhy] == -1.0);
  BOOST_TEST(m.sign[lkp] == 1.0);
  BOOST_TEST(m.perm[tr] == tr);
  BOOST_TEST(m.sign[tr] == -1.0);
  BOOST_TEST(m.perm[tp] == tp);
  BOOST_TEST(m.sign[tp] == 1.0);

  Eigen::VectorXd u = Eigen::VectorXd::Zero(r.nu());
  u[lhy] = 0.3;
  u[lkp] = 0.7;
  u[tr] = 0.2;
  u[tp] = 0.1;
  const Eigen::VectorXd mu = m.joints(u);
  BOOST_TEST(mu[rhy] == -0.3);
  BOOST_TEST(mu[rkp] == 0.7);
  BOOST_TEST(mu[tr] == -0.2);
  BOOST_TEST(mu[tp] == 0.1);
  BOOST_TEST(mu[lhy] == 0.0);
  BOOST_TEST(mu[lkp] == 0.0);
}

BOOST_AUTO_TEST_CASE(base_coordinates) {
  const auto& r = humanoid();
  const MirrorMap m = MirrorMap::fromJointNames(r.joint_names);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(r.nq());
  x.head(6) << 1, 2, 3, 4, 5, 6;  // x, y, z, yaw, pitch, roll
  const Eigen::VectorXd y = m.state(x);
  Eigen::VectorXd expect(6);
  expect << 1, -2, 3, -4, 5, -6;
  BOOST_TEST((y.head(6) - expect).norm() == 0.0);
  BOOST_TEST(y.tail(r.nu()).norm() == 0.0);
  Eigen::Matrix<double, 6, 1> w;
  w << 1, 2, 3, 4, 5, 6;
  Eigen::Matrix<double, 6, 1> we;
  we << 1, -2, 3, -4, 5, -6;
  BOOST_TEST((MirrorMap::wrench(w) - we).norm() == 0.0);
}

BOOST_AUTO_TEST_CASE(involution_and_matrix) {
  const auto& r = humanoid();
  const MirrorMap m = MirrorMap::fromJointNames(r.joint_names);
  std::mt19937 gen(7);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd x = randomV(r.nq(), gen, 2.0);
    BOOST_TEST((m.state(m.state(x)) - x).norm() == 0.0);
    const Eigen::VectorXd u = randomV(r.nu(), gen, 2.0);
    BOOST_TEST((m.joints(m.joints(u)) - u).norm() == 0.0);
    const Eigen::Matrix<double, 6, 1> w = randomV(6, gen, 2.0);
    BOOST_TEST((MirrorMap::wrench(MirrorMap::wrench(w)) - w).norm() == 0.0);
    const Eigen::MatrixXd S = m.stateMatrix();
    BOOST_TEST((S * x - m.state(x)).norm() == 0.0);
  }
  const Eigen::MatrixXd S = m.stateMatrix();
  BOOST_TEST_REQUIRE(S.rows() == r.nq());
  BOOST_TEST_REQUIRE(S.cols() == r.nq());
  BOOST_TEST((S * S - Eigen::MatrixXd::Identity(r.nq(), r.nq())).norm() == 0.0);
  BOOST_TEST((S - S.transpose()).norm() == 0.0);  // a signed permutation that is an involution
}

BOOST_AUTO_TEST_CASE(missing_partner_is_model_error) {
  BOOST_CHECK_THROW(MirrorMap::fromJointNames({"left_knee_pitch", "torso_pitch"}),
                    hzd::ModelError);
  BOOST_CHECK_THROW(MirrorMap::fromJointNames({"right_hip_roll"}), hzd::ModelError);
  try {
    MirrorMap::fromJointNames({"torso_yaw", "left_knee_pitch"});
    BOOST_FAIL("expected ModelError");
  } catch (const hzd::ModelError& e) {
    const std::string msg = e.what();
    BOOST_TEST(msg.find("left_knee_pitch") != std::string::npos);
    BOOST_TEST(msg.find("right_knee_pitch") != std::string::npos);
  }
  // Joints on the symmetry plane are their own partners.
  const MirrorMap m = MirrorMap::fromJointNames({"torso_yaw", "torso_pitch"});
  BOOST_TEST(m.perm[0] == 0);
  BOOST_TEST(m.perm[1] == 1);
}

BOOST_AUTO_TEST_CASE(mirrored_kinematics) {
  const auto& r = humanoid();
  const MirrorMap m = MirrorMap::fromJointNames(r.joint_names);
  pinocchio::Data data(r.model);
  std::mt19937 gen(8);
  const auto lf = r.frameId("left_sole"), rf = r.frameId("right_sole");
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = randomQ(r, gen);
    const Eigen::VectorXd qm = m.state(q);
    Eigen::Vector3d pl_m, pr, pr_m, pl;
    Eigen::Matrix3d Rl_m, Rr, Rr_m, Rl;
    hzd::framePlacement(r.model, data, qm, lf, pl_m, Rl_m);
    hzd::framePlacement(r.model, data, q, rf, pr, Rr);
    hzd::framePlacement(r.model, data, qm, rf, pr_m, Rr_m);
    hzd::framePlacement(r.model, data, q, lf, pl, Rl);
    BOOST_TEST((pl_m - P() * pr).norm() <= 1e-12);
    BOOST_TEST((pr_m - P() * pl).norm() <= 1e-12);
    BOOST_TEST((Rl_m - P() * Rr * P()).norm() <= 1e-12);
    BOOST_TEST((Rr_m - P() * Rl * P()).norm() <= 1e-12);
    const Eigen::Vector3d c = hzd::centerOfMass(r.model, data, q);
    const Eigen::Vector3d cm = hzd::centerOfMass(r.model, data, qm);
    BOOST_TEST((cm - P() * c).norm() <= 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(mirrored_dynamics_and_jacobians) {
  // Velocities: J_right(Sq) S = W J_left(q), W = diag(1,-1,1,-1,1,-1) the twist mirror, and
  // forces: J_right(Sq)^T W(w) = S J_left(q)^T w. Dynamics: rnea(Sq, Sv, Sa) = S rnea(q, v, a).
  const auto& r = humanoid();
  const MirrorMap m = MirrorMap::fromJointNames(r.joint_names);
  const Eigen::MatrixXd S = m.stateMatrix();
  Eigen::Matrix<double, 6, 1> wd;
  wd << 1, -1, 1, -1, 1, -1;
  const Eigen::MatrixXd W = wd.asDiagonal();
  pinocchio::Data data(r.model);
  std::mt19937 gen(9);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = randomQ(r, gen), v = randomV(r.nv(), gen), a = randomV(r.nv(), gen, 5.0);
    const Eigen::VectorXd qm = m.state(q);
    const Eigen::MatrixXd Jl = hzd::frameJacobian(r, q, "left_sole");
    const Eigen::MatrixXd Jr_m = hzd::frameJacobian(r, qm, "right_sole");
    BOOST_TEST((Jr_m * S - W * Jl).norm() <= 1e-11);
    const Eigen::Matrix<double, 6, 1> w = randomV(6, gen, 100.0);
    BOOST_TEST((Jr_m.transpose() * MirrorMap::wrench(w) - S * (Jl.transpose() * w)).norm() <=
               1e-9);
    const Eigen::VectorXd tau = hzd::inverseDynamics(r.model, data, q, v, a);
    const Eigen::VectorXd tau_m = hzd::inverseDynamics(r.model, data, qm, m.state(v), m.state(a));
    BOOST_TEST((tau_m - S * tau).norm() <= 1e-9 * (1 + tau.norm()));
  }
}

BOOST_AUTO_TEST_CASE(mirrored_left_stance_is_right_stance) {
  const auto& r = humanoid();
  const MirrorMap m = MirrorMap::fromJointNames(r.joint_names);
  pinocchio::Data data(r.model);
  std::mt19937 gen(10);
  const auto lf = r.frameId("left_sole"), rf = r.frameId("right_sole");
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q = randomQ(r, gen);
    placeSoleFlat(r, q, "left_sole", 0.1 * trial, 0.09, 0.05 * (trial - 5));
    // Precondition: the left sole is flat on the ground.
    Eigen::Vector3d p;
    Eigen::Matrix3d R;
    hzd::framePlacement(r.model, data, q, lf, p, R);
    BOOST_TEST_REQUIRE(std::abs(p.z()) <= 1e-12);
    BOOST_TEST_REQUIRE(std::abs(R(2, 0)) + std::abs(R(2, 1)) <= 1e-12);
    // A velocity that keeps the left sole still: project onto the null space of J.
    const Eigen::MatrixXd J = hzd::frameJacobian(r, q, "left_sole");
    Eigen::VectorXd v = randomV(r.nv(), gen);
    v -= J.transpose() * (J * J.transpose()).ldlt().solve(J * v);
    BOOST_TEST_REQUIRE((J * v).norm() <= 1e-12);

    const Eigen::VectorXd qm = m.state(q), vm = m.state(v);
    Eigen::Vector3d pm;
    Eigen::Matrix3d Rm;
    hzd::framePlacement(r.model, data, qm, rf, pm, Rm);
    BOOST_TEST(std::abs(pm.z()) <= 1e-12);
    BOOST_TEST(std::abs(pm.x() - p.x()) <= 1e-12);
    BOOST_TEST(std::abs(pm.y() + p.y()) <= 1e-12);
    BOOST_TEST(std::abs(Rm(2, 0)) + std::abs(Rm(2, 1)) <= 1e-12);
    // Heading flips: the sole's yaw is the negative of the left sole's.
    BOOST_TEST(std::abs(std::atan2(Rm(1, 0), Rm(0, 0)) + std::atan2(R(1, 0), R(0, 0))) <= 1e-12);
    BOOST_TEST((hzd::frameJacobian(r, qm, "right_sole") * vm).norm() <= 1e-11);
  }
}

BOOST_AUTO_TEST_CASE(map_from_permutation_is_checked) {
  const auto& r = humanoid();
  const MirrorMap m = MirrorMap::fromJointNames(r.joint_names);
  const MirrorMap p = MirrorMap::fromPermutation(m.perm, m.sign);
  BOOST_TEST(p.perm == m.perm);
  BOOST_TEST(p.sign == m.sign);
  BOOST_CHECK_THROW(MirrorMap::fromPermutation({1, 0}, {1.0}), hzd::ModelError);        // sizes
  BOOST_CHECK_THROW(MirrorMap::fromPermutation({1, 2, 0}, {1, 1, 1}), hzd::ModelError);  // not an involution
  BOOST_CHECK_THROW(MirrorMap::fromPermutation({1, 0}, {1.0, -1.0}), hzd::ModelError);   // partners' signs differ
  BOOST_CHECK_THROW(MirrorMap::fromPermutation({0, 1}, {1.0, 0.5}), hzd::ModelError);    // not +-1
  BOOST_CHECK_THROW(MirrorMap::fromPermutation({0, 2}, {1.0, 1.0}), hzd::ModelError);    // out of range
}
