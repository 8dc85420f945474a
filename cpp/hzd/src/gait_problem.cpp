#include "hzd/gait_problem.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <random>
#include <tuple>
#include <sstream>

#include <dlfcn.h>

#include <Eigen/Dense>
#include <casadi/casadi.hpp>
#include <pinocchio/multibody/data.hpp>

#include "hzd/bezier.hpp"
#include "hzd/dynamics.hpp"
#include "hzd/impact.hpp"
#include "hzd/nlp_builder.hpp"
#include "hzd/node_kernels.hpp"
#include "hzd/split_derivatives.hpp"
#include "hzd/stall_guard.hpp"
#include "hzd/symbolic.hpp"

namespace hzd {

using casadi::DM;
using casadi::Function;
using casadi::MX;
using casadi::Slice;
using casadi::SX;

// ---------------------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------------------

std::string toString(Collocation c) {
  return c == Collocation::Trapezoidal ? "trapezoidal" : "hermite-simpson";
}
std::string toString(PhaseType p) {
  return p == PhaseType::Auto ? "auto" : p == PhaseType::State ? "state" : "time";
}
Collocation collocationFromString(const std::string& s) {
  if (s == "trapezoidal") return Collocation::Trapezoidal;
  if (s == "hermite-simpson") return Collocation::HermiteSimpson;
  throw ModelError("invalid option: collocation must be 'trapezoidal' or 'hermite-simpson', got '" + s + "'");
}
PhaseType phaseFromString(const std::string& s) {
  if (s == "auto") return PhaseType::Auto;
  if (s == "state") return PhaseType::State;
  if (s == "time") return PhaseType::Time;
  throw ModelError("invalid option: phase must be 'auto', 'state' or 'time', got '" + s + "'");
}

void GaitOptions::validate() const {
  auto check = [](bool ok, const std::string& what) {
    if (!ok) throw ModelError("invalid option: " + what);
  };
  auto num = [](double x) {
    std::ostringstream os;
    os << x;
    return os.str();
  };
  check(nodes >= 4 && nodes <= 200, "nodes must be in [4, 200], got " + std::to_string(nodes));
  check(degree >= 5 && degree <= 7, "degree must be in [5, 7], got " + std::to_string(degree));
  check(mu > 0.0 && mu <= 2.0, "mu must be in (0, 2], got " + num(mu));
  check(min_normal_force >= 0.0, "min_normal_force must be >= 0, got " + num(min_normal_force));
  check(yaw_friction >= 0.0, "yaw_friction must be >= 0, got " + num(yaw_friction));
  check(clearance >= 0.0 && clearance <= 0.3, "clearance must be in [0, 0.3] m, got " + num(clearance));
  check(foot_separation >= 0.0 && foot_separation <= 0.6,
        "foot_separation must be in [0, 0.6] m, got " + num(foot_separation));
  check(min_step_time > 0.05 && min_step_time < max_step_time && max_step_time <= 3.0,
        "step time bounds must satisfy 0.05 < min < max <= 3 s, got [" + num(min_step_time) +
            ", " + num(max_step_time) + "]");
  check(output_gain > 0.0, "output_gain must be > 0, got " + num(output_gain));
  check(bezier_bound_margin >= 0.0 && bezier_bound_margin <= 1.0,
        "bezier_bound_margin must be in [0, 1], got " + num(bezier_bound_margin));
  check(reg_acceleration >= 0.0, "reg_acceleration must be >= 0");
  check(step_width_weight >= 0.0, "step_width_weight must be >= 0, got " + num(step_width_weight));
  check(step_width >= 0.0 && step_width <= 0.6, "step_width must be in [0, 0.6] m, got " + num(step_width));
  check(mesh_grading >= 0.0 && mesh_grading <= 1.0,
        "mesh_grading must be in [0, 1], got " + num(mesh_grading));
  check(max_iter >= 1, "max_iter must be >= 1");
  check(warm_mu_strategy == "monotone" || warm_mu_strategy == "adaptive",
        "warm_mu_strategy must be 'monotone' or 'adaptive', got '" + warm_mu_strategy + "'");
  check(warm_mu_init > 0.0 && warm_mu_init < 1.0, "warm_mu_init must be in (0, 1)");
  check(warm_mu_init_slower >= 0.0 && warm_mu_init_slower < 1.0,
        "warm_mu_init_slower must be in [0, 1) (0: warm_mu_init)");
  check(warm_retry_mu_init >= 0.0 && warm_retry_mu_init < 1.0,
        "warm_retry_mu_init must be in [0, 1) (0: no stall guard)");
  check(warm_stall_change >= 0.0, "warm_stall_change must be >= 0");
  check(warm_watchdog_trigger >= 0 && warm_watchdog_trigger <= 1000,
        "warm_watchdog_trigger must be in [0, 1000] (0: Ipopt's default)");
  check(warm_watchdog_trials >= 0 && warm_watchdog_trials <= 1000,
        "warm_watchdog_trials must be in [0, 1000] (0: Ipopt's default)");
  check(derivatives == "auto" || derivatives == "compiled" || derivatives == "vm" ||
            derivatives == "vm-split",
        "derivatives must be 'auto', 'compiled', 'vm' or 'vm-split', got '" + derivatives + "'");
  check(tol > 0.0 && tol < 1.0, "tol must be in (0, 1)");
  check(print_level >= 0 && print_level <= 12, "print_level must be in [0, 12]");
  check(linear_solver_threads >= 0 && linear_solver_threads <= 256,
        "linear_solver_threads must be in [0, 256], got " + std::to_string(linear_solver_threads));
  check(sole_half_length > 0.0 && sole_half_width > 0.0, "sole half extents must be > 0");
  check(state_phase_min_speed >= 0.0, "state_phase_min_speed must be >= 0");
}

std::vector<double> GaitOptions::meshFractions() const {
  std::vector<double> s(nodes);
  for (int k = 0; k < nodes; ++k) {
    const double u = k / (nodes - 1.0);
    s[k] = (1.0 - mesh_grading) * u + mesh_grading * 0.5 * (1.0 - std::cos(M_PI * u));
  }
  s.front() = 0.0;
  s.back() = 1.0;
  return s;
}

// ---------------------------------------------------------------------------------------
// Implementation
// ---------------------------------------------------------------------------------------

namespace {

constexpr double kGravity = 9.81;

SX column(const SX& m, int c) { return m(Slice(), c); }

/// Set the thread count of the OpenBLAS that the casadi wheel's MUMPS links (loaded with
/// the Ipopt plugin). Returns false if no such library is loaded in the process.
bool setBlasThreads(int n) {
  bool found = false;
  for (const char* lib : {"libcasadi-tp-openblas.so.0", "libcasadi-tp-openblas.so", "libopenblas.so.0"}) {
    void* h = dlopen(lib, RTLD_NOW | RTLD_NOLOAD);
    if (!h) continue;
    using SetThreads = void (*)(int);
    if (auto f = reinterpret_cast<SetThreads>(dlsym(h, "openblas_set_num_threads"))) {
      f(n);
      found = true;
    }
    dlclose(h);
  }
  return found;
}

/// Row vector (1 x n) of doubles.
DM row(const std::vector<double>& v) { return DM(v).T(); }

Eigen::VectorXd toEigen(const DM& d) {
  const std::vector<double> v = d.get_elements();
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

/// Resample rows of `m` (K x n, at times t, ascending) at the N points t0 + (t1 - t0) f_k.
Eigen::MatrixXd resample(const Eigen::VectorXd& t, const Eigen::MatrixXd& m,
                         const std::vector<double>& f) {
  const int K = static_cast<int>(t.size()), N = static_cast<int>(f.size());
  Eigen::MatrixXd out(N, m.cols());
  const double t0 = t[0], t1 = t[K - 1];
  for (int k = 0; k < N; ++k) {
    const double s = t0 + (t1 - t0) * f[k];
    int j = 0;
    while (j < K - 2 && t[j + 1] < s) ++j;
    const double w = (t[j + 1] > t[j]) ? std::clamp((s - t[j]) / (t[j + 1] - t[j]), 0.0, 1.0) : 0.0;
    out.row(k) = (1.0 - w) * m.row(j) + w * m.row(j + 1);
  }
  return out;
}

}  // namespace

struct DomainSpec {
  int stance_side = 0;  // 0 right, 1 left
  std::string stance, swing, stance_sole, swing_sole;
  std::vector<int> out_idx;
  Function node, first, phase, guard, impact, anchor, stance_hold;
};

/// How a solve starts; each kind has its own Ipopt instance per variant (their options differ).
/// NewCommand: warm start at another command; Slower: at a slower one when
/// GaitOptions::warm_mu_init_slower > 0 (its own initial mu); Retry: a warm start that the
/// stall guard stopped, again from its warm point (GaitOptions::warm_retry_mu_init).
enum class Start { Cold, Resolve, NewCommand, Lifted, Slower, Retry };
constexpr int kStartKinds = 6;
/// Function-name prefix of the Ipopt instance of a start kind.
static const char* startName(Start k) {
  static const char* names[kStartKinds] = {"gait", "gait_warm", "gait_cont", "gait_lifted",
                                           "gait_slower", "gait_retry"};
  return names[static_cast<int>(k)];
}

/// One mapped call of a node function in the NLP: its K columns of stacked inputs (Z: nz x K,
/// the node function's inputs stacked row-wise) and its outputs (as returned by the call).
struct NodeCall {
  Function node;
  MX Z;
  std::vector<MX> outs;
  int K = 0;
};

/// The constant structure of a variant's split derivatives (GaitProblem::Impl::splitPlan).
struct SplitPlan {
  struct Block {
    int node, K, z_off, y_off, ny;  ///< node: index into `nodes`
  };
  std::vector<Function> nodes;  ///< distinct node functions
  std::vector<Block> blocks;    ///< one per NodeCall, in order
  DM A, B;
  Function zfun, rest_jac, rest_hess;
};

struct Variant {
  std::string key;
  bool two_domain = false;
  std::string phase;  // "time", "state+", "state-"
  std::vector<DomainSpec> domains;
  NlpBuilder nlp;
  casadi::MXDict problem;
  /// `problem` expanded to one SX graph (Ipopt's f, g and gradient come from it).
  casadi::SXDict expanded;
  /// The node-function calls of `problem`, and the derivatives assembled from their kernels
  /// (GaitOptions::derivatives; null: the expanded graph's). Declared before `jac_g`,
  /// `hess_l` and `solvers`, which refer to its callbacks (members die in reverse order).
  std::vector<NodeCall> node_calls;
  std::unique_ptr<SplitPlan> plan;  ///< null where kernels do not apply (once plan_done)
  bool plan_done = false;
  std::unique_ptr<SplitDerivatives> split;
  std::string derivatives;  ///< "vm", "vm-split" or "compiled"; set at the first instance
  /// Gradient, constraint Jacobian, Hessian of the Lagrangian: the split ones, or those the
  /// first Ipopt instance generated from `expanded`; shared by the variant's other instances.
  Function grad_f, jac_g, hess_l;
  /// Ipopt instances by Start kind (cold, re-solve at the same command, warm start at a new
  /// command, from a lifted one-step gait, at a slower command, retry after a stall), built
  /// at first use (outside the timed solve).
  std::array<Function, kStartKinds> solvers;
  /// Stall guards of the guarded instances, by Start kind (outlive them).
  std::array<std::unique_ptr<hzd::StallGuard>, kStartKinds> stall_guards;
  Function g_fun, cost_fun;
};

struct GaitProblem::Impl {
  RobotModel robot;
  GaitOptions opt;
  MirrorMap mirror;
  Function rnea, kin_left, kin_right;
  std::map<std::string, std::unique_ptr<Variant>> variants;
  std::unique_ptr<GaitProblem> time_problem;  ///< cold starts of state-phase variants

  Impl(RobotModel r, GaitOptions o) : robot(std::move(r)), opt(std::move(o)) {
    opt.validate();
    robot.frameId(opt.left_sole);
    robot.frameId(opt.right_sole);
    mirror = MirrorMap::fromJointNames(robot.joint_names);
    rnea = symbolicInverseDynamics(robot);
    kin_left = symbolicFrameKinematics(robot, opt.left_sole);
    kin_right = symbolicFrameKinematics(robot, opt.right_sole);
  }

  double mg() const { return robot.totalMass() * kGravity; }

  std::string phaseFor(const GaitCommand& c) const {
    PhaseType p = opt.phase;
    if (p == PhaseType::Auto)
      p = std::abs(c.vx) >= opt.state_phase_min_speed ? PhaseType::State : PhaseType::Time;
    if (p == PhaseType::Time) return "time";
    return c.vx >= 0.0 ? "state+" : "state-";
  }
  std::string keyFor(const GaitCommand& c) const {
    return std::string(c.vy != 0.0 ? "2d-" : "1d-") + phaseFor(c);
  }

  // ---- symbolic pieces of one domain -------------------------------------------------

  /// Outputs y, dy, ddy (dim n_out each) of domain d at (q, v, a).
  std::array<SX, 3> outputs(const DomainSpec& d, const std::string& phase, const SX& q,
                            const SX& v, const SX& a, const SX& alpha, const SX& pth,
                            const SX& tau_t, const SX& T) const {
    const int M = opt.degree;
    SX tau, dtau, ddtau;
    if (phase == "time") {
      tau = tau_t;
      dtau = 1.0 / T;
      ddtau = 0.0;
    } else {
      // Hip progression: the pelvis x. The stance sole is held fixed in a domain, so this
      // is the pelvis position relative to the stance sole up to a constant (absorbed by
      // the phase range pth), with derivatives v_x and a_x instead of the whole leg chain.
      const SX theta = q(0);
      const SX dtheta = v(0);
      const SX ddtheta = a(0);
      const SX range = pth(1) - pth(0);
      tau = (theta - pth(0)) / range;
      dtau = dtheta / range;
      ddtau = ddtheta / range;
    }
    const int n_out = static_cast<int>(d.out_idx.size());
    SX y = SX::zeros(n_out), dy = SX::zeros(n_out), ddy = SX::zeros(n_out);
    for (int i = 0; i < n_out; ++i) {
      std::vector<SX> coeffs;
      for (int j = 0; j <= M; ++j) coeffs.push_back(alpha(i * (M + 1) + j));
      const auto b = bezier<SX>(coeffs, M, tau);
      const int qi = kBaseDofs + d.out_idx[i];
      y(i) = q(qi) - b[0];
      dy(i) = v(qi) - b[1] * dtau;
      ddy(i) = a(qi) - b[2] * dtau * dtau - b[1] * ddtau;
    }
    return {y, dy, ddy};
  }

  void buildDomainFunctions(DomainSpec& d, const std::string& phase) const {
    const int nq = robot.nq(), nv = robot.nv(), nu = robot.nu();
    const int n_out = static_cast<int>(d.out_idx.size());
    const int na = n_out * (opt.degree + 1);
    const Function& kin_s = d.stance_side == 0 ? kin_right : kin_left;
    const Function& kin_w = d.stance_side == 0 ? kin_left : kin_right;
    const double side = d.stance_side == 0 ? 1.0 : -1.0;  // swing is left of stance: +1
    SX q = SX::sym("q", nq), v = SX::sym("v", nv), a = SX::sym("a", nv);
    SX u = SX::sym("u", nu), lam = SX::sym("lam", 6), alpha = SX::sym("alpha", na);
    SX pth = SX::sym("pth", 2), tau_t = SX::sym("tau", 1), T = SX::sym("T", 1);
    const SX zero = SX::zeros(nv);

    const auto ks = kin_s(std::vector<SX>{q, v, a});
    const auto kw = kin_w(std::vector<SX>{q, v, a});
    const SX tau_id = rnea(std::vector<SX>{q, v, a})[0];
    const SX dyn = tau_id - SX::vertcat({SX::zeros(kBaseDofs), u}) - SX::mtimes(ks[2].T(), lam);
    const auto y = outputs(d, phase, q, v, a, alpha, pth, tau_t, T);
    const double eps = opt.output_gain;
    const SX ydyn = y[2] + 2.0 * eps * y[1] + eps * eps * y[0];
    const SX zw = kw[0](2);
    const SX sep = side * SX::dot(kw[0] - ks[0], column(ks[1], 1));
    d.node = Function("node", {q, v, a, u, lam, alpha, pth, tau_t, T},
                      {dyn, ks[4], ydyn, zw, sep},
                      {"q", "v", "a", "u", "lam", "alpha", "pth", "tau", "T"},
                      {"dyn", "contact_acc", "output_dyn", "swing_z", "separation"});
    const auto y0 = outputs(d, phase, q, v, zero, alpha, pth, tau_t, T);
    d.first = Function("first", {q, v, alpha, pth, tau_t, T}, {SX::vertcat({y0[0], y0[1]})});
    d.phase = Function("phase", {q}, {q(0)});  // see outputs(): pelvis x
    // Guard: swing sole on the ground, flat, moving down (world z velocity <= 0).
    const auto kwv = kin_w(std::vector<SX>{q, v, zero});
    const SX Rw = kwv[1];
    const SX vz_w = SX::dot(Rw(2, Slice()).T(), kwv[3](Slice(0, 3)));
    d.guard = Function("guard", {q, v}, {SX::vertcat({kwv[0](2), Rw(2, 0), Rw(2, 1)}), vz_w});
    // Impact at the swing sole: M (v+ - v-) = J_w^T Lambda, J_w v+ = 0; old stance lifts off.
    SX vm = SX::sym("vm", nv), vp = SX::sym("vp", nv), Lam = SX::sym("Lam", 6);
    const SX Mdv = rnea(std::vector<SX>{q, zero, vp - vm})[0] - rnea(std::vector<SX>{q, zero, zero})[0];
    const auto kw_p = kin_w(std::vector<SX>{q, vp, zero});
    const auto ks_p = kin_s(std::vector<SX>{q, vp, zero});
    const SX vz_s = SX::dot(ks_p[1](2, Slice()).T(), ks_p[3](Slice(0, 3)));
    d.impact = Function("impact", {q, vm, vp, Lam},
                        {Mdv - SX::mtimes(kw_p[2].T(), Lam), kw_p[3], vz_s});
    // Stance sole held: pose at q equals pose at q0 (position; rotation error vector of
    // R(q0)^T R(q)), and its LOCAL spatial velocity J v is zero.
    SX qref = SX::sym("q0", nq);
    const auto ks_ref = kin_s(std::vector<SX>{qref, zero, zero});
    const auto ks_v = kin_s(std::vector<SX>{q, v, zero});
    const SX Rrel = SX::mtimes(ks_ref[1].T(), ks_v[1]);
    const SX rot_err = 0.5 * SX::vertcat({Rrel(2, 1) - Rrel(1, 2), Rrel(0, 2) - Rrel(2, 0),
                                          Rrel(1, 0) - Rrel(0, 1)});
    d.stance_hold = Function("stance_hold", {q, v, qref},
                             {SX::vertcat({ks_v[0] - ks_ref[0], rot_err}), ks_v[3]});
    const auto ks0 = kin_s(std::vector<SX>{q, zero, zero});
    d.anchor = Function("anchor", {q}, {SX::vertcat({ks0[0](0), ks0[0](1), ks0[1](1, 0)})});
  }

  // ---- the NLP --------------------------------------------------------------------------

  std::unique_ptr<Variant> buildVariant(const std::string& key) const {
    auto var = std::make_unique<Variant>();
    var->key = key;
    var->two_domain = key.rfind("2d-", 0) == 0;
    var->phase = key.substr(3);
    const bool hs = opt.collocation == Collocation::HermiteSimpson;
    const int N = opt.nodes, M = opt.degree;
    const int nq = robot.nq(), nv = robot.nv(), nu = robot.nu();
    const int D = var->two_domain ? 2 : 1;
    const double mg = this->mg();
    NlpBuilder& nlp = var->nlp;
    MX p = MX::sym("command", 2);  // (vx, vy)

    // Bounds shared by all domains.
    Eigen::VectorXd qlb(nq), qub(nq), vlb(nv), vub(nv);
    qlb << -5, -5, 0.3, -1.0, -0.6, -0.6, robot.positionLower();
    qub << 5, 5, 1.5, 1.0, 0.6, 0.6, robot.positionUpper();
    vub << 5, 5, 5, 6, 6, 6, robot.velocityLimit();
    vlb = -vub;
    const Eigen::VectorXd ones_q = Eigen::VectorXd::Ones(nq);
    const Eigen::VectorXd alb = Eigen::VectorXd::Constant(nv, -800), aub = -alb;
    const Eigen::VectorXd ascale = Eigen::VectorXd::Constant(nv, 10.0);
    const Eigen::VectorXd ulim = robot.effortLimit();
    Eigen::VectorXd llb(6), lub(6), lsc(6);
    llb << -3 * mg, -3 * mg, opt.min_normal_force, -600, -600, -600;
    lub << 3 * mg, 3 * mg, 5 * mg, 600, 600, 600;
    lsc << mg, mg, mg, 100, 100, 100;
    Eigen::VectorXd Llb(6), Lub(6), Lsc = Eigen::VectorXd::Constant(6, 10.0);
    Llb << -100, -100, 0, -40, -40, -40;
    Lub << 100, 100, 200, 40, 40, 40;

    MX cost = 0, reg = 0, width = 0;
    std::vector<MX> Q(D), V(D), VP(D), T(D);
    const double cost_scale = nu * std::pow(0.1 * mg, 2);
    for (int di = 0; di < D; ++di) {
      DomainSpec d;
      d.stance_side = di;  // domain 0: right stance
      d.stance = di == 0 ? "right" : "left";
      d.swing = di == 0 ? "left" : "right";
      d.stance_sole = di == 0 ? opt.right_sole : opt.left_sole;
      d.swing_sole = di == 0 ? opt.left_sole : opt.right_sole;
      int skip = -1;
      if (var->phase != "time") skip = robot.jointIndex(d.stance + "_ankle_pitch");
      for (int j = 0; j < nu; ++j)
        if (j != skip) d.out_idx.push_back(j);
      buildDomainFunctions(d, var->phase);
      const int n_out = static_cast<int>(d.out_idx.size());
      const std::string s = std::to_string(di);

      T[di] = nlp.variable("T" + s, 1, 1, Eigen::VectorXd::Constant(1, opt.min_step_time),
                           Eigen::VectorXd::Constant(1, opt.max_step_time), Eigen::VectorXd::Ones(1));
      Q[di] = nlp.variable("q" + s, nq, N, qlb, qub, ones_q);
      V[di] = nlp.variable("v" + s, nv, N, vlb, vub, ones_q);
      MX A = nlp.variable("a" + s, nv, N, alb, aub, ascale);
      MX U = nlp.variable("u" + s, nu, N, -ulim, ulim, ulim);
      MX L = nlp.variable("lam" + s, 6, N, llb, lub, lsc);
      Eigen::VectorXd bl(n_out * (M + 1)), bu(n_out * (M + 1));
      for (int i = 0; i < n_out; ++i) {
        const double lo = robot.positionLower()[d.out_idx[i]], hi = robot.positionUpper()[d.out_idx[i]];
        const double w = opt.bezier_bound_margin * (hi - lo);
        bl.segment(i * (M + 1), M + 1).setConstant(lo - w);
        bu.segment(i * (M + 1), M + 1).setConstant(hi + w);
      }
      MX alpha = nlp.variable("alpha" + s, n_out * (M + 1), 1, bl, bu,
                              Eigen::VectorXd::Ones(n_out * (M + 1)));
      MX pth = MX::zeros(2);
      if (var->phase != "time")
        pth = nlp.variable("phase" + s, 2, 1, Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1),
                           Eigen::Vector2d::Ones());
      VP[di] = nlp.variable("vplus" + s, nv, 1, 1.5 * vlb, 1.5 * vub, ones_q);
      MX Lam = nlp.variable("impulse" + s, 6, 1, Llb, Lub, Lsc);
      // Interval lengths h_k = T (s_{k+1} - s_k) as a 1 x (N-1) row.
      const std::vector<double> tau_nodes = opt.meshFractions();
      std::vector<double> ds(N - 1), tau_mid(N - 1);
      for (int k = 0; k < N - 1; ++k) {
        ds[k] = tau_nodes[k + 1] - tau_nodes[k];
        tau_mid[k] = 0.5 * (tau_nodes[k] + tau_nodes[k + 1]);
      }
      const MX h = T[di] * MX(row(ds));
      auto H = [&](int rows) { return MX::repmat(h, rows, 1); };

      auto nodeConstraints = [&](const std::string& tag, const MX& Qx, const MX& Vx,
                                 const MX& Ax, const MX& Ux, const MX& Lx,
                                 const std::vector<double>& taus, bool last_is_touchdown) {
        const int K = static_cast<int>(taus.size());
        const Function F = d.node.map(K, "serial");
        const std::vector<MX> in{Qx, Vx, Ax, Ux, Lx, MX::repmat(alpha, 1, K),
                                 MX::repmat(pth, 1, K), MX(row(taus)), MX::repmat(T[di], 1, K)};
        const auto out = F(in);
        var->node_calls.push_back(NodeCall{d.node, MX::vertcat(in), out, K});
        nlp.equality("dynamics" + tag, out[0], 100.0);
        nlp.equality("contact_acceleration" + tag, out[1], 10.0);
        nlp.equality("output_dynamics" + tag, out[2], eps2());
        const int Kz = last_is_touchdown ? K - 1 : K;
        nlp.constraint("swing_height" + tag, out[3](Slice(), Slice(0, Kz)), 0.0, casadi::inf);
        nlp.constraint("foot_separation" + tag, out[4], opt.foot_separation, casadi::inf, 0.1);
        // Friction pyramid, centre of pressure in the sole, yaw friction torque: <= 0.
        const MX fx = Lx(0, Slice()), fy = Lx(1, Slice()), fz = Lx(2, Slice());
        const MX mx = Lx(3, Slice()), my = Lx(4, Slice()), mz = Lx(5, Slice());
        nlp.constraint("friction" + tag,
                       MX::vertcat({fx - opt.mu * fz, -fx - opt.mu * fz, fy - opt.mu * fz,
                                    -fy - opt.mu * fz}),
                       -casadi::inf, 0.0, mg);
        nlp.constraint("center_of_pressure" + tag,
                       MX::vertcat({mx - opt.sole_half_width * fz, -mx - opt.sole_half_width * fz,
                                    my - opt.sole_half_length * fz, -my - opt.sole_half_length * fz}),
                       -casadi::inf, 0.0, 0.1 * mg);
        nlp.constraint("yaw_friction" + tag,
                       MX::vertcat({mz - opt.yaw_friction * fz, -mz - opt.yaw_friction * fz}),
                       -casadi::inf, 0.0, 0.1 * mg);
        return out;
      };

      const auto out = nodeConstraints(s, Q[di], V[di], A, U, L, tau_nodes, true);
      // Step width at touchdown (the lateral sole distance of the last node).
      width += MX::sq((out[4](0, N - 1) - opt.step_width) / 0.1);
      // Mid-step clearance of the swing sole.
      nlp.constraint("clearance" + s, out[3](0, (N - 1) / 2), opt.clearance, casadi::inf, 0.1);

      const Slice a0(0, N - 1), a1(1, N);
      const MX Qk = Q[di](Slice(), a0), Qk1 = Q[di](Slice(), a1);
      const MX Vk = V[di](Slice(), a0), Vk1 = V[di](Slice(), a1);
      const MX Ak = A(Slice(), a0), Ak1 = A(Slice(), a1);
      const MX Uk = U(Slice(), a0), Uk1 = U(Slice(), a1);

      // The base (first 6 coordinates) follows from the joints and the stance sole held
      // fixed: pose and velocity at every node (exact, no drift), acceleration through
      // the contact_acceleration rows; the collocation defects act on the joints only.
      const Slice J(kBaseDofs, nq);
      if (N > 1) {
        const Slice rest(1, N);
        const Function Hold = d.stance_hold.map(N - 1, "serial");
        const auto hold = Hold(std::vector<MX>{Q[di](Slice(), rest), V[di](Slice(), rest),
                                            MX::repmat(Q[di](Slice(), 0), 1, N - 1)});
        nlp.equality("stance_pose" + s, hold[0], 0.001);
        nlp.equality("stance_velocity" + s, hold[1], 0.01);
      }
      if (!hs) {
        const int nj = nq - kBaseDofs;
        nlp.equality("defect_q" + s, Qk1(J, Slice()) - Qk(J, Slice()) - H(nj) / 2 * (Vk(J, Slice()) + Vk1(J, Slice())), 0.01);
        nlp.equality("defect_v" + s, Vk1(J, Slice()) - Vk(J, Slice()) - H(nj) / 2 * (Ak(J, Slice()) + Ak1(J, Slice())), 0.1);
        cost += MX::sum2(h * (MX::sum1(Uk * Uk) + MX::sum1(Uk1 * Uk1))) / 2;
        reg += MX::sum2(h * (MX::sum1(Ak * Ak) + MX::sum1(Ak1 * Ak1))) / 200.0;
      } else {
        MX Am = nlp.variable("a_mid" + s, nv, N - 1, alb, aub, ascale);
        MX Um = nlp.variable("u_mid" + s, nu, N - 1, -ulim, ulim, ulim);
        MX Lm = nlp.variable("lam_mid" + s, 6, N - 1, llb, lub, lsc);
        const MX Qm = (Qk + Qk1) / 2 + H(nq) / 8 * (Vk - Vk1);
        const MX Vm = (Vk + Vk1) / 2 + H(nv) / 8 * (Ak - Ak1);
        const MX dq = Qk1 - Qk - H(nq) / 6 * (Vk + 4 * Vm + Vk1);
        const MX dv = Vk1 - Vk - H(nv) / 6 * (Ak + 4 * Am + Ak1);
        nlp.equality("defect_q" + s, dq(J, Slice()), 0.01);
        nlp.equality("defect_v" + s, dv(J, Slice()), 0.1);
        nodeConstraints("_mid" + s, Qm, Vm, Am, Um, Lm, tau_mid, false);
        cost += MX::sum2(h * (MX::sum1(Uk * Uk) + 4 * MX::sum1(Um * Um) + MX::sum1(Uk1 * Uk1))) / 6;
        reg += MX::sum2(h * (MX::sum1(Ak * Ak) + 4 * MX::sum1(Am * Am) + MX::sum1(Ak1 * Ak1))) / 600.0;
      }
      // Virtual constraints hold at the domain start (output dynamics keep them).
      nlp.equality("outputs_start" + s,
                   d.first(std::vector<MX>{Q[di](Slice(), 0), V[di](Slice(), 0), alpha, pth,
                                           MX(0.0), T[di]})[0]);
      if (var->phase != "time") {
        const MX th0 = d.phase(std::vector<MX>{Q[di](Slice(), 0)})[0];
        const MX th1 = d.phase(std::vector<MX>{Q[di](Slice(), N - 1)})[0];
        nlp.equality("phase_start" + s, th0 - pth(0));
        nlp.equality("phase_end" + s, th1 - pth(1));
        const double dir = var->phase == "state+" ? 1.0 : -1.0;
        nlp.constraint("phase_progress" + s, dir * (pth(1) - pth(0)), 0.02, casadi::inf);
      }
      const auto gd = d.guard(std::vector<MX>{Q[di](Slice(), N - 1), V[di](Slice(), N - 1)});
      nlp.equality("touchdown" + s, gd[0]);
      nlp.constraint("touchdown_velocity" + s, gd[1], -casadi::inf, 0.0);
      const auto im = d.impact(std::vector<MX>{Q[di](Slice(), N - 1), V[di](Slice(), N - 1),
                                               VP[di], Lam});
      nlp.equality("impact" + s, im[0], 10.0);
      nlp.equality("impact_contact" + s, im[1]);
      nlp.constraint("liftoff" + s, im[2], 0.0, casadi::inf);
      nlp.constraint("impulse_friction" + s,
                     MX::vertcat({Lam(0) - opt.mu * Lam(2), -Lam(0) - opt.mu * Lam(2),
                                  Lam(1) - opt.mu * Lam(2), -Lam(1) - opt.mu * Lam(2)}),
                     -casadi::inf, 0.0, 10.0);
      var->domains.push_back(std::move(d));
    }

    // Cycle: continuity, periodicity with the commanded displacement, anchor.
    const MX Tc = D == 2 ? T[0] + T[1] : 2 * T[0];
    if (D == 2) {
      nlp.equality("continuity_q", Q[1](Slice(), 0) - Q[0](Slice(), N - 1));
      nlp.equality("continuity_v", V[1](Slice(), 0) - VP[0]);
      const MX shift = MX::vertcat({p(0) * Tc, p(1) * Tc, MX::zeros(nq - 2)});
      nlp.equality("periodic_q", Q[0](Slice(), 0) - (Q[1](Slice(), N - 1) - shift));
      nlp.equality("periodic_v", V[0](Slice(), 0) - VP[1]);
      nlp.equality("anchor", var->domains[0].anchor(std::vector<MX>{Q[0](Slice(), 0)})[0]);
    } else {
      const Eigen::MatrixXd Se = mirror.stateMatrix();
      const DM S = DM(std::vector<double>(Se.data(), Se.data() + nq * nq));
      const MX Sm = MX::reshape(MX(S), nq, nq);
      const MX shift = MX::vertcat({p(0) * T[0], MX::zeros(nq - 1)});
      nlp.equality("periodic_q", Q[0](Slice(), 0) - (MX::mtimes(Sm, Q[0](Slice(), N - 1)) - shift));
      nlp.equality("periodic_v", V[0](Slice(), 0) - MX::mtimes(Sm, VP[0]));
      const MX an = var->domains[0].anchor(std::vector<MX>{Q[0](Slice(), 0)})[0];
      nlp.equality("anchor", MX::vertcat({an(0), an(2)}));
    }

    MX J = cost / cost_scale;
    if (var->two_domain == false) {  // the mirrored step costs the same
      J = 2 * J;
      reg = 2 * reg;
      width = 2 * width;
    }
    if (opt.normalize_by_distance) {
      const MX dist = MX::sqrt(p(0) * p(0) + p(1) * p(1)) * Tc;
      J = J / MX::fmax(dist, 0.05);
    }
    MX f = J + opt.reg_acceleration * reg / nv;
    if (opt.step_width_weight > 0.0) f = f + opt.step_width_weight * width;
    var->problem = {{"x", nlp.x()}, {"p", p}, {"f", f}, {"g", nlp.g()}};
    var->g_fun = Function("g", {nlp.x(), p}, {nlp.g()});
    var->cost_fun = Function("cost", {nlp.x(), p}, {J});
    return var;  // the Ipopt instances are created at the first solve (see solverFor)
  }

  /// A CasADi-valid function name for a variant key ("2d-state+" -> "gait_2d_state_fwd").
  static std::string fname(const std::string& prefix, std::string key) {
    if (!key.empty() && key.back() == '+') key.replace(key.size() - 1, 1, "-fwd");
    else if (key.size() > 1 && key.back() == '-' && key[key.size() - 2] != '-') key += "bwd";
    std::replace(key.begin(), key.end(), '-', '_');
    return prefix + "_" + key;
  }

  double eps2() const { return opt.output_gain * opt.output_gain; }

  /// Ipopt options of a kind of start. A lifted start is an exact KKT point: it is kept where
  /// it is (no push into the interior).
  casadi::Dict ipoptOptions(Start kind) const {
    const bool warm = kind != Start::Cold;
    casadi::Dict o;
    o["ipopt.linear_solver"] = "mumps";
    o["ipopt.tol"] = opt.tol;
    o["ipopt.constr_viol_tol"] = opt.tol;
    o["ipopt.max_iter"] = opt.max_iter;
    o["ipopt.print_level"] = opt.print_level;
    o["ipopt.sb"] = "yes";
    o["ipopt.mu_strategy"] = "adaptive";
    // METIS ordering: MUMPS' automatic choice gave ~5x slower factorizations here
    // (benchmarks/solve.py measures it).
    o["ipopt.mumps_pivot_order"] = 5;
    if (std::getenv("GAITOPT_DEBUG_STATS")) o["ipopt.print_timing_statistics"] = "yes";
    o["print_time"] = false;
    // The MX graph (mapped SX node functions) is expanded into one SX graph before (see
    // Variant::expanded): exact sparsity and a much faster Hessian than MX's nested
    // derivative calls.
    if (warm) {
      o["ipopt.warm_start_init_point"] = "yes";
      o["ipopt.warm_start_bound_push"] = 1e-6;
      o["ipopt.warm_start_mult_bound_push"] = 1e-6;
      o["ipopt.mu_init"] = 1e-4;
    }
    if (kind == Start::NewCommand || kind == Start::Slower || kind == Start::Retry) {
      o["ipopt.mu_strategy"] = opt.warm_mu_strategy;
      o["ipopt.mu_init"] = warmMu(kind);
      if (opt.warm_watchdog_trigger > 0)
        o["ipopt.watchdog_shortened_iter_trigger"] = static_cast<casadi_int>(opt.warm_watchdog_trigger);
      if (opt.warm_watchdog_trials > 0)
        o["ipopt.watchdog_trial_iter_max"] = static_cast<casadi_int>(opt.warm_watchdog_trials);
    }
    if (kind == Start::Lifted) {  // measured: 25-26 instead of 35-43 iterations (2d state phase, N = 16)
      for (const char* k : {"warm_start_bound_push", "warm_start_bound_frac",
                            "warm_start_slack_bound_push", "warm_start_slack_bound_frac",
                            "warm_start_mult_bound_push"})
        o[std::string("ipopt.") + k] = 1e-9;
    }
    // Developer knob: GAITOPT_IPOPT="name=value,name=value" adds (overrides) Ipopt options.
    if (const char* extra = std::getenv("GAITOPT_IPOPT")) {
      std::stringstream ss(extra);
      std::string item;
      while (std::getline(ss, item, ',')) {
        const auto eq = item.find('=');
        if (eq == std::string::npos) continue;
        const std::string name = "ipopt." + item.substr(0, eq), val = item.substr(eq + 1);
        char* end = nullptr;
        const double num = std::strtod(val.c_str(), &end);
        if (end && *end == '\0' && !val.empty()) {
          if (val.find_first_of(".eE") == std::string::npos) o[name] = static_cast<casadi_int>(num);
          else o[name] = num;
        } else {
          o[name] = val;
        }
      }
    }
    return o;
  }

  /// Initial mu of a warm start at a new command of this kind.
  double warmMu(Start kind) const {
    if (kind == Start::Retry) return opt.warm_retry_mu_init;
    if (kind == Start::Slower && opt.warm_mu_init_slower > 0.0) return opt.warm_mu_init_slower;
    return opt.warm_mu_init;
  }
  /// Whether the stall guard watches the instance of this kind.
  bool guarded(Start kind) const {
    return (kind == Start::NewCommand || kind == Start::Slower) &&
           warmMu(kind) < opt.warm_retry_mu_init;
  }

  /// The distinct node functions of a variant (in order of first use).
  static std::vector<Function> nodeFunctions(const Variant& var) {
    std::vector<Function> out;
    for (const auto& c : var.node_calls) {
      bool seen = false;
      for (const auto& f : out) seen = seen || f.get() == c.node.get();
      if (!seen) out.push_back(c.node);
    }
    return out;
  }

  /// The structure of a variant's split derivatives (hzd/split_derivatives.hpp), or null
  /// where they do not apply: f uses a node output, g is not linear in them with constant
  /// coefficients, or a node input is not affine in x (Hermite-Simpson mid-points). Built
  /// once per variant (symbolic work only, no kernels).
  const SplitPlan* splitPlan(Variant& var) const {
    if (var.plan_done) return var.plan.get();
    var.plan_done = true;
    if (var.node_calls.empty()) return nullptr;
    auto plan = std::make_unique<SplitPlan>();
    plan->nodes = nodeFunctions(var);
    const MX x = var.problem.at("x"), p = var.problem.at("p");
    const int nx = var.nlp.nx(), np = static_cast<int>(p.numel());
    std::vector<MX> outs, subs, zs;
    int nY = 0, nZ = 0;
    for (const auto& c : var.node_calls) {
      int node = 0;
      while (plan->nodes[node].get() != c.node.get()) ++node;
      int ny = 0, nz = 0;
      for (const auto& o : c.outs) ny += static_cast<int>(o.size1());
      for (casadi_int i = 0; i < c.node.n_in(); ++i) nz += static_cast<int>(c.node.nnz_in(i));
      if (c.Z.size1() != nz || c.Z.size2() != c.K)
        throw std::logic_error("splitPlan: node call inputs and node function differ");
      plan->blocks.push_back(SplitPlan::Block{node, c.K, nZ, nY, ny});
      nZ += nz * c.K;
      nY += ny * c.K;
      zs.push_back(MX::vec(c.Z));
    }
    const MX Y = MX::sym("Y", nY);
    for (std::size_t b = 0; b < plan->blocks.size(); ++b) {
      const auto& c = var.node_calls[b];
      const auto& pb = plan->blocks[b];
      const MX Yb = MX::reshape(Y(Slice(pb.y_off, pb.y_off + pb.ny * c.K)), pb.ny, c.K);
      int r = 0;
      for (const auto& o : c.outs) {
        outs.push_back(o);
        subs.push_back(Yb(Slice(r, r + static_cast<int>(o.size1())), Slice()));
        r += static_cast<int>(o.size1());
      }
    }
    // The NLP with the node outputs as inputs: f(x), g(x, Y); it must be linear in Y with a
    // constant coefficient matrix A, f must not use Y, and Z affine in x (constant B).
    const std::vector<MX> fg = MX::graph_substitute(
        std::vector<MX>{var.problem.at("f"), var.problem.at("g")}, outs, subs);
    const Function outer = Function("outer", {x, p, Y}, fg).expand();
    const SX xs = SX::sym("x", nx), ps = SX::sym("p", np), Ys = SX::sym("Y", nY);
    const std::vector<SX> o = outer(std::vector<SX>{xs, ps, Ys});
    const SX xpY = SX::vertcat({xs, ps, Ys});
    if (SX::depends_on(o[0], Ys)) return nullptr;
    const SX Asx = SX::jacobian(o[1], Ys);
    if (SX::depends_on(Asx, xpY)) return nullptr;
    const SX Zs = Function("z", {x, p}, {MX::vertcat(zs)}).expand()(std::vector<SX>{xs, ps})[0];
    const SX Bsx = SX::jacobian(Zs, xs);
    if (SX::depends_on(Bsx, xpY)) return nullptr;  // e.g. Hermite-Simpson mid-points (T h v terms)
    plan->A = Function("A", std::vector<SX>{}, {Asx})(std::vector<DM>{})[0];
    plan->B = Function("B", std::vector<SX>{}, {Bsx})(std::vector<DM>{})[0];
    plan->zfun = Function("zfun", {xs, ps}, {Zs});
    const SX g_rest = SX::substitute(o[1], Ys, SX::zeros(nY));
    const Function rest("rest", {xs, ps}, {o[0], g_rest}, {"x", "p"}, {"f", "g"});
    const std::string name = fname("split", var.key);
    plan->rest_jac = rest.factory(name + "_rest_jac_g", {"x", "p"}, {"g", "jac:g:x"});
    plan->rest_hess = rest.factory(name + "_rest_hess_l", {"x", "p", "lam:f", "lam:g"},
                                   {"triu:hess:gamma:x:x"}, {{"gamma", {"f", "g"}}});
    var.plan = std::move(plan);
    return var.plan.get();
  }

  /// Decide how the variant's derivatives are evaluated (GaitOptions::derivatives) and build
  /// the split derivatives where kernels are used. Sets var.derivatives; needs var.expanded.
  void prepareDerivatives(Variant& var) const {
    var.derivatives = "vm";
    const std::string& mode = opt.derivatives;
    if (mode == "vm") return;
    const auto t0 = std::chrono::steady_clock::now();
    const SplitPlan* plan = splitPlan(var);
    if (!plan) return;
    if (mode == "compiled") hzd::compileKernels(plan->nodes);
    std::vector<NodeKernels> kern;
    for (const auto& f : plan->nodes) {
      NodeKernels k;
      if (mode == "vm-split") k = vmKernels(f);
      else if (!cachedKernels(f, k)) return;  // auto without cached kernels: the VM
      kern.push_back(std::move(k));
    }
    std::vector<NodeBlock> blocks;
    for (const auto& b : plan->blocks) {
      if (kern[b.node].ny != b.ny) throw std::logic_error("prepareDerivatives: kernel and node outputs differ");
      blocks.push_back(NodeBlock{kern[b.node], b.K, b.z_off, b.y_off});
    }
    // The Jacobian pattern of the whole graph (cheap: sparsity propagation, no derivatives).
    const casadi::Sparsity mask = SX::jacobian_sparsity(var.expanded.at("g"), var.expanded.at("x"));
    auto split = std::make_unique<SplitDerivatives>(fname("split", var.key), plan->zfun, plan->A,
                                                    plan->B, std::move(blocks), plan->rest_jac,
                                                    plan->rest_hess, mask);
    // The assembled constraints must be the NLP's (at the middle of the variable bounds).
    const int nx = var.nlp.nx();
    std::vector<double> xm(nx);
    for (int i = 0; i < nx; ++i) xm[i] = 0.5 * (var.nlp.lbx()[i] + var.nlp.ubx()[i]);
    const DM pm = DM(std::vector<double>{0.3, 0.1});
    const std::vector<double> g_split = split->jacobian()(std::vector<DM>{DM(xm), pm})[0].get_elements();
    const std::vector<double> g_full = var.g_fun(std::vector<DM>{DM(xm), pm})[0].get_elements();
    double err = 0.0, scale = 1.0;
    for (std::size_t i = 0; i < g_full.size(); ++i) {
      err = std::max(err, std::abs(g_split[i] - g_full[i]));
      scale = std::max(scale, std::abs(g_full[i]));
    }
    if (!(err <= 1e-9 * scale))
      throw std::logic_error("prepareDerivatives: split constraints differ from the NLP's by " + std::to_string(err));
    var.derivatives = split->compiled() ? "compiled" : "vm-split";
    var.split = std::move(split);
    if (std::getenv("GAITOPT_DEBUG_STATS"))
      std::fprintf(stderr, "split derivatives %s (%s): %.2f s, rest jac %lld / hess %lld instructions\n",
                   var.key.c_str(), var.derivatives.c_str(),
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                   static_cast<long long>(plan->rest_jac.n_instructions()),
                   static_cast<long long>(plan->rest_hess.n_instructions()));
  }

  /// The Ipopt instance of a start kind, built at first use (the first one of a variant
  /// expands the NLP and makes the derivative functions, shared with the others).
  Function& instance(Variant& var, Start k) {
    const std::string& key = var.key;
    const int nx = var.nlp.nx(), ng = var.nlp.ng();
    Function& solver = var.solvers[static_cast<int>(k)];
    if (!solver.is_null()) return solver;
    if (var.expanded.empty()) {
      const auto te = std::chrono::steady_clock::now();
      const Function e = Function("nlp", {var.problem.at("x"), var.problem.at("p")},
                                  {var.problem.at("f"), var.problem.at("g")}).expand();
      const SX xs = SX::sym("x", nx), ps = SX::sym("p", 2);
      const std::vector<SX> fg = e(std::vector<SX>{xs, ps});
      var.expanded = {{"x", xs}, {"p", ps}, {"f", fg[0]}, {"g", fg[1]}};
      if (std::getenv("GAITOPT_DEBUG_STATS"))
        std::fprintf(stderr, "expand %s: %.2f s\n", key.c_str(),
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - te).count());
    }
    const auto tb = std::chrono::steady_clock::now();
    casadi::Dict o = ipoptOptions(k);
    if (var.derivatives.empty()) {
      prepareDerivatives(var);
      if (var.split) {
        var.jac_g = var.split->jacobian();
        var.hess_l = var.split->hessian();
      }
    }
    // Derivatives already made (by another instance, or assembled from kernels) are shared.
    if (!var.grad_f.is_null()) o["grad_f"] = var.grad_f;
    if (!var.jac_g.is_null()) o["jac_g"] = var.jac_g;
    if (!var.hess_l.is_null()) o["hess_lag"] = var.hess_l;
    if (guarded(k)) {
      auto& guard = var.stall_guards[static_cast<int>(k)];
      guard = std::make_unique<StallGuard>(Impl::fname(std::string("stall_") + startName(k), key),
                                           nx, ng, 2, var.nlp.lbg(), var.nlp.ubg(), 10.0 * opt.tol,
                                           opt.warm_stall_change);
      o["iteration_callback"] = *guard;
    }
    solver = casadi::nlpsol(Impl::fname(startName(k), key), "ipopt", var.expanded, o);
    if (var.grad_f.is_null()) var.grad_f = solver.get_function("nlp_grad_f");
    if (var.jac_g.is_null()) var.jac_g = solver.get_function("nlp_jac_g");
    if (var.hess_l.is_null()) var.hess_l = solver.get_function("nlp_hess_l");
    if (std::getenv("GAITOPT_DEBUG_STATS"))
      std::fprintf(stderr, "nlpsol %s %s: %.2f s\n", startName(k), key.c_str(),
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - tb).count());
    return solver;
  };  Variant& variant(const std::string& key) {
    auto it = variants.find(key);
    if (it == variants.end()) it = variants.emplace(key, buildVariant(key)).first;
    return *it->second;
  }

  // ---- initial point ------------------------------------------------------------------

  std::vector<double> initialPoint(Variant& var, const GaitCommand& c,
                                   const std::vector<DomainGuess>& guess,
                                   const Eigen::VectorXd& standing) const {
    const int N = opt.nodes, M = opt.degree;
    const int nq = robot.nq(), nv = robot.nv(), nu = robot.nu();
    const bool hs = opt.collocation == Collocation::HermiteSimpson;
    std::vector<double> x(var.nlp.nx(), 0.0);
    const std::vector<double> frac = opt.meshFractions();
    pinocchio::Data data(robot.model);
    const Eigen::MatrixXd B = robot.actuationMatrix();
    const int D = var.two_domain ? 2 : 1;
    for (int di = 0; di < D; ++di) {
      const DomainSpec& d = var.domains[di];
      const std::string s = std::to_string(di);
      Eigen::MatrixXd q(N, nq), v(N, nv), a(N, nv);
      double T = 0.5 * (opt.min_step_time + opt.max_step_time);
      if (static_cast<int>(guess.size()) > di && guess[di].t.size() >= 2) {
        const auto& g = guess[di];
        T = std::clamp(g.t[g.t.size() - 1] - g.t[0], opt.min_step_time, opt.max_step_time);
        q = resample(g.t, g.q, frac);
        v = resample(g.t, g.v, frac);
        a = resample(g.t, g.a, frac);
      } else {  // standing pose, base gliding at the commanded velocity
        Eigen::VectorXd joints = standing.size() == nu ? standing : Eigen::VectorXd::Zero(nu);
        Eigen::VectorXd q0 = robot.configuration(joints);
        Vector3<double> p;
        Matrix3<double> R;
        framePlacement(robot.model, data, q0, robot.frameId(d.stance_sole), p, R);
        for (int k = 0; k < N; ++k) {
          const double t = T * frac[k];
          q.row(k) = q0.transpose();
          q(k, 0) = c.vx * t - p.x() + di * c.vx * T;
          q(k, 1) = c.vy * t - p.y() * 0.0;
          q(k, 2) = -p.z();
          v.row(k).setZero();
          v(k, 0) = c.vx, v(k, 1) = c.vy;
          a.row(k).setZero();
        }
      }
      var.nlp.set(x, "T" + s, Eigen::MatrixXd::Constant(1, 1, T));
      var.nlp.set(x, "q" + s, q.transpose());
      var.nlp.set(x, "v" + s, v.transpose());
      var.nlp.set(x, "a" + s, a.transpose());
      // Torques and contact wrench that balance the guessed motion: [B J^T] [u; lam] = tau.
      auto balance = [&](const Eigen::VectorXd& qk, const Eigen::VectorXd& vk,
                         const Eigen::VectorXd& ak, Eigen::VectorXd& uk, Eigen::VectorXd& lk) {
        const Eigen::VectorXd tau = inverseDynamics(robot.model, data, qk, vk, ak);
        const Eigen::MatrixXd Js = frameJacobian(robot, qk, d.stance_sole);
        Eigen::MatrixXd K(nv, nu + 6);
        K << B, Js.transpose();
        const Eigen::VectorXd sol = K.colPivHouseholderQr().solve(tau);
        uk = sol.head(nu);
        lk = sol.tail(6);
      };
      Eigen::MatrixXd U(nu, N), L(6, N);
      for (int k = 0; k < N; ++k) {
        Eigen::VectorXd uk, lk;
        balance(q.row(k).transpose(), v.row(k).transpose(), a.row(k).transpose(), uk, lk);
        U.col(k) = uk;
        L.col(k) = lk;
      }
      var.nlp.set(x, "u" + s, U);
      var.nlp.set(x, "lam" + s, L);
      if (hs) {
        Eigen::MatrixXd Am(nv, N - 1), Um(nu, N - 1), Lm(6, N - 1);
        for (int k = 0; k < N - 1; ++k) {
          Am.col(k) = 0.5 * (a.row(k) + a.row(k + 1)).transpose();
          Um.col(k) = 0.5 * (U.col(k) + U.col(k + 1));
          Lm.col(k) = 0.5 * (L.col(k) + L.col(k + 1));
        }
        var.nlp.set(x, "a_mid" + s, Am);
        var.nlp.set(x, "u_mid" + s, Um);
        var.nlp.set(x, "lam_mid" + s, Lm);
      }
      // Bezier coefficients fitted to the guessed outputs over the phase: normalised time,
      // or for a state phase the normalised hip progression of the guess where it is
      // monotonic (a time-phase fit would start the state variant off its own outputs).
      std::vector<double> tau(N);
      for (int k = 0; k < N; ++k) tau[k] = frac[k];
      if (var.phase != "time") {
        std::vector<double> th(N);
        for (int k = 0; k < N; ++k) {
          Eigen::VectorXd qk = q.row(k).transpose();
          th[k] = toEigen(d.phase(std::vector<DM>{DM(std::vector<double>(qk.data(), qk.data() + nq))})[0])[0];
        }
        const double dir = var.phase == "state+" ? 1.0 : -1.0;
        bool monotonic = dir * (th[N - 1] - th[0]) >= 0.02;
        for (int k = 1; k < N && monotonic; ++k) monotonic = dir * (th[k] - th[k - 1]) > 0.0;
        if (monotonic)
          for (int k = 0; k < N; ++k) tau[k] = (th[k] - th[0]) / (th[N - 1] - th[0]);
      }
      const int n_out = static_cast<int>(d.out_idx.size());
      Eigen::MatrixXd alpha(n_out * (M + 1), 1);
      for (int i = 0; i < n_out; ++i) {
        std::vector<double> vals(N);
        for (int k = 0; k < N; ++k) vals[k] = q(k, kBaseDofs + d.out_idx[i]);
        const auto coef = fitBezier(tau, vals, M);
        for (int j = 0; j <= M; ++j) alpha(i * (M + 1) + j, 0) = coef[j];
      }
      var.nlp.set(x, "alpha" + s, alpha);
      if (var.phase != "time") {
        Eigen::MatrixXd pth(2, 1);
        pth(0, 0) = toEigen(d.phase(std::vector<DM>{DM(std::vector<double>(q.row(0).data(), q.row(0).data() + nq))})[0])[0];
        Eigen::VectorXd qN = q.row(N - 1).transpose();
        pth(1, 0) = toEigen(d.phase(std::vector<DM>{DM(std::vector<double>(qN.data(), qN.data() + nq))})[0])[0];
        if (std::abs(pth(1, 0) - pth(0, 0)) < 0.02) pth(1, 0) = pth(0, 0) + (var.phase == "state+" ? 0.05 : -0.05);
        var.nlp.set(x, "phase" + s, pth);
      }
      const auto imp = impactMap(robot, q.row(N - 1).transpose(), v.row(N - 1).transpose(), d.swing_sole);
      var.nlp.set(x, "vplus" + s, imp.v_plus);
      var.nlp.set(x, "impulse" + s, imp.impulse);
    }
    var.nlp.clip(x);
    return x;
  }

  // ---- results ------------------------------------------------------------------------

  DomainTrajectory extract(const Variant& var, int di, const std::vector<double>& x) const {
    const int N = opt.nodes, M = opt.degree;
    const DomainSpec& d = var.domains[di];
    const NlpBuilder& nlp = var.nlp;
    const std::string s = std::to_string(di);
    DomainTrajectory out;
    out.stance = d.stance;
    const double T = nlp.get(x, "T" + s)(0, 0);
    const std::vector<double> frac = opt.meshFractions();
    out.t.resize(N);
    for (int k = 0; k < N; ++k) out.t[k] = T * frac[k];
    out.q = nlp.get(x, "q" + s).transpose();
    out.v = nlp.get(x, "v" + s).transpose();
    out.a = nlp.get(x, "a" + s).transpose();
    out.u = nlp.get(x, "u" + s).transpose();
    out.wrench = nlp.get(x, "lam" + s).transpose();
    if (nlp.hasVariable("a_mid" + s)) {
      out.t_mid.resize(N - 1);
      for (int k = 0; k < N - 1; ++k) out.t_mid[k] = 0.5 * (out.t[k] + out.t[k + 1]);
      out.a_mid = nlp.get(x, "a_mid" + s).transpose();
      out.u_mid = nlp.get(x, "u_mid" + s).transpose();
      out.wrench_mid = nlp.get(x, "lam_mid" + s).transpose();
      out.q_mid.resize(N - 1, robot.nq());
      out.v_mid.resize(N - 1, robot.nv());
      for (int k = 0; k < N - 1; ++k) {
        const double h = out.t[k + 1] - out.t[k];
        out.q_mid.row(k) = (out.q.row(k) + out.q.row(k + 1)) / 2 + h / 8 * (out.v.row(k) - out.v.row(k + 1));
        out.v_mid.row(k) = (out.v.row(k) + out.v.row(k + 1)) / 2 + h / 8 * (out.a.row(k) - out.a.row(k + 1));
      }
    }
    const Eigen::MatrixXd alpha = nlp.get(x, "alpha" + s);
    const int n_out = static_cast<int>(d.out_idx.size());
    out.bezier.resize(n_out, M + 1);
    for (int i = 0; i < n_out; ++i)
      for (int j = 0; j <= M; ++j) out.bezier(i, j) = alpha(i * (M + 1) + j, 0);
    out.output_joints = d.out_idx;
    if (var.phase == "time") {
      out.phase_type = "time";
      out.phase_min = 0.0;
      out.phase_max = T;
    } else {
      out.phase_type = "state";
      const Eigen::MatrixXd pth = nlp.get(x, "phase" + s);
      out.phase_min = pth(0, 0);
      out.phase_max = pth(1, 0);
    }
    out.v_minus = out.v.row(N - 1).transpose();
    out.v_plus = nlp.get(x, "vplus" + s);
    out.impulse = nlp.get(x, "impulse" + s);
    return out;
  }

  DomainTrajectory mirrored(const DomainTrajectory& d, double dx) const {
    DomainTrajectory m = d;
    m.stance = d.stance == "right" ? "left" : "right";
    auto mapStates = [&](const Eigen::MatrixXd& X, bool shift) {
      Eigen::MatrixXd Y(X.rows(), X.cols());
      for (int k = 0; k < X.rows(); ++k) {
        Y.row(k) = mirror.state(X.row(k).transpose()).transpose();
        if (shift) Y(k, 0) += dx;
      }
      return Y;
    };
    auto mapJoints = [&](const Eigen::MatrixXd& X) {
      Eigen::MatrixXd Y(X.rows(), X.cols());
      for (int k = 0; k < X.rows(); ++k) Y.row(k) = mirror.joints(X.row(k).transpose()).transpose();
      return Y;
    };
    auto mapWrench = [&](const Eigen::MatrixXd& X) {
      Eigen::MatrixXd Y(X.rows(), 6);
      for (int k = 0; k < X.rows(); ++k)
        Y.row(k) = MirrorMap::wrench(X.row(k).transpose()).transpose();
      return Y;
    };
    m.q = mapStates(d.q, true);
    m.v = mapStates(d.v, false);
    m.a = mapStates(d.a, false);
    m.u = mapJoints(d.u);
    m.wrench = mapWrench(d.wrench);
    if (d.q_mid.size()) {
      m.q_mid = mapStates(d.q_mid, true);
      m.v_mid = mapStates(d.v_mid, false);
      m.a_mid = mapStates(d.a_mid, false);
      m.u_mid = mapJoints(d.u_mid);
      m.wrench_mid = mapWrench(d.wrench_mid);
    }
    for (std::size_t i = 0; i < d.output_joints.size(); ++i) {
      const int j = mirror.perm[d.output_joints[i]];
      m.output_joints[i] = j;
      m.bezier.row(i) = mirror.sign[j] * d.bezier.row(i);
    }
    if (d.phase_type == "state") {  // theta = pelvis x, shifted with the step
      m.phase_min = d.phase_min + dx;
      m.phase_max = d.phase_max + dx;
    }
    m.v_minus = mirror.state(d.v_minus);
    m.v_plus = mirror.state(d.v_plus);
    m.impulse = MirrorMap::wrench(d.impulse);
    return m;
  }
  /// Write the trajectories of `d` into the variable blocks of domain `di` of `var`.
  void setDomain(const Variant& var, int di, const DomainTrajectory& d, std::vector<double>& x) const {
    const int M = opt.degree;
    const NlpBuilder& nlp = var.nlp;
    const std::string s = std::to_string(di);
    nlp.set(x, "T" + s, Eigen::MatrixXd::Constant(1, 1, d.t[d.t.size() - 1] - d.t[0]));
    nlp.set(x, "q" + s, d.q.transpose());
    nlp.set(x, "v" + s, d.v.transpose());
    nlp.set(x, "a" + s, d.a.transpose());
    nlp.set(x, "u" + s, d.u.transpose());
    nlp.set(x, "lam" + s, d.wrench.transpose());
    if (nlp.hasVariable("a_mid" + s)) {
      nlp.set(x, "a_mid" + s, d.a_mid.transpose());
      nlp.set(x, "u_mid" + s, d.u_mid.transpose());
      nlp.set(x, "lam_mid" + s, d.wrench_mid.transpose());
    }
    const std::vector<int>& out = var.domains[di].out_idx;
    Eigen::MatrixXd alpha(out.size() * (M + 1), 1);
    for (std::size_t i = 0; i < out.size(); ++i) {
      const auto it = std::find(d.output_joints.begin(), d.output_joints.end(), out[i]);
      if (it == d.output_joints.end())
        throw ModelError("setDomain: output joint " + std::to_string(out[i]) + " not in the trajectory");
      const int r = static_cast<int>(it - d.output_joints.begin());
      for (int j = 0; j <= M; ++j) alpha(i * (M + 1) + j, 0) = d.bezier(r, j);
    }
    nlp.set(x, "alpha" + s, alpha);
    if (nlp.hasVariable("phase" + s))
      nlp.set(x, "phase" + s, Eigen::Vector2d(d.phase_min, d.phase_max));
    nlp.set(x, "vplus" + s, d.v_plus);
    nlp.set(x, "impulse" + s, d.impulse);
  }

  /// Rows of block b of vector `to` as signed rows of block a of `from`: to[b_i] ==
  /// sign_i * from[a_{idx_i}] (matched by value at a generic point). False if no match.
  static bool matchRows(const std::vector<double>& from, const NlpBuilder::Block& a,
                        const std::vector<double>& to, const NlpBuilder::Block& b,
                        std::vector<int>& idx, std::vector<double>& sign) {
    if (a.size() != b.size()) return false;
    std::vector<int> order(a.size());
    for (int j = 0; j < a.size(); ++j) order[j] = j;
    auto mag = [&](int j) { return std::abs(from[a.offset + j]); };
    std::sort(order.begin(), order.end(), [&](int i, int j) { return mag(i) < mag(j); });
    idx.assign(b.size(), -1);
    sign.assign(b.size(), 1.0);
    for (int i = 0; i < b.size(); ++i) {
      const double v = to[b.offset + i], m = std::abs(v);
      auto it = std::lower_bound(order.begin(), order.end(), m - 1e-7 * (1.0 + m),
                                 [&](int j, double val) { return mag(j) < val; });
      if (it == order.end() || std::abs(mag(*it) - m) > 1e-7 * (1.0 + m)) return false;
      idx[i] = *it;
      const double f = from[a.offset + *it];
      sign[i] = (f == 0.0 || (f > 0) == (v > 0)) ? 1.0 : -1.0;
    }
    return true;
  }

  /// Whether r is a one-step result of this problem at its own command's vx (primal and
  /// dual point of the right sizes): what twoDomainStart can lift.
  bool isOneStepResult(const GaitResult& r) {
    if (r.two_domain || r.variant != keyFor(GaitCommand{r.command.vx, 0.0})) return false;
    const NlpBuilder& nlp = variant(r.variant).nlp;
    return static_cast<int>(r.x.size()) == nlp.nx() && static_cast<int>(r.lam_x.size()) == nlp.nx() &&
           static_cast<int>(r.lam_g.size()) == nlp.ng();
  }

  GaitResult twoDomainStart(const GaitResult& r1, const std::string& key2) {
    if (!isOneStepResult(r1))
      throw ModelError("twoDomainStart: needs a one-step result of this problem (variant " +
                       keyFor(GaitCommand{r1.command.vx, 0.0}) + " at its vx), got '" +
                       r1.variant + "'");
    Variant& v1 = variant(r1.variant);
    Variant& v2 = variant(key2);
    const double vx = r1.command.vx;
    auto lift = [&](const std::vector<double>& x1, bool place) {
      std::vector<double> x2(v2.nlp.nx(), 0.0);
      DomainTrajectory d0 = extract(v1, 0, x1);
      const double T0 = d0.t[d0.t.size() - 1];
      DomainTrajectory d1 = mirrored(d0, place ? vx * T0 : 0.0);
      if (place) {  // the two-domain anchor: the first stance sole at y = 0
        const Eigen::VectorXd q0 = d0.q.row(0).transpose();
        const double ys = toEigen(v2.domains[0].anchor(std::vector<DM>{DM(std::vector<double>(q0.data(), q0.data() + q0.size()))})[0])[1];
        for (DomainTrajectory* d : {&d0, &d1}) {
          d->q.col(1).array() -= ys;
          if (d->q_mid.size()) d->q_mid.col(1).array() -= ys;
        }
      }
      setDomain(v2, 0, d0, x2);
      setDomain(v2, 1, d1, x2);
      return x2;
    };
    GaitResult out;
    out.variant = key2;
    out.command = GaitCommand{vx, 0.0};
    out.two_domain = true;
    out.x = lift(r1.x, true);
    // Generic point: the domain-1 rows and variables are signed permutations of the
    // domain-0 ones (the mirror), found by value.
    std::mt19937 gen(12345);
    std::normal_distribution<double> nd(0.0, 1.0);
    std::vector<double> x1r(v1.nlp.nx());
    for (double& e : x1r) e = nd(gen);
    const std::vector<double> x2r = lift(x1r, false);
    const DM p = DM(std::vector<double>{vx, 0.0});
    const std::vector<double> g1r = v1.g_fun(std::vector<DM>{DM(x1r), p})[0].get_elements();
    const std::vector<double> g2r = v2.g_fun(std::vector<DM>{DM(x2r), p})[0].get_elements();
    std::map<std::string, NlpBuilder::Block> c1;
    for (const auto& b : v1.nlp.constraintBlocks()) c1[b.name] = b;
    const Eigen::MatrixXd S = mirror.stateMatrix();
    out.lam_g.assign(v2.nlp.ng(), 0.0);
    std::vector<int> idx;
    std::vector<double> sg;
    auto fail = [](const std::string& what) {
      return std::logic_error("twoDomainStart: no mirror correspondence for " + what);
    };
    for (const auto& b : v2.nlp.constraintBlocks()) {
      const char last = b.name.back();
      if (last == '0' || last == '1') {
        const std::string base = b.name.substr(0, b.name.size() - 1) + "0";
        if (!c1.count(base)) throw fail(b.name);
        const auto& a = c1.at(base);
        if (last == '0') {
          if (a.size() != b.size()) throw fail(b.name);
          for (int i = 0; i < b.size(); ++i) out.lam_g[b.offset + i] = 0.5 * r1.lam_g[a.offset + i];
        } else {
          if (!matchRows(g1r, a, g2r, b, idx, sg)) throw fail(b.name);
          for (int i = 0; i < b.size(); ++i)
            out.lam_g[b.offset + i] = 0.5 * sg[i] * r1.lam_g[a.offset + idx[i]];
        }
      } else if (b.name == "periodic_q" || b.name == "periodic_v" || b.name == "continuity_q" ||
                 b.name == "continuity_v") {
        // Stationarity at the lifted point: periodic = mu / 2, continuity = S mu / 2, with
        // mu the one-step periodicity multipliers.
        const std::string src = b.name == "continuity_q" ? "periodic_q"
                              : b.name == "continuity_v" ? "periodic_v" : b.name;
        const auto& a = c1.at(src);
        Eigen::VectorXd mu(a.size());
        for (int i = 0; i < a.size(); ++i) mu[i] = r1.lam_g[a.offset + i];
        if (b.name.rfind("continuity", 0) == 0) mu = S * mu;
        for (int i = 0; i < b.size(); ++i) out.lam_g[b.offset + i] = 0.5 * mu[i];
      } else if (b.name != "anchor") {  // anchor: zero (translation invariance)
        throw fail(b.name);
      }
    }
    out.lam_x.assign(v2.nlp.nx(), 0.0);
    for (const auto& [name, b] : v2.nlp.variableBlocks()) {
      const std::string base = name.substr(0, name.size() - 1) + "0";
      const auto& a = v1.nlp.variableBlocks().at(base);
      if (name.back() == '0') {
        for (int i = 0; i < b.size(); ++i) out.lam_x[b.offset + i] = 0.5 * r1.lam_x[a.offset + i];
      } else {
        if (!matchRows(x1r, a, x2r, b, idx, sg)) throw fail(name);
        for (int i = 0; i < b.size(); ++i)
          out.lam_x[b.offset + i] = 0.5 * sg[i] * r1.lam_x[a.offset + idx[i]];
      }
    }
    out.domains = {extract(v2, 0, out.x), extract(v2, 1, out.x)};
    out.period = r1.period;
    const std::vector<double> g2 = v2.g_fun(std::vector<DM>{DM(out.x), p})[0].get_elements();
    std::tie(out.max_violation, out.worst_constraint) = v2.nlp.worstViolation(out.x, g2);
    out.objective = v2.cost_fun(std::vector<DM>{DM(out.x), p})[0].scalar();
    out.success = r1.success;
    out.status = "lifted from " + r1.variant;
    return out;
  }
};

GaitProblem::GaitProblem(RobotModel robot, GaitOptions options)
    : impl_(std::make_unique<Impl>(std::move(robot), std::move(options))) {}
GaitProblem::~GaitProblem() = default;
GaitProblem::GaitProblem(GaitProblem&&) noexcept = default;

const RobotModel& GaitProblem::robot() const { return impl_->robot; }
const GaitOptions& GaitProblem::options() const { return impl_->opt; }
std::string GaitProblem::variantFor(const GaitCommand& c) const { return impl_->keyFor(c); }

GaitResult GaitProblem::twoDomainStart(const GaitResult& one_step) {
  GaitCommand c2{one_step.command.vx, 1.0};  // any vy != 0: the two-domain variant of this phase
  return impl_->twoDomainStart(one_step, impl_->keyFor(c2));
}

std::map<std::string, casadi::Function> GaitProblem::constraintFunctions(const GaitCommand& c,
                                                                       int domain) {
  Variant& v = impl_->variant(impl_->keyFor(c));
  const int D = static_cast<int>(v.domains.size());
  if (domain < 0 || domain >= D)
    throw ModelError("constraintFunctions: variant " + v.key + " has " + std::to_string(D) +
                     " domain(s)");
  const DomainSpec& d = v.domains[domain];
  return {{"node", d.node},     {"first", d.first},   {"phase", d.phase},
          {"guard", d.guard},   {"impact", d.impact}, {"anchor", d.anchor},
          {"stance_hold", d.stance_hold}};
}

int GaitProblem::compileKernels(const GaitCommand& c,
                                const std::function<void(const std::string&)>& progress) {
  Impl& I = *impl_;
  // The variants a solve of `c` may use: its own; for vy != 0 the straight gait's it starts
  // from; for a state phase the time-phase variant of the cold start.
  std::vector<Function> nodes;
  // Only where the kernels apply (a split plan exists).
  auto add = [&](Impl& P, Variant& v) {
    if (const SplitPlan* plan = P.splitPlan(v))
      for (const auto& f : plan->nodes) nodes.push_back(f);
  };
  add(I, I.variant(I.keyFor(c)));
  if (c.vy != 0.0) add(I, I.variant(I.keyFor(GaitCommand{c.vx, 0.0})));
  if (I.keyFor(c).find("state") != std::string::npos) {
    GaitOptions topt = I.opt;
    topt.phase = PhaseType::Time;
    if (!I.time_problem) I.time_problem = std::make_unique<GaitProblem>(I.robot, topt);
    Impl& T = *I.time_problem->impl_;
    add(T, T.variant(T.keyFor(GaitCommand{c.vx, 0.0})));
  }
  std::vector<Function> missing;
  for (const auto& f : nodes) {
    NodeKernels k;
    bool seen = false;
    for (const auto& m : missing) seen = seen || kernelKey(m) == kernelKey(f);
    if (!seen && !cachedKernels(f, k)) missing.push_back(f);
  }
  hzd::compileKernels(missing, progress);
  return static_cast<int>(missing.size());
}

GaitProblem::NlpDerivatives GaitProblem::derivatives(const GaitCommand& c,
                                                     const std::vector<double>& x, double lam_f,
                                                     const std::vector<double>& lam_g) {
  Variant& v = impl_->variant(impl_->keyFor(c));
  if (static_cast<int>(x.size()) != v.nlp.nx() || static_cast<int>(lam_g.size()) != v.nlp.ng())
    throw ModelError("derivatives: x must have dim " + std::to_string(v.nlp.nx()) +
                     " and lam_g dim " + std::to_string(v.nlp.ng()));
  impl_->instance(v, Start::Cold);
  const DM p = DM(std::vector<double>{c.vx, c.vy});
  NlpDerivatives d;
  const std::vector<DM> jg = v.jac_g(std::vector<DM>{DM(x), p});
  d.g = jg[0].get_elements();
  d.jac = jg[1];
  d.hess = v.hess_l(std::vector<DM>{DM(x), p, DM(lam_f), DM(lam_g)})[0];
  d.derivatives = v.derivatives;
  return d;
}

std::pair<int, int> GaitProblem::size(const GaitCommand& c) {
  Variant& v = impl_->variant(impl_->keyFor(c));
  return {v.nlp.nx(), v.nlp.ng()};
}

GaitResult GaitProblem::solve(const GaitCommand& command, const std::vector<DomainGuess>& guess,
                              const GaitResult* warm, const Eigen::VectorXd& standing_q,
                              bool direct) {
  if (!std::isfinite(command.vx) || !std::isfinite(command.vy))
    throw ModelError("command velocities must be finite numbers");
  Impl& I = *impl_;
  const std::string key = I.keyFor(command);
  const bool use_warm0 = warm && warm->variant == key;
  // A solve that followed a pre-solve reports both.
  auto withPre = [](GaitResult r, const GaitResult& pre) {
    r.iterations += pre.iterations;
    r.solve_time += pre.solve_time;
    r.eval_time += pre.eval_time;
    return r;
  };
  // Solve this variant starting from the trajectories of a pre-solve.
  auto solveFrom = [&](const GaitResult& pre) {
    std::vector<DomainGuess> g2;
    for (const auto& d : pre.domains) g2.push_back(DomainGuess{d.t, d.q, d.v, d.a});
    return withPre(solveVariant(command, key, g2, nullptr, standing_q), pre);
  };
  if (direct && !use_warm0) return solveVariant(command, key, guess, nullptr, standing_q);
  if (!use_warm0 && warm && command.vy != 0.0 &&
      warm->variant == I.keyFor(GaitCommand{command.vx, 0.0}) && I.isOneStepResult(*warm)) {
    // A one-step gait of this phase warm-starts a two-domain one through its lift.
    const GaitResult lifted = I.twoDomainStart(*warm, key);
    return solveVariant(command, key, {}, &lifted, standing_q);
  }
  if (!use_warm0 && command.vy != 0.0) {
    // Cold start of a two-domain gait: solve the straight (vy = 0, one-step, mirrored)
    // gait of the same phase first, lift it to a primal-dual point of the two-domain
    // problem at vy = 0 and warm-start from there (continuation in vy); if the straight
    // gait did not converge, start from its two steps' trajectories.
    const GaitResult pre = solve(GaitCommand{command.vx, 0.0}, guess, nullptr, standing_q);
    if (!pre.success || pre.two_domain) return solveFrom(pre);
    const GaitResult lifted = I.twoDomainStart(pre, key);
    return withPre(solveVariant(command, key, {}, &lifted, standing_q), pre);
  }
  if (!use_warm0 && key.find("state") != std::string::npos) {
    // Cold start of a state-phase gait: solve the time-phase variant first (more robust
    // from a heuristic guess) and start from its trajectories. Both solves are counted.
    GaitOptions topt = I.opt;
    topt.phase = PhaseType::Time;
    if (!I.time_problem) I.time_problem = std::make_unique<GaitProblem>(I.robot, topt);
    return solveFrom(I.time_problem->solve(command, guess, nullptr, standing_q));
  }
  return solveVariant(command, key, guess, warm, standing_q);
}

GaitResult GaitProblem::solveVariant(const GaitCommand& command, const std::string& key,
                                     const std::vector<DomainGuess>& guess,
                                     const GaitResult* warm, const Eigen::VectorXd& standing_q) {
  Impl& I = *impl_;
  Variant& var = I.variant(key);
  const int nx = var.nlp.nx(), ng = var.nlp.ng();

  casadi::DMDict args;
  const bool use_warm = warm && warm->variant == key && static_cast<int>(warm->x.size()) == nx &&
                        static_cast<int>(warm->lam_g.size()) == ng;
  if (use_warm) {
    std::vector<double> x0 = warm->x;
    var.nlp.clip(x0);
    args["x0"] = x0;
    args["lam_g0"] = warm->lam_g;
    args["lam_x0"] = warm->lam_x;
  } else {
    args["x0"] = I.initialPoint(var, command, guess, standing_q);
  }
  args["lbx"] = var.nlp.lbx();
  args["ubx"] = var.nlp.ubx();
  args["lbg"] = var.nlp.lbg();
  args["ubg"] = var.nlp.ubg();
  args["p"] = std::vector<double>{command.vx, command.vy};

  // Built once per variant and kind of start (cold / re-solve / new command / lifted: their
  // Ipopt options differ); the first instance of a variant generates the derivatives.
  const Start kind = !use_warm                                   ? Start::Cold
                   : warm->status.rfind("lifted", 0) == 0          ? Start::Lifted
                   : warm->command.vx == command.vx &&
                             warm->command.vy == command.vy        ? Start::Resolve
                   : I.opt.warm_mu_init_slower > 0.0 &&
                             std::hypot(command.vx, command.vy) <
                                 std::hypot(warm->command.vx, warm->command.vy)
                                                                   ? Start::Slower
                                                                   : Start::NewCommand;
  const bool guarded = I.guarded(kind);
  auto instance = [&](Start k) -> Function& { return I.instance(var, k); };

  if (I.opt.linear_solver_threads > 0) setBlasThreads(I.opt.linear_solver_threads);

  GaitResult r;
  r.command = command;
  r.variant = key;
  r.two_domain = var.two_domain;
  // One attempt: adds its iterations and times to r, returns the solver's outputs.
  auto attempt = [&](Start k) {
    Function& solver = instance(k);
    if (I.guarded(k)) var.stall_guards[static_cast<int>(k)]->reset();
    const auto t0 = std::chrono::steady_clock::now();
    casadi::DMDict out = solver(args);
    r.solve_time += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const casadi::Dict stats = solver.stats();
    r.status = stats.count("return_status") ? stats.at("return_status").to_string() : "unknown";
    r.success = stats.count("success") && stats.at("success").to_bool();
    r.iterations += stats.count("iter_count") ? static_cast<int>(stats.at("iter_count").to_int()) : 0;
    for (const auto& [name, v] : stats) {
      if (std::getenv("GAITOPT_DEBUG_STATS") && v.is_double())
        std::fprintf(stderr, "stat %s = %g\n", name.c_str(), v.to_double());
      if (name.rfind("t_wall_nlp_", 0) == 0 && v.is_double()) r.eval_time += v.to_double();
    }
    return out;
  };
  casadi::DMDict res = attempt(kind);
  r.derivatives = var.derivatives;
  if (guarded && var.stall_guards[static_cast<int>(kind)]->stalled()) {
    if (std::getenv("GAITOPT_DEBUG_STATS"))
      std::fprintf(stderr, "stall guard: %s %s stopped after %d iterations; retry\n",
                   startName(kind), key.c_str(), r.iterations);
    // The retry's options are the plain new-command start's when their mu agree (the
    // defaults): that instance serves, unguarded.
    res = attempt(I.warmMu(Start::Retry) == I.warmMu(Start::NewCommand) ? Start::NewCommand
                                                                          : Start::Retry);
    r.retried = true;
  }
  r.x = res.at("x").get_elements();
  r.lam_g = res.at("lam_g").get_elements();
  r.lam_x = res.at("lam_x").get_elements();
  const std::vector<double> g = res.at("g").get_elements();
  const auto [viol, name] = var.nlp.worstViolation(r.x, g);
  r.max_violation = viol;
  r.worst_constraint = name;
  r.objective = var.cost_fun(std::vector<DM>{DM(r.x), DM(std::vector<double>{command.vx, command.vy})})[0].scalar();
  r.success = r.success && viol <= 10 * I.opt.tol;

  r.domains.push_back(I.extract(var, 0, r.x));
  if (var.two_domain) {
    r.domains.push_back(I.extract(var, 1, r.x));
  } else {
    const double T0 = r.domains[0].t[r.domains[0].t.size() - 1];
    r.domains.push_back(I.mirrored(r.domains[0], command.vx * T0));
  }
  r.period = r.domains[0].t[r.domains[0].t.size() - 1] + r.domains[1].t[r.domains[1].t.size() - 1];
  return r;
}

}  // namespace hzd
