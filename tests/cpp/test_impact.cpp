#define BOOST_TEST_MODULE impact
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <fstream>
#include <random>

#include <Eigen/Dense>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/multibody/data.hpp>

#include "hzd/dynamics.hpp"
#include "hzd/impact.hpp"
#include "hzd/robot_model.hpp"
#include "test_utils.hpp"

using hzd::RobotModel;

namespace {

using namespace test_utils;





/// A pre-impact state: `sole` flat on the ground, moving down at 0.3 m/s plus noise.
struct PreImpact {
  Eigen::VectorXd q, v;
  Eigen::Vector3d p;  // sole position
  Eigen::Matrix3d R;  // sole rotation
};

PreImpact preImpact(const RobotModel& r, std::mt19937& gen, const std::string& sole, int trial) {
  PreImpact s;
  s.q = randomQ(r, gen);
  placeSoleFlat(r, s.q, sole, 0.05 * trial, 0.1, 0.1 * (trial % 3 - 1));
  s.v = randomV(r.nv(), gen);
  s.v[2] -= 0.3;  // base moving down: the sole hits the ground with some speed
  pinocchio::Data data(r.model);
  hzd::framePlacement(r.model, data, s.q, r.frameId(sole), s.p, s.R);
  return s;
}

/// Centroidal momentum (linear; angular about the CoM), world axes, and the CoM.
std::pair<Eigen::Matrix<double, 6, 1>, Eigen::Vector3d> momentum(const RobotModel& r,
                                                                 const Eigen::VectorXd& q,
                                                                 const Eigen::VectorXd& v) {
  pinocchio::Data data(r.model);
  const auto& hg = pinocchio::computeCentroidalMomentum(r.model, data, q, v);
  return {hg.toVector(), data.com[0]};
}

double kinetic(const Eigen::MatrixXd& M, const Eigen::VectorXd& v) { return 0.5 * v.dot(M * v); }

}  // namespace

BOOST_AUTO_TEST_CASE(mass_matrix_matches_rnea_and_is_spd) {
  const auto& r = humanoid();
  pinocchio::Data data(r.model);
  std::mt19937 gen(11);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(r.nv());
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = randomQ(r, gen), v = randomV(r.nv(), gen, 2.0);
    const Eigen::MatrixXd M = hzd::massMatrix(r, q);
    BOOST_TEST_REQUIRE(M.rows() == r.nv());
    BOOST_TEST_REQUIRE(M.cols() == r.nv());
    const Eigen::VectorXd Mv = hzd::inverseDynamics(r.model, data, q, zero, v) -
                               hzd::inverseDynamics(r.model, data, q, zero, zero);
    BOOST_TEST((M * v - Mv).norm() <= 1e-10 * (1 + Mv.norm()));
    BOOST_TEST((M - M.transpose()).norm() == 0.0);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(M);
    BOOST_TEST(es.eigenvalues().minCoeff() > 0.0);
    // The mass block of the base translation is the total mass times identity.
    BOOST_TEST((M.topLeftCorner(3, 3) - r.totalMass() * Eigen::Matrix3d::Identity()).norm() <=
               1e-10);
  }
  // Armature sits on the joint diagonal: compare with the same robot without it.
  const auto r0 = RobotModel::fromUrdf(GAITOPT_TEST_ROBOT);
  const Eigen::VectorXd q = randomQ(r, gen);
  const Eigen::MatrixXd dM = hzd::massMatrix(r, q) - hzd::massMatrix(r0, q);
  Eigen::MatrixXd expect = Eigen::MatrixXd::Zero(r.nv(), r.nv());
  expect.bottomRightCorner(r.nu(), r.nu()).diagonal().setConstant(0.05);
  BOOST_TEST((dM - expect).norm() <= 1e-12);
}

BOOST_AUTO_TEST_CASE(frame_jacobian_matches_velocity_of_placement) {
  // J v is the LOCAL velocity: R^T d/dt p for the linear part.
  const auto& r = humanoid();
  pinocchio::Data data(r.model);
  std::mt19937 gen(12);
  const auto id = r.frameId("right_sole");
  const Eigen::VectorXd q = randomQ(r, gen), v = randomV(r.nv(), gen);
  const double h = 1e-6;
  Eigen::Vector3d pp, pm, p;
  Eigen::Matrix3d Rp, Rm, R;
  hzd::framePlacement(r.model, data, q, id, p, R);
  hzd::framePlacement(r.model, data, Eigen::VectorXd(q + h * v), id, pp, Rp);
  hzd::framePlacement(r.model, data, Eigen::VectorXd(q - h * v), id, pm, Rm);
  const Eigen::Matrix<double, 6, 1> Jv = hzd::frameJacobian(r, q, "right_sole") * v;
  BOOST_TEST((Jv.head(3) - R.transpose() * (pp - pm) / (2 * h)).norm() <= 1e-7);
}

BOOST_AUTO_TEST_CASE(flat_impact) {
  const auto& r = humanoid();
  std::mt19937 gen(13);
  for (const std::string sole : {"left_sole", "right_sole"}) {
    for (int trial = 0; trial < 8; ++trial) {
      const PreImpact s = preImpact(r, gen, sole, trial);
      const hzd::ImpactResult res = hzd::impactMap(r, s.q, s.v, sole, 6);
      BOOST_TEST_REQUIRE(res.v_plus.size() == r.nv());
      BOOST_TEST_REQUIRE(res.impulse.size() == 6);
      const Eigen::MatrixXd J = hzd::frameJacobian(r, s.q, sole);
      const Eigen::MatrixXd M = hzd::massMatrix(r, s.q);
      // The new contact is at rest after the impact.
      BOOST_TEST((J * res.v_plus).norm() <= 1e-9);
      // Impulse balance.
      const Eigen::VectorXd lhs = M * (res.v_plus - s.v), rhs = J.transpose() * res.impulse;
      BOOST_TEST((lhs - rhs).norm() <= 1e-9 * (1 + rhs.norm()));
      // Linear momentum changes by the impulse force (world axes); angular momentum about
      // the contact point by the impulse moment (world axes).
      const auto [h_minus, c] = momentum(r, s.q, s.v);
      const auto [h_plus, c2] = momentum(r, s.q, res.v_plus);
      const Eigen::Vector3d F = s.R * res.impulse.head<3>(), Mo = s.R * res.impulse.tail<3>();
      const Eigen::Vector3d dP = h_plus.head<3>() - h_minus.head<3>();
      BOOST_TEST((dP - F).norm() <= 1e-9 * (1 + F.norm()));
      const Eigen::Vector3d dLc = h_plus.tail<3>() - h_minus.tail<3>();
      const Eigen::Vector3d dLp = dLc + (c - s.p).cross(dP);
      BOOST_TEST((dLp - Mo).norm() <= 1e-9 * (1 + Mo.norm()));
      // Plastic impact dissipates energy.
      BOOST_TEST(kinetic(M, res.v_plus) <= kinetic(M, s.v) + 1e-12);
    }
  }
}

BOOST_AUTO_TEST_CASE(point_impact_conserves_angular_momentum_about_contact) {
  const auto& r = humanoid();
  std::mt19937 gen(14);
  for (const std::string sole : {"left_sole", "right_sole"}) {
    for (int trial = 0; trial < 8; ++trial) {
      const PreImpact s = preImpact(r, gen, sole, trial);
      const hzd::ImpactResult res = hzd::impactMap(r, s.q, s.v, sole, 3);
      BOOST_TEST_REQUIRE(res.impulse.size() == 3);
      const Eigen::MatrixXd J = hzd::frameJacobian(r, s.q, sole).topRows(3);
      const Eigen::MatrixXd M = hzd::massMatrix(r, s.q);
      BOOST_TEST((J * res.v_plus).norm() <= 1e-9);
      BOOST_TEST((M * (res.v_plus - s.v) - J.transpose() * res.impulse).norm() <=
                 1e-9 * (1 + res.impulse.norm()));
      const auto [h_minus, c] = momentum(r, s.q, s.v);
      const auto [h_plus, c2] = momentum(r, s.q, res.v_plus);
      const Eigen::Vector3d F = s.R * res.impulse;
      const Eigen::Vector3d dP = h_plus.head<3>() - h_minus.head<3>();
      BOOST_TEST((dP - F).norm() <= 1e-9 * (1 + F.norm()));
      const Eigen::Vector3d Lp_minus = h_minus.tail<3>() + (c - s.p).cross(Eigen::Vector3d(h_minus.head<3>()));
      const Eigen::Vector3d Lp_plus = h_plus.tail<3>() + (c - s.p).cross(Eigen::Vector3d(h_plus.head<3>()));
      BOOST_TEST((Lp_plus - Lp_minus).norm() <= 1e-9 * (1 + Lp_minus.norm()));
      BOOST_TEST(kinetic(M, res.v_plus) <= kinetic(M, s.v) + 1e-12);
      // A point foot may still rotate: the flat-foot post-impact velocity differs.
      const hzd::ImpactResult flat = hzd::impactMap(r, s.q, s.v, sole, 6);
      BOOST_TEST(kinetic(M, flat.v_plus) <= kinetic(M, res.v_plus) + 1e-12);
    }
  }
}

BOOST_AUTO_TEST_CASE(impact_at_rest_is_identity_and_bad_dim_refused) {
  const auto& r = humanoid();
  std::mt19937 gen(15);
  PreImpact s = preImpact(r, gen, "left_sole", 0);
  // A velocity already compatible with the contact is unchanged, with zero impulse.
  const Eigen::MatrixXd J = hzd::frameJacobian(r, s.q, "left_sole");
  Eigen::VectorXd v = s.v - J.transpose() * (J * J.transpose()).ldlt().solve(J * s.v);
  const hzd::ImpactResult res = hzd::impactMap(r, s.q, v, "left_sole", 6);
  BOOST_TEST((res.v_plus - v).norm() <= 1e-10);
  BOOST_TEST(res.impulse.norm() <= 1e-9);
  BOOST_CHECK_THROW(hzd::impactMap(r, s.q, s.v, "left_sole", 4), hzd::ModelError);
  BOOST_CHECK_THROW(hzd::impactMap(r, s.q, s.v, "no_such_frame", 6), hzd::ModelError);
}
