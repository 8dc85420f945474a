#include "hzd/gait/ipopt_instances.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include <dlfcn.h>

namespace hzd::gait {

using casadi::Function;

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

const char* instancePrefix(StartKind k) {
  static const char* names[kStartKinds] = {"gait", "gait_warm", "gait_cont", "gait_lifted",
                                           "gait_slower", "gait_retry"};
  return names[static_cast<int>(k)];
}

/// Initial barrier of a re-solve (a warm start at the point's own command): it starts at the
/// optimum, and the barrier's bias is what moves it. Measured: from 1e-7 the objective rose by
/// 2e-4 (relative) in 3 iterations; from 1e-9 by 1.5e-6 in 1 ((0.25, 0), N = 12), and 5
/// iterations at (0.5, 0.1) from its library cell (the adaptive oracle from 1e-4: 20).
constexpr double kResolveMu = 1e-9;

double warmMu(const GaitOptions& opt, StartKind kind) {
  if (kind == StartKind::Retry) return opt.warm_retry_mu_init;
  if (kind == StartKind::Resolve) return std::min(opt.warm_mu_init, kResolveMu);
  if (kind == StartKind::Slower && opt.warm_mu_init_slower > 0.0) return opt.warm_mu_init_slower;
  return opt.warm_mu_init;
}

bool guarded(const GaitOptions& opt, StartKind kind) {
  return (kind == StartKind::NewCommand || kind == StartKind::Slower || kind == StartKind::Resolve) &&
         warmMu(opt, kind) < opt.warm_retry_mu_init;
}

casadi::Dict ipoptOptions(const GaitOptions& opt, StartKind kind) {
  const bool warm = kind != StartKind::Cold;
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
  // No multipliers of the parameters (the command), and so no "nlp_grad" function: the
  // Lagrangian's gradient, made by reverse mode over the whole expanded NLP, was 17 % of a
  // first solve's CPU time ((0.5, 0.1), perf). lam_g and lam_x still come from Ipopt.
  o["calc_lam_p"] = false;
  o["no_nlp_grad"] = true;
  // The MX graph (mapped SX node functions) is expanded into one SX graph before (see
  // VariantDerivatives::expanded): exact sparsity and a much faster Hessian than MX's
  // nested derivative calls.
  if (warm) {
    o["ipopt.warm_start_init_point"] = "yes";
    o["ipopt.warm_start_bound_push"] = 1e-6;
    o["ipopt.warm_start_mult_bound_push"] = 1e-6;
    o["ipopt.mu_init"] = 1e-4;
  }
  // A re-solve from a converged point of the same command (a library cell's primal-dual
  // point) takes the monotone strategy too, from kResolveMu: with the adaptive oracle from
  // mu 1e-4 it wandered off the optimum and took 20 iterations back ((0.5, 0.1), N = 16).
  if (kind == StartKind::NewCommand || kind == StartKind::Slower || kind == StartKind::Retry ||
      kind == StartKind::Resolve) {
    o["ipopt.mu_strategy"] = opt.warm_mu_strategy;
    o["ipopt.mu_init"] = warmMu(opt, kind);
    if (opt.warm_watchdog_trigger > 0)
      o["ipopt.watchdog_shortened_iter_trigger"] = static_cast<casadi_int>(opt.warm_watchdog_trigger);
    if (opt.warm_watchdog_trials > 0)
      o["ipopt.watchdog_trial_iter_max"] = static_cast<casadi_int>(opt.warm_watchdog_trials);
  }
  if (kind == StartKind::Lifted) {  // measured: 25-26 instead of 35-43 iterations (2d state phase, N = 16)
    for (const char* k : {"warm_start_bound_push", "warm_start_bound_frac",
                          "warm_start_slack_bound_push", "warm_start_slack_bound_frac",
                          "warm_start_mult_bound_push"})
      o[std::string("ipopt.") + k] = 1e-9;
  }
  // Developer knob: GAITOPT_IPOPT="name=value,name=value" adds (overrides) Ipopt options.
  if (const char* extra = std::getenv("GAITOPT_IPOPT"))
    for (const auto& [name, value] : parseIpoptOverrides(extra)) o[name] = value;
  return o;
}

Function& instance(const GaitOptions& opt, const VariantModel& m, VariantDerivatives& d,
                   VariantData& data, StartKind k) {
  const Variant& key = m.key;
  const int nx = m.nlp.nx(), ng = m.nlp.ng();
  Function& solver = data.solvers[static_cast<int>(k)];
  if (!solver.is_null()) return solver;
  expand(m, d);
  const auto tb = std::chrono::steady_clock::now();
  casadi::Dict o = ipoptOptions(opt, k);
  if (d.backend.empty()) chooseBackend(opt, m, d);
  // Derivatives already made (by another instance, or assembled from kernels) are shared.
  if (!d.grad_f.is_null()) o["grad_f"] = d.grad_f;
  if (!d.jac_g.is_null()) o["jac_g"] = d.jac_g;
  if (!d.hess_l.is_null()) o["hess_lag"] = d.hess_l;
  if (guarded(opt, k)) {
    auto& guard = data.stall_guards[static_cast<int>(k)];
    guard = std::make_unique<StallGuard>(key.functionName(std::string("stall_") + instancePrefix(k)),
                                         nx, ng, 2, m.nlp.lbg(), m.nlp.ubg(), 10.0 * opt.tol,
                                         opt.warm_stall_change);
    o["iteration_callback"] = *guard;
  }
  solver = casadi::nlpsol(key.functionName(instancePrefix(k)), "ipopt", d.expanded, o);
  if (d.grad_f.is_null()) d.grad_f = solver.get_function("nlp_grad_f");
  if (d.jac_g.is_null()) d.jac_g = solver.get_function("nlp_jac_g");
  if (d.hess_l.is_null()) d.hess_l = solver.get_function("nlp_hess_l");
  if (std::getenv("GAITOPT_DEBUG_STATS"))
    std::fprintf(stderr, "nlpsol %s %s: %.2f s\n", instancePrefix(k), key.str().c_str(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - tb).count());
  return solver;
}

}  // namespace hzd::gait
