#include "hzd/gait/lift.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <tuple>

#include "hzd/gait/trajectory.hpp"

namespace hzd::gait {

using casadi::DM;

namespace {

/// Rows of block b of vector `to` as signed rows of block a of `from`: to[b_i] ==
/// sign_i * from[a_{idx_i}] (matched by value at a generic point). False if no match.
bool matchRows(const std::vector<double>& from, const NlpBuilder::Block& a,
               const std::vector<double>& to, const NlpBuilder::Block& b, std::vector<int>& idx,
               std::vector<double>& sign) {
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

std::logic_error noMatch(const std::string& what) {
  return std::logic_error("twoDomainStart: no mirror correspondence for " + what);
}

}  // namespace

GaitResult liftToTwoDomains(const Context& ctx, const VariantModel& v1, const VariantModel& v2,
                            const GaitResult& r1) {
  const double vx = r1.command.vx;
  // The primal point: domain 0 as solved, domain 1 its mirror image.
  auto lift = [&](const std::vector<double>& x1, bool place) {
    std::vector<double> x2(v2.nlp.nx(), 0.0);
    DomainTrajectory d0 = extract(ctx, v1, 0, x1);
    const double T0 = d0.t[d0.t.size() - 1];
    DomainTrajectory d1 = mirrored(ctx, d0, place ? vx * T0 : 0.0);
    if (place) {  // the two-domain anchor: the first stance sole at y = 0
      const Eigen::VectorXd q0 = d0.q.row(0).transpose();
      const std::vector<double> qv(q0.data(), q0.data() + q0.size());
      const double ys = v2.domains[0].anchor(std::vector<DM>{DM(qv)})[0].get_elements()[1];
      for (DomainTrajectory* d : {&d0, &d1}) {
        d->q.col(1).array() -= ys;
        if (d->q_mid.size()) d->q_mid.col(1).array() -= ys;
      }
    }
    setDomain(ctx, v2, 0, d0, x2);
    setDomain(ctx, v2, 1, d1, x2);
    return x2;
  };
  GaitResult out;
  out.variant = v2.key;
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
  const Eigen::MatrixXd S = ctx.mirror.stateMatrix();
  out.lam_g.assign(v2.nlp.ng(), 0.0);
  std::vector<int> idx;
  std::vector<double> sg;
  for (const auto& b : v2.nlp.constraintBlocks()) {
    const char last = b.name.back();
    if (last == '0' || last == '1') {
      const std::string base = b.name.substr(0, b.name.size() - 1) + "0";
      if (!c1.count(base)) throw noMatch(b.name);
      const auto& a = c1.at(base);
      if (last == '0') {
        if (a.size() != b.size()) throw noMatch(b.name);
        for (int i = 0; i < b.size(); ++i) out.lam_g[b.offset + i] = 0.5 * r1.lam_g[a.offset + i];
      } else {
        if (!matchRows(g1r, a, g2r, b, idx, sg)) throw noMatch(b.name);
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
      throw noMatch(b.name);
    }
  }
  out.lam_x.assign(v2.nlp.nx(), 0.0);
  for (const auto& [name, b] : v2.nlp.variableBlocks()) {
    const std::string base = name.substr(0, name.size() - 1) + "0";
    const auto& a = v1.nlp.variableBlocks().at(base);
    if (name.back() == '0') {
      for (int i = 0; i < b.size(); ++i) out.lam_x[b.offset + i] = 0.5 * r1.lam_x[a.offset + i];
    } else {
      if (!matchRows(x1r, a, x2r, b, idx, sg)) throw noMatch(name);
      for (int i = 0; i < b.size(); ++i)
        out.lam_x[b.offset + i] = 0.5 * sg[i] * r1.lam_x[a.offset + idx[i]];
    }
  }
  out.domains = {extract(ctx, v2, 0, out.x), extract(ctx, v2, 1, out.x)};
  out.period = r1.period;
  const std::vector<double> g2 = v2.g_fun(std::vector<DM>{DM(out.x), p})[0].get_elements();
  std::tie(out.max_violation, out.worst_constraint) = v2.nlp.worstViolation(out.x, g2);
  out.objective = v2.cost_fun(std::vector<DM>{DM(out.x), p})[0].scalar();
  out.success = r1.success;
  out.status = "lifted from " + r1.variant.str();
  out.start = StartKind::Lifted;
  out.lifted = true;
  return out;
}

}  // namespace hzd::gait
