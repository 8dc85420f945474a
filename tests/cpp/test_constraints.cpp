#define BOOST_TEST_MODULE constraints
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <casadi/casadi.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/spatial/explog.hpp>

#include "hzd/dynamics.hpp"
#include "hzd/gait_problem.hpp"
#include "hzd/impact.hpp"
#include "hzd/robot_model.hpp"
#include "test_utils.hpp"
#include "hzd/symbolic.hpp"

using casadi::DM;
using hzd::RobotModel;

namespace {

using namespace test_utils;

/// One problem, shared by the test cases (each variant builds once). Owned by a global
/// fixture, not a function-local static: a GaitProblem that outlives main() aborts at exit
/// ("pure virtual method called") when its Ipopt solver is destroyed after CasADi's own
/// statics.
std::unique_ptr<hzd::GaitProblem> g_problem;

struct ProblemFixture {
  ProblemFixture() {
    // Default options but the node count: the constraint functions do not depend on it,
    // and constraintFunctions() builds the variant's NLP (the Ipopt instance is only made
    // at the first solve).
    // GAITOPT_TEST_NODES=16 checks the defaults.
    hzd::GaitOptions o;
    o.nodes = 4;
    // Auto phase: state-based (HZD) variants for |vx| >= 0.2, time-based below, so that
    // both kinds of domain functions are checked.
    o.phase = hzd::PhaseType::Auto;
    if (const char* n = std::getenv("GAITOPT_TEST_NODES")) o.nodes = std::atoi(n);
    g_problem = std::make_unique<hzd::GaitProblem>(humanoid(), o);
  }
  ~ProblemFixture() { g_problem.reset(); }
};

hzd::GaitProblem& problem() { return *g_problem; }

std::vector<double> toStd(const Eigen::VectorXd& x) { return {x.data(), x.data() + x.size()}; }

Eigen::VectorXd toEigen(const DM& d) {
  const std::vector<double> v = d.get_elements();  // column-major
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

Eigen::MatrixXd toEigenMatrix(const DM& d) {
  const DM dd = DM::densify(d);
  Eigen::MatrixXd m(dd.size1(), dd.size2());
  for (casadi_int i = 0; i < dd.size1(); ++i)
    for (casadi_int j = 0; j < dd.size2(); ++j) m(i, j) = static_cast<double>(dd(i, j));
  return m;
}

std::vector<Eigen::VectorXd> call(const casadi::Function& f, const std::vector<Eigen::VectorXd>& in) {
  std::vector<DM> args;
  for (const auto& x : in) args.emplace_back(toStd(x));
  std::vector<Eigen::VectorXd> out;
  for (const auto& r : f(args)) out.push_back(toEigen(r));
  return out;
}

Eigen::VectorXd uniform(std::mt19937& gen, int n, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) x[i] = u(gen);
  return x;
}

/// Random configuration, joints in the inner 80% of their range.
Eigen::VectorXd randomInnerQ(const RobotModel& r, std::mt19937& gen) {
  Eigen::VectorXd q(r.nq());
  q.head(3) = uniform(gen, 3, -0.5, 0.5);
  q[2] += 0.8;
  q.segment(3, 3) = uniform(gen, 3, -0.3, 0.3);
  const auto lo = r.positionLower(), hi = r.positionUpper();
  const Eigen::VectorXd s = uniform(gen, r.nu(), 0.1, 0.9);
  q.tail(r.nu()) = lo.array() + s.array() * (hi - lo).array();
  return q;
}


struct Pose {
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
};
Pose pose(const RobotModel& r, const Eigen::VectorXd& q, const std::string& frame) {
  pinocchio::Data data(r.model);
  Pose out;
  hzd::framePlacement(r.model, data, q, r.frameId(frame), out.p, out.R);
  return out;
}

/// Compare every block of f.jacobian() at x with central finite differences:
/// max |J - J_fd| <= rtol * max(1, max |J|) per (output, input) block.
void checkJacobian(const casadi::Function& f, const std::vector<Eigen::VectorXd>& x,
                   const std::string& label, double rtol = 1e-5, double h = 1e-6) {
  const int n_in = static_cast<int>(f.n_in()), n_out = static_cast<int>(f.n_out());
  BOOST_TEST_REQUIRE(static_cast<int>(x.size()) == n_in);
  std::vector<DM> args;
  for (int i = 0; i < n_in; ++i) {
    BOOST_TEST_REQUIRE(x[i].size() == f.numel_in(i), label << ": size of input " << f.name_in(i));
    args.emplace_back(toStd(x[i]));
  }
  const std::vector<DM> f0 = f(args);
  const casadi::Function jf = f.jacobian();
  std::vector<DM> jargs = args;
  jargs.insert(jargs.end(), f0.begin(), f0.end());
  const std::vector<DM> jac = jf(jargs);
  BOOST_TEST_REQUIRE(static_cast<int>(jac.size()) == n_in * n_out);
  for (int i = 0; i < n_in; ++i) {
    const int ni = static_cast<int>(f.numel_in(i));
    std::vector<Eigen::MatrixXd> fd(n_out);
    for (int o = 0; o < n_out; ++o) fd[o].resize(f.numel_out(o), ni);
    for (int k = 0; k < ni; ++k) {
      std::vector<DM> ap = args, am = args;
      ap[i](k) = x[i][k] + h;
      am[i](k) = x[i][k] - h;
      const std::vector<DM> fp = f(ap), fm = f(am);
      for (int o = 0; o < n_out; ++o) fd[o].col(k) = (toEigen(fp[o]) - toEigen(fm[o])) / (2 * h);
    }
    for (int o = 0; o < n_out; ++o) {
      const std::string jname = "jac_" + f.name_out(o) + "_" + f.name_in(i);
      const Eigen::MatrixXd J = toEigenMatrix(jf.name_out(o * n_in + i) == jname
                                                  ? jac[o * n_in + i]
                                                  : jac.at(jf.index_out(jname)));
      BOOST_TEST_REQUIRE(J.rows() == fd[o].rows());
      BOOST_TEST_REQUIRE(J.cols() == fd[o].cols());
      const double scale = std::max(1.0, J.cwiseAbs().maxCoeff());
      const double err = (J - fd[o]).cwiseAbs().maxCoeff();
      BOOST_TEST(err <= rtol * scale, label << " " << f.name() << ": d " << f.name_out(o)
                                            << " / d " << f.name_in(i) << " error " << err
                                            << " (scale " << scale << ")");
    }
  }
}

/// Random inputs of the constraint functions, by role.
struct Point {
  Eigen::VectorXd q, v, a, u, lam, alpha, pth, tau, T, vm, vp, Lam;
};

Point randomPoint(const RobotModel& r, std::mt19937& gen, int n_alpha) {
  Point p;
  p.q = randomInnerQ(r, gen);
  p.v = uniform(gen, r.nv(), -1.0, 1.0);
  p.a = uniform(gen, r.nv(), -5.0, 5.0);
  p.u = uniform(gen, r.nu(), -40.0, 40.0);
  p.lam = uniform(gen, 6, -30.0, 30.0);
  p.lam[2] += 600.0;
  // Bezier coefficients inside the joint ranges (outputs in joint order, stance ankle
  // pitch possibly left out: any in-range values will do).
  p.alpha = uniform(gen, n_alpha, -0.5, 0.5);
  p.pth = Eigen::Vector2d(-0.15, 0.13);
  p.tau = Eigen::VectorXd::Constant(1, 0.37);
  p.T = Eigen::VectorXd::Constant(1, 0.55);
  p.vm = uniform(gen, r.nv(), -1.0, 1.0);
  p.vp = uniform(gen, r.nv(), -1.0, 1.0);
  p.Lam = uniform(gen, 6, -10.0, 10.0);
  p.Lam[2] += 40.0;
  return p;
}

std::vector<Eigen::VectorXd> inputsFor(const std::string& name, const Point& p) {
  if (name == "node") return {p.q, p.v, p.a, p.u, p.lam, p.alpha, p.pth, p.tau, p.T};
  if (name == "first") return {p.q, p.v, p.alpha, p.pth, p.tau, p.T};
  if (name == "phase" || name == "anchor") return {p.q};
  if (name == "guard") return {p.q, p.v};
  if (name == "impact") return {p.q, p.vm, p.vp, p.Lam};
  BOOST_FAIL("unknown constraint function " + name);
  return {};
}

const std::vector<std::string> kFunctions{"node", "first", "phase", "guard", "impact", "anchor"};

int alphaSize(const std::map<std::string, casadi::Function>& fs) {
  return static_cast<int>(fs.at("node").numel_in(5));
}

void checkAllJacobians(const hzd::GaitCommand& c, int domain, unsigned seed) {
  auto fs = problem().constraintFunctions(c, domain);
  for (const auto& n : kFunctions) BOOST_TEST_REQUIRE(fs.count(n) == 1u, "missing " << n);
  std::mt19937 gen(seed);
  const Point p = randomPoint(humanoid(), gen, alphaSize(fs));
  const std::string label = problem().variantFor(c).str() + " domain " + std::to_string(domain);
  for (const auto& n : kFunctions) checkJacobian(fs.at(n), inputsFor(n, p), label);
}

/// Hand-computed values of every constraint function of one domain at random points.
void checkValues(const hzd::GaitCommand& c, int domain, unsigned seed) {
  const auto& r = humanoid();
  auto fs = problem().constraintFunctions(c, domain);
  const bool state_phase = problem().variantFor(c).statePhase();
  const std::string stance = domain == 0 ? "right_sole" : "left_sole";
  const std::string swing = domain == 0 ? "left_sole" : "right_sole";
  const double side = domain == 0 ? 1.0 : -1.0;
  const int n_alpha = alphaSize(fs), M = problem().options().degree;
  const int n_out = n_alpha / (M + 1);
  BOOST_TEST_REQUIRE(n_out * (M + 1) == n_alpha);
  BOOST_TEST(n_out == (state_phase ? r.nu() - 1 : r.nu()));
  std::mt19937 gen(seed);
  pinocchio::Data data(r.model);
  const Eigen::MatrixXd B = r.actuationMatrix();
  for (int trial = 0; trial < 3; ++trial) {
    Point p = randomPoint(r, gen, n_alpha);
    const Pose ps = pose(r, p.q, stance), pw = pose(r, p.q, swing);
    const Eigen::MatrixXd Js = hzd::frameJacobian(r, p.q, stance);
    const Eigen::MatrixXd Jw = hzd::frameJacobian(r, p.q, swing);

    // node: dyn = rnea - B u - J_st^T lam; swing_z; separation.
    const auto node = call(fs.at("node"), inputsFor("node", p));
    const Eigen::VectorXd dyn = hzd::inverseDynamics(r.model, data, p.q, p.v, p.a) - B * p.u -
                                Js.transpose() * p.lam;
    BOOST_TEST((node[0] - dyn).norm() <= 1e-9 * (1 + dyn.norm()));
    BOOST_TEST(node[3].size() == 1);
    BOOST_TEST(std::abs(node[3][0] - pw.p.z()) <= 1e-12);
    BOOST_TEST(std::abs(node[4][0] - side * (pw.p - ps.p).dot(ps.R.col(1))) <= 1e-12);

    // phase: theta = pelvis (base) x; the stance sole is fixed in a domain, so this is the
    // hip progression relative to it up to a constant.
    BOOST_TEST(std::abs(call(fs.at("phase"), {p.q})[0][0] - p.q[0]) <= 1e-12);

    // anchor: (x, y, R10) of the stance sole.
    const Eigen::VectorXd an = call(fs.at("anchor"), {p.q})[0];
    BOOST_TEST_REQUIRE(an.size() == 3);
    BOOST_TEST((an - Eigen::Vector3d(ps.p.x(), ps.p.y(), ps.R(1, 0))).norm() <= 1e-12);

    // guard: ([z, R20, R21], world z velocity) of the swing sole.
    const auto gd = call(fs.at("guard"), {p.q, p.v});
    BOOST_TEST((gd[0] - Eigen::Vector3d(pw.p.z(), pw.R(2, 0), pw.R(2, 1))).norm() <= 1e-12);
    const Eigen::Vector3d vw = pw.R * (Jw * p.v).head<3>();
    BOOST_TEST(std::abs(gd[1][0] - vw.z()) <= 1e-12);

    // first: constant Bezier coefficients equal to the output joints' positions give y = 0
    // and dy = the output joints' velocities (the curve is flat).
    Eigen::VectorXd alpha(n_alpha), v_out(n_out);
    {
      const int skip = state_phase ? r.jointIndex((domain == 0 ? "right" : "left") +
                                                  std::string("_ankle_pitch"))
                                   : -1;
      int i = 0;
      for (int j = 0; j < r.nu(); ++j) {
        if (j == skip) continue;
        alpha.segment(i * (M + 1), M + 1).setConstant(p.q[6 + j]);
        v_out[i] = p.v[6 + j];
        ++i;
      }
    }
    p.alpha = alpha;
    const Eigen::VectorXd first = call(fs.at("first"), inputsFor("first", p))[0];
    BOOST_TEST_REQUIRE(first.size() == 2 * n_out);
    // (tau may lie outside [0, 1] at a random q: the Bernstein sum then cancels.)
    BOOST_TEST(first.head(n_out).norm() <= 1e-9);
    BOOST_TEST((first.tail(n_out) - v_out).norm() <= 1e-9);

    // impact: at the numeric impact map of the swing sole, both equations hold; the third
    // output is the old stance sole's world z velocity after the impact.
    Eigen::VectorXd q = p.q;
    placeSoleFlat(r, q, swing, 0.2, 0.1 * side, 0.05);
    const hzd::ImpactResult im = hzd::impactMap(r, q, p.vm, swing, 6);
    const auto io = call(fs.at("impact"), {q, p.vm, im.v_plus, im.impulse});
    BOOST_TEST(io[0].norm() <= 1e-8 * (1 + im.impulse.norm()));
    BOOST_TEST(io[1].norm() <= 1e-10);
    const Pose ps2 = pose(r, q, stance);
    const Eigen::Vector3d vs = ps2.R * (hzd::frameJacobian(r, q, stance) * im.v_plus).head<3>();
    BOOST_TEST(std::abs(io[2][0] - vs.z()) <= 1e-10);
  }
}

}  // namespace

BOOST_TEST_GLOBAL_FIXTURE(ProblemFixture);

BOOST_AUTO_TEST_CASE(sole_jacobian_matches_pose_finite_differences) {
  const auto& r = humanoid();
  std::mt19937 gen(21);
  const double h = 1e-6;
  for (const std::string sole : {"left_sole", "right_sole"}) {
    const casadi::Function kin = hzd::symbolicFrameKinematics(r, sole);
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd q = randomInnerQ(r, gen), v = uniform(gen, r.nv(), -1, 1);
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(r.nv());
      const auto k = call(kin, {q, v, zero});
      const Eigen::MatrixXd J = Eigen::Map<const Eigen::MatrixXd>(k[2].data(), 6, r.nv());
      BOOST_TEST((J - hzd::frameJacobian(r, q, sole)).norm() <= 1e-12);
      const Pose P0 = pose(r, q, sole);
      BOOST_TEST((k[0] - P0.p).norm() <= 1e-12);
      Eigen::MatrixXd Jfd(6, r.nv());
      for (int i = 0; i < r.nv(); ++i) {
        const Eigen::VectorXd e = Eigen::VectorXd::Unit(r.nv(), i);
        const Pose Pp = pose(r, q + h * e, sole), Pm = pose(r, q - h * e, sole);
        Jfd.col(i).head(3) = P0.R.transpose() * (Pp.p - Pm.p) / (2 * h);
        Jfd.col(i).tail(3) = (pinocchio::log3(Eigen::Matrix3d(P0.R.transpose() * Pp.R)) -
                              pinocchio::log3(Eigen::Matrix3d(P0.R.transpose() * Pm.R))) /
                             (2 * h);
      }
      BOOST_TEST((J.topRows(3) - Jfd.topRows(3)).cwiseAbs().maxCoeff() <= 1e-7);
      BOOST_TEST((J.bottomRows(3) - Jfd.bottomRows(3)).cwiseAbs().maxCoeff() <= 1e-7);
      // vel = J v
      BOOST_TEST((k[3] - J * v).norm() <= 1e-12);
    }
  }
}

BOOST_AUTO_TEST_CASE(sole_acceleration_is_time_derivative_of_velocity) {
  // acc(q, v, a) = d/dt [J(q(t)) qdot(t)] along q(t) = q + v t + a t^2 / 2.
  const auto& r = humanoid();
  std::mt19937 gen(22);
  const double h = 1e-5;
  for (const std::string sole : {"left_sole", "right_sole"}) {
    const casadi::Function kin = hzd::symbolicFrameKinematics(r, sole);
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd q = randomInnerQ(r, gen), v = uniform(gen, r.nv(), -1, 1),
                            a = uniform(gen, r.nv(), -5, 5);
      const Eigen::VectorXd acc = call(kin, {q, v, a})[4];
      auto vel = [&](double t) {
        const Eigen::VectorXd qt = q + v * t + a * (t * t / 2), vt = v + a * t;
        return call(kin, {qt, vt, Eigen::VectorXd::Zero(r.nv())})[3];
      };
      const Eigen::VectorXd acc_fd = (vel(h) - vel(-h)) / (2 * h);
      BOOST_TEST((acc - acc_fd).cwiseAbs().maxCoeff() <= 1e-6 * (1 + acc.norm()));
    }
  }
}

BOOST_AUTO_TEST_CASE(constraint_functions_are_named_and_sized) {
  const auto& r = humanoid();
  const hzd::GaitCommand c2{0.3, 0.1}, c1{0.1, 0.0};
  BOOST_TEST(problem().variantFor(c2).str() == "2d-state+");
  BOOST_TEST(problem().variantFor(c1).str() == "1d-time");
  BOOST_TEST(problem().variantFor({0.5, 0.0}).str() == "1d-state+");
  BOOST_TEST(problem().variantFor({-0.3, 0.0}).str() == "1d-state-");
  auto fs = problem().constraintFunctions(c2, 1);
  const casadi::Function& node = fs.at("node");
  BOOST_TEST(node.n_in() == 9);
  BOOST_TEST(node.n_out() == 5);
  BOOST_TEST(node.name_out(0) == "dyn");
  BOOST_TEST(node.numel_out(0) == r.nv());
  BOOST_TEST(node.numel_out(1) == 6);
  BOOST_TEST(fs.at("impact").numel_out(0) == r.nv());
  BOOST_TEST(fs.at("impact").numel_out(1) == 6);
  BOOST_TEST(fs.at("guard").numel_out(0) == 3);
  BOOST_CHECK_THROW(problem().constraintFunctions(c1, 1), hzd::ModelError);
  BOOST_CHECK_THROW(problem().constraintFunctions(c2, 2), hzd::ModelError);
  BOOST_CHECK_THROW(problem().constraintFunctions(c2, -1), hzd::ModelError);
}

BOOST_AUTO_TEST_CASE(jacobians_two_domain_right_stance) { checkAllJacobians({0.3, 0.1}, 0, 31); }
BOOST_AUTO_TEST_CASE(jacobians_two_domain_left_stance) { checkAllJacobians({0.3, 0.1}, 1, 32); }
// The one-domain state-phase variant ({0.5, 0}, "1d-state+") builds its domain functions
// with the very same call as domain 0 of "2d-state+" (buildDomainFunctions(d, "state+"),
// right stance), so it adds no coverage here, only a ~3-5 s variant build:
// GAITOPT_TEST_FULL=1 checks it too.
boost::test_tools::assertion_result fullRun(boost::unit_test::test_unit_id) {
  boost::test_tools::assertion_result r(std::getenv("GAITOPT_TEST_FULL") != nullptr);
  r.message() << "set GAITOPT_TEST_FULL=1 to run";
  return r;
}
BOOST_AUTO_TEST_CASE(jacobians_one_domain_state_phase,
                     *boost::unit_test::precondition(fullRun)) {
  checkAllJacobians({0.5, 0.0}, 0, 33);
  checkValues({0.5, 0.0}, 0, 43);
}
BOOST_AUTO_TEST_CASE(jacobians_one_domain_time_phase) { checkAllJacobians({0.1, 0.0}, 0, 34); }

BOOST_AUTO_TEST_CASE(values_two_domain) {
  checkValues({0.3, 0.1}, 0, 41);
  checkValues({0.3, 0.1}, 1, 42);
}
BOOST_AUTO_TEST_CASE(values_one_domain) {
  checkValues({0.1, 0.0}, 0, 44);  // time phase: all joints are outputs
}

BOOST_AUTO_TEST_CASE(static_standing_balance) {
  // Standing still on the stance sole, flat, heading +x: a least-squares (u, lam) makes
  // the dynamics defect vanish, and lam is the weight on the sole: f = (0, 0, m g),
  // moment about the sole origin m = (c - p) x f = (m g (c_y - p_y), -m g (c_x - p_x), 0).
  const auto& r = humanoid();
  pinocchio::Data data(r.model);
  const double mg = r.totalMass() * 9.81;
  for (int domain : {0, 1}) {
    const std::string stance = domain == 0 ? "right_sole" : "left_sole";
    auto fs = problem().constraintFunctions({0.3, 0.1}, domain);
    Eigen::VectorXd q = r.neutral();
    q[6 + r.jointIndex("left_knee_pitch")] = 0.3;  // some asymmetry
    q[6 + r.jointIndex("left_hip_pitch")] = -0.2;
    placeSoleFlat(r, q, stance, 0.1, domain == 0 ? -0.08 : 0.08, 0.0);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(r.nv());
    const Eigen::VectorXd g = hzd::inverseDynamics(r.model, data, q, zero, zero);
    const Eigen::MatrixXd J = hzd::frameJacobian(r, q, stance);
    Eigen::MatrixXd A(r.nv(), r.nu() + 6);
    A << r.actuationMatrix(), J.transpose();
    const Eigen::VectorXd x = A.colPivHouseholderQr().solve(g);
    const Eigen::VectorXd u = x.head(r.nu()), lam = x.tail(6);
    std::mt19937 gen(50 + domain);
    Point p = randomPoint(r, gen, alphaSize(fs));
    p.q = q;
    p.v = zero;
    p.a = zero;
    p.u = u;
    p.lam = lam;
    const auto node = call(fs.at("node"), inputsFor("node", p));
    BOOST_TEST(node[0].norm() <= 1e-8 * mg);
    BOOST_TEST((node[0] - (g - r.actuationMatrix() * u - J.transpose() * lam)).norm() <= 1e-9 * mg);
    BOOST_TEST(node[1].norm() <= 1e-12);  // contact_acc at rest
    const Pose ps = pose(r, q, stance);
    const Eigen::Vector3d c = hzd::centerOfMass(r.model, data, q);
    BOOST_TEST(std::abs(lam[0]) <= 1e-8 * mg);
    BOOST_TEST(std::abs(lam[1]) <= 1e-8 * mg);
    BOOST_TEST(lam[2] == mg, boost::test_tools::tolerance(1e-9));
    BOOST_TEST(std::abs(lam[3] - mg * (c.y() - ps.p.y())) <= 1e-8 * mg);
    BOOST_TEST(std::abs(lam[4] + mg * (c.x() - ps.p.x())) <= 1e-8 * mg);
    BOOST_TEST(std::abs(lam[5]) <= 1e-8 * mg);
  }
}

BOOST_AUTO_TEST_CASE(mesh_fractions_graded) {
  hzd::GaitOptions o;
  o.nodes = 5;
  o.mesh_grading = 0.0;  // uniform
  const auto u = o.meshFractions();
  for (int k = 0; k < 5; ++k) BOOST_TEST(u[k] == k / 4.0, boost::test_tools::tolerance(1e-15));
  o.mesh_grading = 1.0;  // Chebyshev-Lobatto: (1 - cos(pi k / 4)) / 2
  const auto c = o.meshFractions();
  const double expected[5] = {0.0, 0.5 - std::sqrt(0.5) / 2, 0.5, 0.5 + std::sqrt(0.5) / 2, 1.0};
  for (int k = 0; k < 5; ++k) BOOST_TEST(c[k] == expected[k], boost::test_tools::tolerance(1e-12));
  o.nodes = 16;
  o.mesh_grading = 0.5;  // the default: end intervals shorter than mid-step ones, symmetric
  const auto g = o.meshFractions();
  BOOST_TEST(g.front() == 0.0);
  BOOST_TEST(g.back() == 1.0);
  for (int k = 0; k + 1 < 16; ++k) {
    BOOST_TEST(g[k + 1] > g[k]);
    BOOST_TEST(g[k + 1] - g[k] == g[15 - k] - g[14 - k], boost::test_tools::tolerance(1e-12));
  }
  BOOST_TEST(g[1] - g[0] < 0.6 * (g[8] - g[7]));
  o.mesh_grading = 1.5;
  BOOST_CHECK_THROW(o.validate(), hzd::ModelError);
}
