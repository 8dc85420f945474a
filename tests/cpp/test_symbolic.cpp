#define BOOST_TEST_MODULE symbolic
#include <boost/test/unit_test.hpp>

#include <fstream>
#include <random>

#include <pinocchio/multibody/data.hpp>

#include "hzd/dynamics.hpp"
#include "hzd/symbolic.hpp"

namespace {

std::vector<double> toStd(const Eigen::VectorXd& x) { return {x.data(), x.data() + x.size()}; }

Eigen::VectorXd eval(const casadi::Function& f, const std::vector<Eigen::VectorXd>& in,
                     int out = 0) {
  std::vector<casadi::DM> args;
  for (const auto& x : in) args.emplace_back(toStd(x));
  const casadi::DM r = f(args).at(out);
  const std::vector<double> v = r.get_elements();  // column-major
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

/// A random state inside the joint limits, base anywhere near the origin.
struct RandomState {
  std::mt19937 gen{42};
  Eigen::VectorXd q, v, a;
  void draw(const hzd::RobotModel& r) {
    std::uniform_real_distribution<double> u(-1.0, 1.0), s(0.0, 1.0);
    q.resize(r.nq());
    v.resize(r.nv());
    a.resize(r.nv());
    for (int i = 0; i < 6; ++i) q[i] = (i < 3 ? 1.0 : 0.6) * u(gen);
    const auto lo = r.positionLower(), hi = r.positionUpper();
    for (int j = 0; j < r.nu(); ++j) q[6 + j] = lo[j] + s(gen) * (hi[j] - lo[j]);
    for (int i = 0; i < r.nv(); ++i) v[i] = 2.0 * u(gen), a[i] = 5.0 * u(gen);
  }
};

void checkRobot(const hzd::RobotModel& r, const std::vector<std::string>& frames) {
  const auto rnea = hzd::symbolicInverseDynamics(r);
  const auto com = hzd::symbolicCenterOfMass(r);
  pinocchio::Data data(r.model);
  RandomState st;
  for (int trial = 0; trial < 20; ++trial) {
    st.draw(r);
    const Eigen::VectorXd tau = hzd::inverseDynamics(r.model, data, st.q, st.v, st.a);
    const Eigen::VectorXd tau_sx = eval(rnea, {st.q, st.v, st.a});
    BOOST_TEST((tau - tau_sx).lpNorm<Eigen::Infinity>() <= 1e-9 * (1.0 + tau.norm()));
    const Eigen::Vector3d c = hzd::centerOfMass(r.model, data, st.q);
    BOOST_TEST((c - eval(com, {st.q})).norm() <= 1e-12);
    for (const auto& f : frames) {
      Eigen::Vector3d p;
      Eigen::Matrix3d R;
      hzd::framePlacement(r.model, data, st.q, r.frameId(f), p, R);
      const auto pose = hzd::symbolicFramePlacement(r, f);
      BOOST_TEST((p - eval(pose, {st.q}, 0)).norm() <= 1e-12);
      const Eigen::VectorXd Rv = Eigen::Map<const Eigen::VectorXd>(R.data(), 9);
      BOOST_TEST((Rv - eval(pose, {st.q}, 1)).norm() <= 1e-12);
    }
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(rnea_includes_armature) {
  Eigen::VectorXd arm(1);
  arm << 0.3;
  const auto r0 = hzd::RobotModel::fromUrdf(std::string(GAITOPT_TEST_DATA) + "/two_link.urdf");
  const auto r1 =
      hzd::RobotModel::fromUrdf(std::string(GAITOPT_TEST_DATA) + "/two_link.urdf", {}, arm);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7), v = q, a = q;
  a[6] = 2.0;  // joint acceleration only
  pinocchio::Data d0(r0.model), d1(r1.model);
  const Eigen::VectorXd dt = hzd::inverseDynamics(r1.model, d1, q, v, a) -
                             hzd::inverseDynamics(r0.model, d0, q, v, a);
  BOOST_TEST(dt[6] == 0.6, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(dt.head(6).norm() <= 1e-12);
}

BOOST_AUTO_TEST_CASE(symbolic_matches_numeric_two_link) {
  checkRobot(hzd::RobotModel::fromUrdf(std::string(GAITOPT_TEST_DATA) + "/two_link.urdf"),
             {"tip"});
}

BOOST_AUTO_TEST_CASE(symbolic_matches_numeric_humanoid) {
  BOOST_TEST_REQUIRE(std::ifstream(GAITOPT_TEST_ROBOT).good());
  Eigen::VectorXd arm = Eigen::VectorXd::Constant(23, 0.05);
  checkRobot(hzd::RobotModel::fromUrdf(GAITOPT_TEST_ROBOT, {}, arm),
             {"left_sole", "right_sole", "head"});
}
