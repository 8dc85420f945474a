// The gait problem: its variants (model, derivatives, solver data) and the solve
// orchestration (which variant, which start, pre-solves, retries). The parts live in
// hzd/gait/*.hpp, one job each.
#include "hzd/gait_problem.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "hzd/gait/context.hpp"
#include "hzd/gait/derivative_plan.hpp"
#include "hzd/gait/initial_point.hpp"
#include "hzd/gait/ipopt_instances.hpp"
#include "hzd/gait/lift.hpp"
#include "hzd/gait/trajectory.hpp"
#include "hzd/gait/transcription.hpp"
#include "hzd/node_kernels.hpp"

namespace hzd {

using casadi::DM;
using casadi::Function;

namespace {

/// One variant of the problem: its immutable NLP, the derivatives made for it (fixed once
/// made) and its mutable solver state. Members die in reverse order: the Ipopt instances
/// first, then the derivative callbacks they refer to, then the NLP.
struct VariantEntry {
  std::unique_ptr<const gait::VariantModel> model;
  gait::VariantDerivatives derivatives;
  gait::VariantData data;
};

}  // namespace

struct GaitProblem::Impl {
  gait::Context ctx;
  std::map<Variant, std::unique_ptr<VariantEntry>> variants;
  std::unique_ptr<GaitProblem> time_problem;  ///< cold starts of state-phase variants
  std::unique_ptr<GaitProblem> coarse_problem;  ///< coarse-to-fine cold starts

  Impl(RobotModel r, GaitOptions o, MirrorMap m) : ctx(std::move(r), std::move(o), std::move(m)) {}

  Variant keyFor(const GaitCommand& c) const {
    PhaseType p = ctx.opt.phase;
    if (p == PhaseType::Auto)
      p = std::abs(c.vx) >= ctx.opt.state_phase_min_speed ? PhaseType::State : PhaseType::Time;
    Variant v;
    v.domains = c.vy != 0.0 ? 2 : 1;
    v.phase = p == PhaseType::Time ? PhaseKind::Time : PhaseKind::State;
    v.direction = p == PhaseType::Time ? 0 : c.vx >= 0.0 ? 1 : -1;
    return v;
  }

  VariantEntry& variant(const Variant& key) {
    auto it = variants.find(key);
    if (it == variants.end()) {
      auto e = std::make_unique<VariantEntry>();
      e->model = gait::transcribe(ctx, key);
      it = variants.emplace(key, std::move(e)).first;
    }
    return *it->second;
  }

  Function& instance(VariantEntry& v, StartKind k) {
    return gait::instance(ctx.opt, *v.model, v.derivatives, v.data, k);
  }

  /// The problem of this robot and mirror map on options o, made on first use into slot.
  GaitProblem& sibling(std::unique_ptr<GaitProblem>& slot, const GaitOptions& o) {
    if (!slot) slot = std::make_unique<GaitProblem>(ctx.robot, o, ctx.mirror);
    return *slot;
  }

  /// The time-phase problem of the same robot and options: cold starts of state-phase
  /// gaits solve it first.
  GaitProblem& timeProblem() {
    GaitOptions o = ctx.opt;
    o.phase = PhaseType::Time;
    return sibling(time_problem, o);
  }

  /// Whether cold starts of this problem's two-domain time-phase gaits solve a coarse mesh first.
  bool coarseStarts() const {
    return ctx.opt.cold_coarse_nodes >= 4 && ctx.opt.cold_coarse_nodes < ctx.opt.nodes;
  }

  /// The same problem on the mesh of GaitOptions::cold_coarse_nodes (derivatives "auto":
  /// never compiles), without coarse starts of its own.
  GaitProblem& coarseProblem() {
    GaitOptions o = ctx.opt;
    o.nodes = ctx.opt.cold_coarse_nodes;
    o.cold_coarse_nodes = 0;
    if (o.derivatives == "compiled") o.derivatives = "auto";
    return sibling(coarse_problem, o);
  }

  /// Whether r is a one-step result of this problem at its own command's vx (primal and
  /// dual point of the right sizes): what twoDomainStart can lift.
  bool isOneStepResult(const GaitResult& r) {
    if (r.two_domain || r.variant != keyFor(GaitCommand{r.command.vx, 0.0})) return false;
    const NlpBuilder& nlp = variant(r.variant).model->nlp;
    return static_cast<int>(r.x.size()) == nlp.nx() && static_cast<int>(r.lam_x.size()) == nlp.nx() &&
           static_cast<int>(r.lam_g.size()) == nlp.ng();
  }

  GaitResult twoDomainStart(const GaitResult& r1, const Variant& key2) {
    if (!isOneStepResult(r1))
      throw ModelError("twoDomainStart: needs a one-step result of this problem (variant " +
                       keyFor(GaitCommand{r1.command.vx, 0.0}).str() + " at its vx), got '" +
                       r1.variant.str() + "'");
    const gait::VariantModel& v1 = *variant(r1.variant).model;
    const gait::VariantModel& v2 = *variant(key2).model;
    return gait::liftToTwoDomains(ctx, v1, v2, r1);
  }

  /// The kind of start of a solve at `command` from `warm` (null: cold).
  StartKind startKind(const GaitCommand& command, const GaitResult* warm) const {
    if (!warm) return StartKind::Cold;
    if (warm->lifted) return StartKind::Lifted;
    if (warm->command.vx == command.vx && warm->command.vy == command.vy) return StartKind::Resolve;
    if (ctx.opt.warm_mu_init_slower > 0.0 &&
        std::hypot(command.vx, command.vy) < std::hypot(warm->command.vx, warm->command.vy))
      return StartKind::Slower;
    return StartKind::NewCommand;
  }
};

GaitProblem::GaitProblem(RobotModel robot, GaitOptions options, MirrorMap mirror)
    : impl_(std::make_unique<Impl>(std::move(robot), std::move(options), std::move(mirror))) {}
GaitProblem::~GaitProblem() = default;
GaitProblem::GaitProblem(GaitProblem&&) noexcept = default;

const RobotModel& GaitProblem::robot() const { return impl_->ctx.robot; }
const GaitOptions& GaitProblem::options() const { return impl_->ctx.opt; }
Variant GaitProblem::variantFor(const GaitCommand& c) const { return impl_->keyFor(c); }

GaitResult GaitProblem::twoDomainStart(const GaitResult& one_step) {
  GaitCommand c2{one_step.command.vx, 1.0};  // any vy != 0: the two-domain variant of this phase
  return impl_->twoDomainStart(one_step, impl_->keyFor(c2));
}

std::map<std::string, casadi::Function> GaitProblem::constraintFunctions(const GaitCommand& c,
                                                                       int domain) {
  const gait::VariantModel& v = *impl_->variant(impl_->keyFor(c)).model;
  const int D = static_cast<int>(v.domains.size());
  if (domain < 0 || domain >= D)
    throw ModelError("constraintFunctions: variant " + v.key.str() + " has " + std::to_string(D) +
                     " domain(s)");
  const gait::DomainSpec& d = v.domains[domain];
  return {{"node", d.node},     {"first", d.first},   {"phase", d.phase},
          {"guard", d.guard},   {"impact", d.impact}, {"anchor", d.anchor},
          {"stance_hold", d.stance_hold}};
}

std::vector<Function> GaitProblem::kernelNodes(const GaitCommand& c) {
  Impl& I = *impl_;
  // The variants a solve of `c` may use: its own; for vy != 0 the straight gait's it starts
  // from; for a state phase the time-phase variant of the cold start. Only where the
  // kernels apply (a split plan exists).
  std::vector<Function> nodes;
  auto add = [&](VariantEntry& v) {
    if (const gait::SplitPlan* plan = gait::splitPlan(*v.model, v.derivatives))
      for (const auto& f : plan->nodes) nodes.push_back(f);
  };
  const Variant key = I.keyFor(c);
  add(I.variant(key));
  if (c.vy != 0.0) add(I.variant(I.keyFor(GaitCommand{c.vx, 0.0})));
  if (key.statePhase()) {
    Impl& T = *I.timeProblem().impl_;
    add(T.variant(T.keyFor(GaitCommand{c.vx, 0.0})));
  }
  return nodes;
}

std::vector<std::pair<std::string, bool>> GaitProblem::kernelKeys(const GaitCommand& c) {
  std::vector<std::pair<std::string, bool>> out;
  for (const auto& f : kernelNodes(c)) {
    const std::string k = kernelKey(f);
    bool seen = false;
    for (const auto& o : out) seen = seen || o.first == k;
    if (seen) continue;
    NodeKernels probe;
    out.emplace_back(k, cachedKernels(f, probe));
  }
  return out;
}

int GaitProblem::compileKernels(const GaitCommand& c,
                                const std::function<void(const std::string&)>& progress) {
  const std::vector<Function> nodes = kernelNodes(c);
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
  VariantEntry& v = impl_->variant(impl_->keyFor(c));
  const NlpBuilder& nlp = v.model->nlp;
  if (static_cast<int>(x.size()) != nlp.nx() || static_cast<int>(lam_g.size()) != nlp.ng())
    throw ModelError("derivatives: x must have dim " + std::to_string(nlp.nx()) +
                     " and lam_g dim " + std::to_string(nlp.ng()));
  impl_->instance(v, StartKind::Cold);
  const DM p = DM(std::vector<double>{c.vx, c.vy});
  NlpDerivatives d;
  const std::vector<DM> jg = v.derivatives.jac_g(std::vector<DM>{DM(x), p});
  d.g = jg[0].get_elements();
  d.jac = jg[1];
  d.hess = v.derivatives.hess_l(std::vector<DM>{DM(x), p, DM(lam_f), DM(lam_g)})[0];
  d.derivatives = v.derivatives.backend;
  return d;
}

std::pair<int, int> GaitProblem::size(const GaitCommand& c) {
  const NlpBuilder& nlp = impl_->variant(impl_->keyFor(c)).model->nlp;
  return {nlp.nx(), nlp.ng()};
}

namespace {

/// A solve that followed a pre-solve reports both.
GaitResult withPre(GaitResult r, const GaitResult& pre) {
  r.iterations += pre.iterations;
  r.solve_time += pre.solve_time;
  r.eval_time += pre.eval_time;
  r.build_time += pre.build_time;
  return r;
}

/// The trajectories of a result as the initial guess of another solve.
std::vector<DomainGuess> trajectoriesOf(const GaitResult& r) {
  std::vector<DomainGuess> g;
  for (const auto& d : r.domains) g.push_back(DomainGuess{d.t, d.q, d.v, d.a});
  return g;
}

}  // namespace

GaitResult GaitProblem::solve(const GaitCommand& command, const std::vector<DomainGuess>& guess,
                              const GaitResult* warm, const Eigen::VectorXd& standing_q,
                              bool direct) {
  if (!std::isfinite(command.vx) || !std::isfinite(command.vy))
    throw ModelError("command velocities must be finite numbers");
  Impl& I = *impl_;
  const Variant key = I.keyFor(command);
  if (!warm && !direct && key.twoDomain() && !key.statePhase() && I.coarseStarts()) {
    // Coarse-to-fine cold start of a two-domain time-phase gait: the whole cold start (the
    // straight gait, its lift, the continuation in vy) on the coarse mesh, then the
    // command's own variant from the coarse gait's trajectories (both counted); if the
    // coarse solve fails, the cold start on this mesh.
    const GaitResult pre = I.coarseProblem().solve(command, guess, nullptr, standing_q);
    if (pre.success)
      return withPre(solveVariant(command, key, trajectoriesOf(pre), nullptr, standing_q), pre);
    return withPre(solveChain(command, guess, nullptr, standing_q, false), pre);
  }
  return solveChain(command, guess, warm, standing_q, direct);
}

GaitResult GaitProblem::solveChain(const GaitCommand& command, const std::vector<DomainGuess>& guess,
                                   const GaitResult* warm, const Eigen::VectorXd& standing_q,
                                   bool direct) {
  Impl& I = *impl_;
  const Variant key = I.keyFor(command);
  const bool use_warm0 = warm && warm->variant == key;
  // Solve this variant starting from the trajectories of a pre-solve.
  auto solveFrom = [&](const GaitResult& pre) {
    return withPre(solveVariant(command, key, trajectoriesOf(pre), nullptr, standing_q), pre);
  };
  if (direct && !use_warm0) return solveVariant(command, key, guess, nullptr, standing_q);
  if (!use_warm0 && warm && key.liftsFrom(warm->variant) && I.isOneStepResult(*warm)) {
    // A one-step gait of this phase warm-starts a two-domain one through its lift.
    const GaitResult lifted = I.twoDomainStart(*warm, key);
    return solveVariant(command, key, {}, &lifted, standing_q);
  }
  if (!use_warm0 && key.twoDomain()) {
    // Cold start of a two-domain gait: solve the straight (vy = 0, one-step, mirrored)
    // gait of the same phase first, lift it to a primal-dual point of the two-domain
    // problem at vy = 0 and warm-start from there (continuation in vy); if the straight
    // gait did not converge, start from its two steps' trajectories.
    const GaitResult pre = solve(GaitCommand{command.vx, 0.0}, guess, nullptr, standing_q);
    if (!pre.success || pre.two_domain) return solveFrom(pre);
    const GaitResult lifted = I.twoDomainStart(pre, key);
    return withPre(solveVariant(command, key, {}, &lifted, standing_q), pre);
  }
  if (!use_warm0 && key.statePhase()) {
    // Cold start of a state-phase gait: solve the time-phase variant first (more robust
    // from a heuristic guess) and start from its trajectories. Both solves are counted.
    return solveFrom(I.timeProblem().solve(command, guess, nullptr, standing_q));
  }
  return solveVariant(command, key, guess, warm, standing_q);
}

GaitResult GaitProblem::solveVariant(const GaitCommand& command, const Variant& key,
                                     const std::vector<DomainGuess>& guess,
                                     const GaitResult* warm, const Eigen::VectorXd& standing_q) {
  Impl& I = *impl_;
  const GaitOptions& opt = I.ctx.opt;
  const auto t_build = std::chrono::steady_clock::now();
  VariantEntry& var = I.variant(key);
  double build_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_build).count();
  const gait::VariantModel& model = *var.model;
  const NlpBuilder& nlp = model.nlp;
  const int nx = nlp.nx(), ng = nlp.ng();

  // Variable bounds of this command: the model's, with the step durations in the
  // command's window (the human style's walk ratio, FormulationOptions::stepTimeBounds).
  std::vector<double> lbx = nlp.lbx(), ubx = nlp.ubx();
  const auto [t_lo, t_hi] = opt.stepTimeBounds(command.vx, command.vy);
  for (const char* name : {"T0", "T1"}) {
    const auto it = nlp.variableBlocks().find(name);
    if (it == nlp.variableBlocks().end()) continue;
    lbx[it->second.offset] = t_lo;  // T is unscaled (scale 1)
    ubx[it->second.offset] = t_hi;
  }
  auto clipToCommand = [&](std::vector<double>& x) {
    for (int i = 0; i < nx; ++i) x[i] = std::min(std::max(x[i], lbx[i]), ubx[i]);
  };

  casadi::DMDict args;
  const bool use_warm = warm && warm->variant == key && static_cast<int>(warm->x.size()) == nx &&
                        static_cast<int>(warm->lam_g.size()) == ng;
  if (use_warm) {
    std::vector<double> x0 = warm->x;
    clipToCommand(x0);
    args["x0"] = x0;
    args["lam_g0"] = warm->lam_g;
    args["lam_x0"] = warm->lam_x;
  } else {
    std::vector<double> x0 = gait::initialPoint(I.ctx, model, command, guess, standing_q);
    clipToCommand(x0);
    args["x0"] = x0;
  }
  args["lbx"] = lbx;
  args["ubx"] = ubx;
  args["lbg"] = nlp.lbg();
  args["ubg"] = nlp.ubg();
  args["p"] = std::vector<double>{command.vx, command.vy};

  // Built once per variant and kind of start (their Ipopt options differ); the first
  // instance of a variant makes the derivatives.
  const StartKind kind = I.startKind(command, use_warm ? warm : nullptr);
  const bool guarded = gait::guarded(opt, kind);

  GaitResult r;
  r.command = command;
  r.variant = key;
  r.two_domain = key.twoDomain();
  r.start = kind;
  r.build_time = build_time;
  // One attempt: adds its iterations and times to r, returns the solver's outputs.
  auto attempt = [&](StartKind k) {
    const auto tb = std::chrono::steady_clock::now();
    Function& solver = I.instance(var, k);
    r.build_time += std::chrono::duration<double>(std::chrono::steady_clock::now() - tb).count();
    // After the instance exists: the BLAS under MUMPS is loaded with the Ipopt plugin, on the
    // first instance of the process (set before it, the first solve ran on the BLAS default
    // of all cores).
    if (opt.linear_solver_threads > 0) gait::setBlasThreads(opt.linear_solver_threads);
    if (gait::guarded(opt, k)) var.data.stall_guards[static_cast<int>(k)]->reset();
    ++var.data.solves[static_cast<int>(k)];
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
  r.derivatives = var.derivatives.backend;
  if (guarded && var.data.stall_guards[static_cast<int>(kind)]->stalled()) {
    if (std::getenv("GAITOPT_DEBUG_STATS"))
      std::fprintf(stderr, "stall guard: %s %s stopped after %d iterations; retry\n",
                   gait::instancePrefix(kind), key.str().c_str(), r.iterations);
    // The retry's options are the plain new-command start's when their mu agree (the
    // defaults): that instance serves, unguarded.
    res = attempt(gait::warmMu(opt, StartKind::Retry) == gait::warmMu(opt, StartKind::NewCommand)
                      ? StartKind::NewCommand
                      : StartKind::Retry);
    r.retried = true;
  }
  r.x = res.at("x").get_elements();
  r.lam_g = res.at("lam_g").get_elements();
  r.lam_x = res.at("lam_x").get_elements();
  const std::vector<double> g = res.at("g").get_elements();
  const auto [viol, name] = nlp.worstViolation(r.x, g);
  r.max_violation = viol;
  r.worst_constraint = name;
  r.objective = model.cost_fun(std::vector<DM>{DM(r.x), DM(std::vector<double>{command.vx, command.vy})})[0].scalar();
  r.success = r.success && viol <= 10 * opt.tol;

  r.domains.push_back(gait::extract(I.ctx, model, 0, r.x));
  if (key.twoDomain()) {
    r.domains.push_back(gait::extract(I.ctx, model, 1, r.x));
  } else {
    const double T0 = r.domains[0].t[r.domains[0].t.size() - 1];
    r.domains.push_back(gait::mirrored(I.ctx, r.domains[0], command.vx * T0));
  }
  r.period = r.domains[0].t[r.domains[0].t.size() - 1] + r.domains[1].t[r.domains[1].t.size() - 1];
  return r;
}

}  // namespace hzd
