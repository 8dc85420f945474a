#include "hzd/gait/domain_functions.hpp"

#include <array>

#include "hzd/bezier.hpp"

namespace hzd::gait {

using casadi::Function;
using casadi::Slice;
using casadi::SX;

namespace {

SX column(const SX& m, int c) { return m(Slice(), c); }

/// Outputs y, dy, ddy (dim n_out each) of domain d at (q, v, a).
std::array<SX, 3> outputs(const Context& ctx, const DomainSpec& d, const Variant& var,
                          const SX& q, const SX& v, const SX& a, const SX& alpha, const SX& pth,
                          const SX& tau_t, const SX& T) {
  const int M = ctx.opt.degree;
  SX tau, dtau, ddtau;
  if (!var.statePhase()) {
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

void buildFunctions(const Context& ctx, DomainSpec& d, const Variant& var) {
  const RobotModel& robot = ctx.robot;
  const int nq = robot.nq(), nv = robot.nv(), nu = robot.nu();
  const int n_out = static_cast<int>(d.out_idx.size());
  const int na = n_out * (ctx.opt.degree + 1);
  const Function& kin_s = d.stance_side == 0 ? ctx.kin_right : ctx.kin_left;
  const Function& kin_w = d.stance_side == 0 ? ctx.kin_left : ctx.kin_right;
  const Function& rnea = ctx.rnea;
  const double side = d.stance_side == 0 ? 1.0 : -1.0;  // swing is left of stance: +1
  SX q = SX::sym("q", nq), v = SX::sym("v", nv), a = SX::sym("a", nv);
  SX u = SX::sym("u", nu), lam = SX::sym("lam", 6), alpha = SX::sym("alpha", na);
  SX pth = SX::sym("pth", 2), tau_t = SX::sym("tau", 1), T = SX::sym("T", 1);
  const SX zero = SX::zeros(nv);

  const auto ks = kin_s(std::vector<SX>{q, v, a});
  const auto kw = kin_w(std::vector<SX>{q, v, a});
  const SX tau_id = rnea(std::vector<SX>{q, v, a})[0];
  const SX dyn = tau_id - SX::vertcat({SX::zeros(kBaseDofs), u}) - SX::mtimes(ks[2].T(), lam);
  const auto y = outputs(ctx, d, var, q, v, a, alpha, pth, tau_t, T);
  const double eps = ctx.opt.output_gain;
  const SX ydyn = y[2] + 2.0 * eps * y[1] + eps * eps * y[0];
  const SX zw = kw[0](2);
  const SX sep = side * SX::dot(kw[0] - ks[0], column(ks[1], 1));
  d.node = Function("node", {q, v, a, u, lam, alpha, pth, tau_t, T},
                    {dyn, ks[4], ydyn, zw, sep},
                    {"q", "v", "a", "u", "lam", "alpha", "pth", "tau", "T"},
                    {"dyn", "contact_acc", "output_dyn", "swing_z", "separation"});
  const auto y0 = outputs(ctx, d, var, q, v, zero, alpha, pth, tau_t, T);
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

}  // namespace

DomainSpec makeDomain(const Context& ctx, const Variant& var, int side) {
  DomainSpec d;
  d.stance_side = side;  // domain 0: right stance
  d.stance = side == 0 ? "right" : "left";
  d.swing = side == 0 ? "left" : "right";
  d.stance_sole = side == 0 ? ctx.opt.right_sole : ctx.opt.left_sole;
  d.swing_sole = side == 0 ? ctx.opt.left_sole : ctx.opt.right_sole;
  int skip = -1;
  if (var.statePhase()) skip = ctx.robot.jointIndex(d.stance + "_ankle_pitch");
  for (int j = 0; j < ctx.robot.nu(); ++j)
    if (j != skip) d.out_idx.push_back(j);
  buildFunctions(ctx, d, var);
  return d;
}

}  // namespace hzd::gait
