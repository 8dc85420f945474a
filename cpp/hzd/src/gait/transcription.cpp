// The transcription of a variant: variables, node constraints, collocation defects,
// boundary conditions of each domain, the cycle, and the objective.
#include "hzd/gait/transcription.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace hzd::gait {

using casadi::DM;
using casadi::Function;
using casadi::MX;
using casadi::Slice;

namespace {

/// Row vector (1 x n) of doubles.
DM row(const std::vector<double>& v) { return DM(v).T(); }

/// Variable bounds and scales shared by all domains (per row; dims nq, nv, nu, 6).
struct Bounds {
  Eigen::VectorXd qlb, qub, vlb, vub, ones_q, alb, aub, ascale, ulim;
  Eigen::VectorXd llb, lub, lsc;  ///< stance wrench
  Eigen::VectorXd Llb, Lub, Lsc;  ///< impulse
};

/// Index of joint `name` among the nu joints, or -1.
int jointIndex(const RobotModel& robot, const std::string& name) {
  for (int i = 0; i < robot.nu(); ++i)
    if (robot.joint_names[i] == name) return i;
  return -1;
}

constexpr double kDeg = M_PI / 180.0;

/// The human style's posture windows (FormulationOptions, degrees), intersected with the
/// bounds of every node: pelvis orientation (base yaw, pitch, roll), torso, hip yaw and
/// arm joints. Roll and yaw windows [lo, hi] of the left side are [-hi, -lo] on the right.
void humanPosture(const Context& ctx, Bounds& b) {
  const FormulationOptions& o = ctx.opt;
  auto clampRow = [&](int row, double lo, double hi) {
    b.qlb[row] = std::max(b.qlb[row], lo);
    b.qub[row] = std::min(b.qub[row], hi);
    if (b.qlb[row] > b.qub[row])  // a joint limit outside the window: keep the limit's nearest value
      b.qlb[row] = b.qub[row] = (b.qlb[row] > hi ? b.qlb[row] : b.qub[row]);
  };
  clampRow(3, -o.pelvis_yaw_max * kDeg, o.pelvis_yaw_max * kDeg);
  clampRow(4, -o.pelvis_pitch_max * kDeg, o.pelvis_pitch_max * kDeg);
  clampRow(5, -o.pelvis_roll_max * kDeg, o.pelvis_roll_max * kDeg);
  auto joint = [&](const std::string& name, double lo, double hi) {
    const int i = jointIndex(ctx.robot, name);
    if (i >= 0) clampRow(kBaseDofs + i, lo * kDeg, hi * kDeg);
  };
  joint("torso_roll", -o.torso_roll_max, o.torso_roll_max);
  joint("torso_yaw", -o.torso_yaw_max, o.torso_yaw_max);
  joint("torso_pitch", -o.torso_pitch_max, o.torso_pitch_max);
  for (const auto& [side, sg] : {std::pair<std::string, double>{"left", 1.0}, {"right", -1.0}}) {
    joint(side + "_hip_yaw", -o.hip_yaw_max, o.hip_yaw_max);
    joint(side + "_shoulder_yaw", -o.shoulder_yaw_max, o.shoulder_yaw_max);
    // abduction: left roll > 0, right roll < 0
    if (sg > 0) joint(side + "_shoulder_roll", 0.0, o.shoulder_abduction_max);
    else joint(side + "_shoulder_roll", -o.shoulder_abduction_max, 0.0);
    joint(side + "_elbow_pitch", -o.elbow_flexion_max, 0.0);  // flexion: elbow pitch < 0
  }
}

Bounds variableBounds(const Context& ctx) {
  const RobotModel& robot = ctx.robot;
  const int nq = robot.nq(), nv = robot.nv();
  const double mg = ctx.mg();
  Bounds b;
  b.qlb.resize(nq);
  b.qub.resize(nq);
  b.vub.resize(nv);
  b.qlb << -5, -5, 0.3, -1.0, -0.6, -0.6, robot.positionLower();
  b.qub << 5, 5, 1.5, 1.0, 0.6, 0.6, robot.positionUpper();
  b.vub << 5, 5, 5, 6, 6, 6, robot.velocityLimit();
  b.vlb = -b.vub;
  b.ones_q = Eigen::VectorXd::Ones(nq);
  b.alb = Eigen::VectorXd::Constant(nv, -800);
  b.aub = -b.alb;
  b.ascale = Eigen::VectorXd::Constant(nv, 10.0);
  b.ulim = robot.effortLimit();
  b.llb.resize(6);
  b.lub.resize(6);
  b.lsc.resize(6);
  b.llb << -3 * mg, -3 * mg, ctx.opt.min_normal_force, -600, -600, -600;
  b.lub << 3 * mg, 3 * mg, 5 * mg, 600, 600, 600;
  b.lsc << mg, mg, mg, 100, 100, 100;
  b.Llb.resize(6);
  b.Lub.resize(6);
  b.Lsc = Eigen::VectorXd::Constant(6, 10.0);
  b.Llb << -100, -100, 0, -40, -40, -40;
  b.Lub << 100, 100, 200, 40, 40, 40;
  if (ctx.opt.human()) humanPosture(ctx, b);
  return b;
}

/// The decision variables of one domain (unscaled MX), and its mesh.
struct DomainVars {
  MX T, Q, V, A, U, L, alpha, pth, VP, Lam;
  MX h;  ///< interval lengths T (s_{k+1} - s_k), 1 x (N-1)
  std::vector<double> tau_nodes, tau_mid;  ///< s_k (dim N) and interval mid-points (N-1)
};

/// The parts of the objective summed over the domains.
struct CostTerms {
  MX cost = 0, reg = 0, width = 0, arms = 0;
};

/// Builds one VariantModel; one method per group of blocks, called in the order of x and g.
class Transcriber {
 public:
  Transcriber(const Context& ctx, VariantModel& m)
      : ctx_(ctx), opt_(ctx.opt), m_(m), nlp_(m.nlp), b_(variableBounds(ctx)),
        N_(ctx.opt.nodes), mg_(ctx.mg()), p_(MX::sym("command", 2)) {}

  void run() {
    const int D = m_.key.twoDomain() ? 2 : 1;
    std::vector<DomainVars> vars(D);
    CostTerms terms;
    for (int di = 0; di < D; ++di) {
      DomainSpec d = makeDomain(ctx_, m_.key, di);
      const std::string s = std::to_string(di);
      vars[di] = addVariables(d, s);
      DomainVars& w = vars[di];
      const auto out = addNodeConstraints(d, w, s, w.Q, w.V, w.A, w.U, w.L, w.tau_nodes, true);
      // Step width at touchdown (the lateral sole distance of the last node).
      terms.width += MX::sq((out[4](0, N_ - 1) - opt_.step_width) / 0.1);
      // Mid-step clearance of the swing sole.
      nlp_.constraint("clearance" + s, out[3](0, (N_ - 1) / 2), opt_.clearance, casadi::inf, 0.1);
      if (opt_.human()) {
        addHumanStep(d, w, s, out);
        terms.arms += armSwing(w);
      }
      addCollocation(d, w, s, terms);
      addBoundary(d, w, s);
      m_.domains.push_back(std::move(d));
    }
    addCycle(vars);
    setObjective(vars, terms);
  }

 private:
  DomainVars addVariables(const DomainSpec& d, const std::string& s) {
    const RobotModel& robot = ctx_.robot;
    const int nq = robot.nq(), nv = robot.nv(), nu = robot.nu(), M = opt_.degree;
    const int n_out = static_cast<int>(d.out_idx.size());
    DomainVars w;
    // [min_step_time, max_step_time]; the human style's walk-ratio window depends on the
    // command and is applied per solve (GaitProblem::solveVariant, stepTimeBounds).
    w.T = nlp_.variable("T" + s, 1, 1, Eigen::VectorXd::Constant(1, opt_.min_step_time),
                        Eigen::VectorXd::Constant(1, opt_.max_step_time), Eigen::VectorXd::Ones(1));
    w.Q = nlp_.variable("q" + s, nq, N_, b_.qlb, b_.qub, b_.ones_q);
    w.V = nlp_.variable("v" + s, nv, N_, b_.vlb, b_.vub, b_.ones_q);
    w.A = nlp_.variable("a" + s, nv, N_, b_.alb, b_.aub, b_.ascale);
    w.U = nlp_.variable("u" + s, nu, N_, -b_.ulim, b_.ulim, b_.ulim);
    w.L = nlp_.variable("lam" + s, 6, N_, b_.llb, b_.lub, b_.lsc);
    Eigen::VectorXd bl(n_out * (M + 1)), bu(n_out * (M + 1));
    for (int i = 0; i < n_out; ++i) {
      // the node bounds of the joint (its limits, or the human style's window)
      const double lo = b_.qlb[kBaseDofs + d.out_idx[i]], hi = b_.qub[kBaseDofs + d.out_idx[i]];
      const double wd = opt_.bezier_bound_margin * (hi - lo);
      bl.segment(i * (M + 1), M + 1).setConstant(lo - wd);
      bu.segment(i * (M + 1), M + 1).setConstant(hi + wd);
    }
    w.alpha = nlp_.variable("alpha" + s, n_out * (M + 1), 1, bl, bu,
                            Eigen::VectorXd::Ones(n_out * (M + 1)));
    w.pth = MX::zeros(2);
    if (m_.key.statePhase())
      w.pth = nlp_.variable("phase" + s, 2, 1, Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1),
                            Eigen::Vector2d::Ones());
    w.VP = nlp_.variable("vplus" + s, nv, 1, 1.5 * b_.vlb, 1.5 * b_.vub, b_.ones_q);
    w.Lam = nlp_.variable("impulse" + s, 6, 1, b_.Llb, b_.Lub, b_.Lsc);
    // Interval lengths h_k = T (s_{k+1} - s_k) as a 1 x (N-1) row.
    w.tau_nodes = opt_.meshFractions();
    std::vector<double> ds(N_ - 1);
    w.tau_mid.resize(N_ - 1);
    for (int k = 0; k < N_ - 1; ++k) {
      ds[k] = w.tau_nodes[k + 1] - w.tau_nodes[k];
      w.tau_mid[k] = 0.5 * (w.tau_nodes[k] + w.tau_nodes[k + 1]);
    }
    w.h = w.T * MX(row(ds));
    return w;
  }

  /// Human style, per step: swing knee flexion at the node nearest 40 % of the step, and
  /// the step width at touchdown of a one-step (vy = 0) gait.
  void addHumanStep(const DomainSpec& d, const DomainVars& w, const std::string& s,
                    const std::vector<MX>& out) {
    const int knee = jointIndex(ctx_.robot, std::string(d.stance_side == 0 ? "left" : "right") + "_knee_pitch");
    if (knee >= 0 && opt_.swing_knee_min > 0.0) {
      int k = 0;
      for (int j = 1; j < N_; ++j)
        if (std::abs(w.tau_nodes[j] - 0.4) < std::abs(w.tau_nodes[k] - 0.4)) k = j;
      nlp_.constraint("swing_knee" + s, w.Q(kBaseDofs + knee, k), opt_.swing_knee_min * kDeg,
                      casadi::inf);
    }
    if (!m_.key.twoDomain() && opt_.step_width_max > 0.0)
      nlp_.constraint("step_width" + s, out[4](0, N_ - 1), -casadi::inf, opt_.step_width_max, 0.1);
  }

  /// Human style: int over the step of sum over sides ((sp + g (hp - hp') / 2) / 0.1)^2
  /// (trapezoid on the nodes; 0 if the robot lacks the joints).
  MX armSwing(const DomainVars& w) const {
    const RobotModel& r = ctx_.robot;
    MX e2 = MX::zeros(1, N_);
    bool any = false;
    for (const auto& [side, other] : {std::pair<std::string, std::string>{"left", "right"}, {"right", "left"}}) {
      const int sp = jointIndex(r, side + "_shoulder_pitch"), hp = jointIndex(r, side + "_hip_pitch"),
                ho = jointIndex(r, other + "_hip_pitch");
      if (sp < 0 || hp < 0 || ho < 0) continue;
      const MX e = (w.Q(kBaseDofs + sp, Slice()) +
                    opt_.arm_swing_gain * (w.Q(kBaseDofs + hp, Slice()) - w.Q(kBaseDofs + ho, Slice())) / 2) / 0.1;
      e2 = e2 + e * e;
      any = true;
    }
    if (!any || N_ < 2) return MX(0.0);
    return MX::sum2(w.h * (e2(0, Slice(0, N_ - 1)) + e2(0, Slice(1, N_)))) / 2;
  }

  /// The node constraints at K points (the nodes, or the Hermite-Simpson mid-points):
  /// dynamics, contact, output dynamics, swing height, separation, friction, CoP, yaw.
  std::vector<MX> addNodeConstraints(const DomainSpec& d, const DomainVars& w,
                                     const std::string& tag, const MX& Qx, const MX& Vx,
                                     const MX& Ax, const MX& Ux, const MX& Lx,
                                     const std::vector<double>& taus, bool last_is_touchdown) {
    const int K = static_cast<int>(taus.size());
    const Function F = d.node.map(K, "serial");
    const std::vector<MX> in{Qx, Vx, Ax, Ux, Lx, MX::repmat(w.alpha, 1, K),
                             MX::repmat(w.pth, 1, K), MX(row(taus)), MX::repmat(w.T, 1, K)};
    const auto out = F(in);
    m_.node_calls.push_back(NodeCall{d.node, MX::vertcat(in), out, K});
    nlp_.equality("dynamics" + tag, out[0], 100.0);
    nlp_.equality("contact_acceleration" + tag, out[1], 10.0);
    nlp_.equality("output_dynamics" + tag, out[2], ctx_.eps2());
    const int Kz = last_is_touchdown ? K - 1 : K;
    nlp_.constraint("swing_height" + tag, out[3](Slice(), Slice(0, Kz)), 0.0, casadi::inf);
    nlp_.constraint("foot_separation" + tag, out[4], opt_.foot_separation, casadi::inf, 0.1);
    // Friction pyramid, centre of pressure in the sole, yaw friction torque: <= 0.
    const double mu = opt_.mu;
    const MX fx = Lx(0, Slice()), fy = Lx(1, Slice()), fz = Lx(2, Slice());
    const MX mx = Lx(3, Slice()), my = Lx(4, Slice()), mz = Lx(5, Slice());
    nlp_.constraint("friction" + tag,
                    MX::vertcat({fx - mu * fz, -fx - mu * fz, fy - mu * fz, -fy - mu * fz}),
                    -casadi::inf, 0.0, mg_);
    nlp_.constraint("center_of_pressure" + tag,
                    MX::vertcat({mx - opt_.sole_half_width * fz, -mx - opt_.sole_half_width * fz,
                                 my - opt_.sole_half_length * fz, -my - opt_.sole_half_length * fz}),
                    -casadi::inf, 0.0, 0.1 * mg_);
    nlp_.constraint("yaw_friction" + tag,
                    MX::vertcat({mz - opt_.yaw_friction * fz, -mz - opt_.yaw_friction * fz}),
                    -casadi::inf, 0.0, 0.1 * mg_);
    return out;
  }

  /// The held stance sole, the collocation defects (joints only) and the running costs.
  void addCollocation(const DomainSpec& d, const DomainVars& w, const std::string& s,
                      CostTerms& terms) {
    const int nq = ctx_.robot.nq(), nv = ctx_.robot.nv(), nu = ctx_.robot.nu();
    const Slice a0(0, N_ - 1), a1(1, N_);
    const MX Qk = w.Q(Slice(), a0), Qk1 = w.Q(Slice(), a1);
    const MX Vk = w.V(Slice(), a0), Vk1 = w.V(Slice(), a1);
    const MX Ak = w.A(Slice(), a0), Ak1 = w.A(Slice(), a1);
    const MX Uk = w.U(Slice(), a0), Uk1 = w.U(Slice(), a1);
    auto H = [&](int rows) { return MX::repmat(w.h, rows, 1); };
    const MX& h = w.h;

    // The base (first 6 coordinates) follows from the joints and the stance sole held
    // fixed: pose and velocity at every node (exact, no drift), acceleration through
    // the contact_acceleration rows; the collocation defects act on the joints only.
    const Slice J(kBaseDofs, nq);
    if (N_ > 1) {
      const Slice rest(1, N_);
      const Function Hold = d.stance_hold.map(N_ - 1, "serial");
      const std::vector<MX> hold_in{w.Q(Slice(), rest), w.V(Slice(), rest),
                                    MX::repmat(w.Q(Slice(), 0), 1, N_ - 1)};
      const auto hold = Hold(hold_in);
      // A node call too: its derivatives come from kernels (the stance kinematics at every
      // node were most of the rest of the NLP that Ipopt's derivatives are made from).
      m_.node_calls.push_back(NodeCall{d.stance_hold, MX::vertcat(hold_in), hold, N_ - 1});
      nlp_.equality("stance_pose" + s, hold[0], 0.001);
      nlp_.equality("stance_velocity" + s, hold[1], 0.01);
    }
    if (opt_.collocation == Collocation::Trapezoidal) {
      const int nj = nq - kBaseDofs;
      nlp_.equality("defect_q" + s, Qk1(J, Slice()) - Qk(J, Slice()) - H(nj) / 2 * (Vk(J, Slice()) + Vk1(J, Slice())), 0.01);
      nlp_.equality("defect_v" + s, Vk1(J, Slice()) - Vk(J, Slice()) - H(nj) / 2 * (Ak(J, Slice()) + Ak1(J, Slice())), 0.1);
      terms.cost += MX::sum2(h * (MX::sum1(Uk * Uk) + MX::sum1(Uk1 * Uk1))) / 2;
      terms.reg += MX::sum2(h * (MX::sum1(Ak * Ak) + MX::sum1(Ak1 * Ak1))) / 200.0;
    } else {
      MX Am = nlp_.variable("a_mid" + s, nv, N_ - 1, b_.alb, b_.aub, b_.ascale);
      MX Um = nlp_.variable("u_mid" + s, nu, N_ - 1, -b_.ulim, b_.ulim, b_.ulim);
      MX Lm = nlp_.variable("lam_mid" + s, 6, N_ - 1, b_.llb, b_.lub, b_.lsc);
      const MX Qm = (Qk + Qk1) / 2 + H(nq) / 8 * (Vk - Vk1);
      const MX Vm = (Vk + Vk1) / 2 + H(nv) / 8 * (Ak - Ak1);
      const MX dq = Qk1 - Qk - H(nq) / 6 * (Vk + 4 * Vm + Vk1);
      const MX dv = Vk1 - Vk - H(nv) / 6 * (Ak + 4 * Am + Ak1);
      nlp_.equality("defect_q" + s, dq(J, Slice()), 0.01);
      nlp_.equality("defect_v" + s, dv(J, Slice()), 0.1);
      addNodeConstraints(d, w, "_mid" + s, Qm, Vm, Am, Um, Lm, w.tau_mid, false);
      terms.cost += MX::sum2(h * (MX::sum1(Uk * Uk) + 4 * MX::sum1(Um * Um) + MX::sum1(Uk1 * Uk1))) / 6;
      terms.reg += MX::sum2(h * (MX::sum1(Ak * Ak) + 4 * MX::sum1(Am * Am) + MX::sum1(Ak1 * Ak1))) / 600.0;
    }
  }

  /// Outputs at the domain start, the phase range, touchdown and the impact ending it.
  void addBoundary(const DomainSpec& d, const DomainVars& w, const std::string& s) {
    const MX q0 = w.Q(Slice(), 0), qN = w.Q(Slice(), N_ - 1), vN = w.V(Slice(), N_ - 1);
    // Virtual constraints hold at the domain start (output dynamics keep them).
    nlp_.equality("outputs_start" + s,
                  d.first(std::vector<MX>{q0, w.V(Slice(), 0), w.alpha, w.pth, MX(0.0), w.T})[0]);
    if (m_.key.statePhase()) {
      const MX th0 = d.phase(std::vector<MX>{q0})[0];
      const MX th1 = d.phase(std::vector<MX>{qN})[0];
      nlp_.equality("phase_start" + s, th0 - w.pth(0));
      nlp_.equality("phase_end" + s, th1 - w.pth(1));
      const double dir = m_.key.direction > 0 ? 1.0 : -1.0;
      nlp_.constraint("phase_progress" + s, dir * (w.pth(1) - w.pth(0)), 0.02, casadi::inf);
    }
    const auto gd = d.guard(std::vector<MX>{qN, vN});
    nlp_.equality("touchdown" + s, gd[0]);
    nlp_.constraint("touchdown_velocity" + s, gd[1], -casadi::inf, 0.0);
    const auto im = d.impact(std::vector<MX>{qN, vN, w.VP, w.Lam});
    nlp_.equality("impact" + s, im[0], 10.0);
    nlp_.equality("impact_contact" + s, im[1]);
    nlp_.constraint("liftoff" + s, im[2], 0.0, casadi::inf);
    const double mu = opt_.mu;
    const MX& Lam = w.Lam;
    nlp_.constraint("impulse_friction" + s,
                    MX::vertcat({Lam(0) - mu * Lam(2), -Lam(0) - mu * Lam(2),
                                 Lam(1) - mu * Lam(2), -Lam(1) - mu * Lam(2)}),
                    -casadi::inf, 0.0, 10.0);
  }

  /// Cycle duration (two steps).
  MX cycleTime(const std::vector<DomainVars>& w) const {
    return w.size() == 2 ? w[0].T + w[1].T : 2 * w[0].T;
  }

  /// Continuity, periodicity with the commanded displacement, anchor.
  void addCycle(const std::vector<DomainVars>& w) {
    const int nq = ctx_.robot.nq();
    const MX Tc = cycleTime(w);
    if (w.size() == 2) {
      nlp_.equality("continuity_q", w[1].Q(Slice(), 0) - w[0].Q(Slice(), N_ - 1));
      nlp_.equality("continuity_v", w[1].V(Slice(), 0) - w[0].VP);
      const MX shift = MX::vertcat({p_(0) * Tc, p_(1) * Tc, MX::zeros(nq - 2)});
      nlp_.equality("periodic_q", w[0].Q(Slice(), 0) - (w[1].Q(Slice(), N_ - 1) - shift));
      nlp_.equality("periodic_v", w[0].V(Slice(), 0) - w[1].VP);
      nlp_.equality("anchor", m_.domains[0].anchor(std::vector<MX>{w[0].Q(Slice(), 0)})[0]);
    } else {
      const Eigen::MatrixXd Se = ctx_.mirror.stateMatrix();
      const DM S = DM(std::vector<double>(Se.data(), Se.data() + nq * nq));
      const MX Sm = MX::reshape(MX(S), nq, nq);
      const MX shift = MX::vertcat({p_(0) * w[0].T, MX::zeros(nq - 1)});
      nlp_.equality("periodic_q", w[0].Q(Slice(), 0) - (MX::mtimes(Sm, w[0].Q(Slice(), N_ - 1)) - shift));
      nlp_.equality("periodic_v", w[0].V(Slice(), 0) - MX::mtimes(Sm, w[0].VP));
      const MX an = m_.domains[0].anchor(std::vector<MX>{w[0].Q(Slice(), 0)})[0];
      nlp_.equality("anchor", MX::vertcat({an(0), an(2)}));
    }
  }

  void setObjective(const std::vector<DomainVars>& w, CostTerms t) {
    const int nv = ctx_.robot.nv(), nu = ctx_.robot.nu();
    const double cost_scale = nu * std::pow(0.1 * mg_, 2);
    MX J = t.cost / cost_scale;
    if (!m_.key.twoDomain()) {  // the mirrored step costs the same
      J = 2 * J;
      t.reg = 2 * t.reg;
      t.width = 2 * t.width;
      t.arms = 2 * t.arms;
    }
    if (opt_.normalize_by_distance) {
      const MX dist = MX::sqrt(p_(0) * p_(0) + p_(1) * p_(1)) * cycleTime(w);
      J = J / MX::fmax(dist, 0.05);
    }
    MX f = J + opt_.reg_acceleration * t.reg / nv;
    if (opt_.step_width_weight > 0.0) f = f + opt_.step_width_weight * t.width;
    if (opt_.human() && opt_.arm_swing_weight > 0.0) f = f + opt_.arm_swing_weight * t.arms;
    m_.problem = {{"x", nlp_.x()}, {"p", p_}, {"f", f}, {"g", nlp_.g()}};
    m_.g_fun = Function("g", {nlp_.x(), p_}, {nlp_.g()});
    m_.cost_fun = Function("cost", {nlp_.x(), p_}, {J});
  }

  const Context& ctx_;
  const GaitOptions& opt_;
  VariantModel& m_;
  NlpBuilder& nlp_;
  const Bounds b_;
  const int N_;
  const double mg_;
  const MX p_;  ///< the command (vx, vy)
};

}  // namespace

std::unique_ptr<VariantModel> transcribe(const Context& ctx, const Variant& key) {
  auto m = std::make_unique<VariantModel>();
  m->key = key;
  Transcriber(ctx, *m).run();
  return m;  // the Ipopt instances are created at the first solve (ipopt_instances.hpp)
}

}  // namespace hzd::gait
