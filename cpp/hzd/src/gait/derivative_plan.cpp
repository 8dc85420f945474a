#include "hzd/gait/derivative_plan.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "hzd/node_kernels.hpp"

namespace hzd::gait {

using casadi::DM;
using casadi::Function;
using casadi::MX;
using casadi::Slice;
using casadi::SX;

std::vector<Function> nodeFunctions(const VariantModel& m) {
  std::vector<Function> out;
  for (const auto& c : m.node_calls) {
    bool seen = false;
    for (const auto& f : out) seen = seen || f.get() == c.node.get();
    if (!seen) out.push_back(c.node);
  }
  return out;
}

namespace {

std::unique_ptr<SplitPlan> makeSplitPlan(const VariantModel& var) {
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
  const std::string name = var.key.functionName("split");
  plan->rest_jac = rest.factory(name + "_rest_jac_g", {"x", "p"}, {"g", "jac:g:x"});
  plan->rest_hess = rest.factory(name + "_rest_hess_l", {"x", "p", "lam:f", "lam:g"},
                                 {"triu:hess:gamma:x:x"}, {{"gamma", {"f", "g"}}});
  return plan;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

const SplitPlan* splitPlan(const VariantModel& m, VariantDerivatives& d) {
  if (!d.plan_done) {
    d.plan_done = true;
    d.plan = makeSplitPlan(m);
  }
  return d.plan.get();
}

void expand(const VariantModel& m, VariantDerivatives& d) {
  if (!d.expanded.empty()) return;
  const auto te = std::chrono::steady_clock::now();
  const Function e = Function("nlp", {m.problem.at("x"), m.problem.at("p")},
                              {m.problem.at("f"), m.problem.at("g")}).expand();
  const SX xs = SX::sym("x", m.nlp.nx()), ps = SX::sym("p", 2);
  const std::vector<SX> fg = e(std::vector<SX>{xs, ps});
  d.expanded = {{"x", xs}, {"p", ps}, {"f", fg[0]}, {"g", fg[1]}};
  if (std::getenv("GAITOPT_DEBUG_STATS"))
    std::fprintf(stderr, "expand %s: %.2f s\n", m.key.str().c_str(), secondsSince(te));
}

void chooseBackend(const GaitOptions& opt, const VariantModel& var, VariantDerivatives& d) {
  d.backend = "vm";
  const std::string& mode = opt.derivatives;
  if (mode == "vm") return;
  const auto t0 = std::chrono::steady_clock::now();
  const SplitPlan* plan = splitPlan(var, d);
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
    if (kern[b.node].ny != b.ny) throw std::logic_error("derivatives: kernel and node outputs differ");
    blocks.push_back(NodeBlock{kern[b.node], b.K, b.z_off, b.y_off});
  }
  // The Jacobian pattern of the whole graph (cheap: sparsity propagation, no derivatives).
  const casadi::Sparsity mask = SX::jacobian_sparsity(d.expanded.at("g"), d.expanded.at("x"));
  auto split = std::make_unique<SplitDerivatives>(var.key.functionName("split"), plan->zfun,
                                                  plan->A, plan->B, std::move(blocks),
                                                  plan->rest_jac, plan->rest_hess, mask);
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
    throw std::logic_error("derivatives: split constraints differ from the NLP's by " + std::to_string(err));
  d.backend = split->compiled() ? "compiled" : "vm-split";
  d.split = std::move(split);
  d.jac_g = d.split->jacobian();
  d.hess_l = d.split->hessian();
  if (std::getenv("GAITOPT_DEBUG_STATS"))
    std::fprintf(stderr, "split derivatives %s (%s): %.2f s, rest jac %lld / hess %lld instructions\n",
                 var.key.str().c_str(), d.backend.c_str(), secondsSince(t0),
                 static_cast<long long>(plan->rest_jac.n_instructions()),
                 static_cast<long long>(plan->rest_hess.n_instructions()));
}

}  // namespace hzd::gait
