// gaitopt HZD core: the periodic-walking-gait optimization problem.
//
// A gait is a cycle of single-support domains (right stance, then left stance), each
// ending with the swing sole touching down flat (guard) and a rigid plastic impact.
// Direct collocation (trapezoidal or Hermite-Simpson) of the full-order model, dynamics
// as equality constraints in inverse form RNEA(q, v, a) = B u + J_st^T lambda, virtual
// constraints y = q_out - b(tau) driven to zero by y'' + 2 eps y' + eps^2 y = 0, solved
// by Ipopt (MUMPS) with exact CasADi derivatives. See docs/hzd.md for the equations.
//
// The problem (model) is separate from its workspace: GaitProblem builds each NLP
// variant once, with the command (vx, vy) as an NLP parameter, and reuses it for every
// command; a GaitResult carries the primal/dual point for warm starts.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <casadi/casadi.hpp>

#include "hzd/mirror.hpp"
#include "hzd/robot_model.hpp"

namespace hzd {

enum class Collocation { Trapezoidal, HermiteSimpson };
enum class PhaseType { Auto, State, Time };

std::string toString(Collocation c);
std::string toString(PhaseType p);
Collocation collocationFromString(const std::string& s);
PhaseType phaseFromString(const std::string& s);

/// Options of the problem. validate() refuses out-of-range values (ModelError, one line).
struct GaitOptions {
  int nodes = 16;          ///< collocation nodes per domain (>= 4)
  /// Node spacing in a domain: node k at t_k = T s_k, s_k = (1 - g) k/(N-1) + g (1 -
  /// cos(pi k/(N-1)))/2; g = 0 is uniform, g = 1 Chebyshev-Lobatto. Grading puts shorter
  /// intervals at lift-off and touchdown, where the motion changes fastest and the
  /// discretisation error peaks (benchmarks/solve.py measures it).
  double mesh_grading = 0.5;
  int degree = 5;          ///< Bezier degree of the virtual constraints (5..7)
  Collocation collocation = Collocation::Trapezoidal;
  /// Auto by default: the state-based phase (HZD, monotonic hip progression) where the
  /// hip progresses, |vx| >= state_phase_min_speed, the time-based one otherwise
  /// (stepping in place or sideways has no monotonic progression along the heading).
  PhaseType phase = PhaseType::Auto;
  double state_phase_min_speed = 0.2;  ///< m/s
  double mu = 0.6;                     ///< friction coefficient of the pyramid
  double min_normal_force = 20.0;      ///< N, stance normal force lower bound
  double yaw_friction = 0.02;          ///< m: |m_z| <= yaw_friction * f_z
  double clearance = 0.05;             ///< m, swing sole height at mid-step (>=)
  double foot_separation = 0.14;       ///< m, lateral sole distance (no crossing, >=)
  double min_step_time = 0.3, max_step_time = 0.8;  ///< s, bounds of each step duration
  /// Bounds of the Bezier coefficients: the joint limits widened by this fraction of the
  /// joint range on each side. 0 keeps the whole curve within the limits (convex hull);
  /// > 0 lets coefficients pass them while the nodes still respect them (variable bounds
  /// on q), which lowered most measured torque costs by 3-8 % (docs/hzd.md).
  double bezier_bound_margin = 0.0;
  double output_gain = 10.0;           ///< eps of the output dynamics, 1/s
  double reg_acceleration = 1e-3;      ///< weight of int ||a / 10||^2 dt against the torque cost
  /// Step width: weight of sum over steps of ((d_td - step_width) / 0.1 m)^2 against the torque
  /// cost, d_td the lateral distance of the soles at touchdown (stance sole frame); 0 = off
  /// (the torque-optimal gaits of humanoid23 step 0.22-0.29 m wide at vy = 0).
  double step_width_weight = 0.0;
  double step_width = 0.18;            ///< m, the target of step_width_weight (hip width)
  bool normalize_by_distance = false;  ///< divide the cost by the cycle distance
  /// Barrier strategy and initial barrier parameter of a warm start at a new command (the
  /// library's continuation steps, `--warm-start` from another gait): "monotone" (Fiacco-
  /// McCormick, mu from warm_mu_init down) or "adaptive" (Ipopt's mu oracle, as cold
  /// starts). Measured (benchmarks/solve.py --baseline warm-adaptive): monotone avoids the
  /// long excursions of adaptive warm starts (up to 368 iterations). A warm start at its own
  /// command (re-solve) and a lifted start keep the adaptive strategy.
  std::string warm_mu_strategy = "monotone";
  /// 1e-7: with the watchdog below such starts take 5-13 iterations in most cases
  /// (benchmarks/warm_start.py, N = 16), where 1e-6 spends ~6 on the final drop of mu.
  double warm_mu_init = 1e-7;
  /// Initial mu of a warm start at a slower command (|(vx, vy)| below the source's); 0 =
  /// warm_mu_init (session 5 started only those at 1e-7, the others at 1e-6).
  double warm_mu_init_slower = 0.0;
  /// Stall guard: a warm start at a new command whose initial mu is below this value is
  /// stopped when its constraint violation changes by less than warm_stall_change (relative)
  /// over three consecutive iterations among the first twelve, and restarted from the same
  /// warm point with this mu (hzd::StallGuard). Both attempts are counted in the result.
  /// 0 = no guard.
  double warm_retry_mu_init = 1e-6;
  double warm_stall_change = 0.01;
  /// Ipopt's watchdog in warm starts at a new command (watchdog_shortened_iter_trigger,
  /// watchdog_trial_iter_max): after warm_watchdog_trigger consecutive shortened line-search
  /// steps, try full steps for up to warm_watchdog_trials iterations. From a neighbour's
  /// gait the first full step raises the constraint violation (0.1 -> 7) and the filter
  /// backtracks to steps of ~1e-3 until Ipopt's default watchdog (10, 3) fires; then ~4
  /// full steps converge. 0 = Ipopt's default.
  int warm_watchdog_trigger = 2;
  int warm_watchdog_trials = 6;
  /// How Ipopt gets the constraint Jacobian and the Lagrangian Hessian:
  ///   "auto": from compiled per-node kernels if they are in the kernel cache
  ///           (hzd/node_kernels.hpp), else as "vm";
  ///   "compiled": the same, compiling missing kernels first (about a minute per node
  ///           function, once per robot and options; needs a C compiler);
  ///   "vm": the NLP expanded to one SX graph, differentiated and run in CasADi's VM;
  ///   "vm-split": the assembly of "compiled" with the node kernels in the VM (for tests).
  /// The kernels apply where every node input is an affine function of the variables
  /// (trapezoidal collocation); otherwise "vm" is used. GaitResult::derivatives says which.
  std::string derivatives = "auto";
  int max_iter = 1000;
  double tol = 1e-6;
  int print_level = 0;                 ///< Ipopt print level (0..12)
  /// Threads of the BLAS under MUMPS (the casadi wheel's OpenBLAS); 0 keeps its default
  /// (all cores). 1 is measured ~2x faster for these small sparse factorizations on a
  /// 2-core machine, and is what parallel library builds want (benchmarks/solve.py).
  int linear_solver_threads = 1;
  std::string left_sole = "left_sole", right_sole = "right_sole";
  double sole_half_length = 0.11, sole_half_width = 0.05;  ///< m, CoP bounds
  void validate() const;
  /// Normalised node times s_0 = 0 < s_1 < ... < s_{N-1} = 1 of a domain (dim nodes).
  std::vector<double> meshFractions() const;
};

/// Commanded average base velocity over the cycle, m/s (world frame, heading = +x).
struct GaitCommand {
  double vx = 0.0, vy = 0.0;
};

/// Trajectory of one domain. Matrices hold one node per row.
struct DomainTrajectory {
  std::string stance;            ///< "right" or "left"
  Eigen::VectorXd t;             ///< node times from the domain start, dim N
  Eigen::MatrixXd q, v, a;       ///< N x nq
  Eigen::MatrixXd u;             ///< N x nu joint torques
  Eigen::MatrixXd wrench;        ///< N x 6 stance-sole wrench, LOCAL sole axes (f; m)
  Eigen::VectorXd t_mid;         ///< Hermite-Simpson mid-points (empty for trapezoidal)
  Eigen::MatrixXd q_mid, v_mid, a_mid, u_mid, wrench_mid;  ///< (N-1) x ...
  Eigen::MatrixXd bezier;        ///< n_out x (degree + 1)
  std::vector<int> output_joints;  ///< dim n_out, indices into the nu joints
  std::string phase_type;        ///< "state" or "time"
  double phase_min = 0.0, phase_max = 1.0;  ///< theta at the domain start / end
  Eigen::VectorXd v_minus, v_plus;  ///< dim nv, around the impact ending the domain
  Eigen::VectorXd impulse;          ///< dim 6, at the new stance sole, LOCAL axes
};

/// Initial guess: one or two domains (more are ignored), any node count (resampled).
struct DomainGuess {
  Eigen::VectorXd t;        ///< dim K
  Eigen::MatrixXd q, v, a;  ///< K x nq
};

/// Outcome of one solve.
struct GaitResult {
  bool success = false;
  std::string status;            ///< Ipopt return status
  int iterations = 0;            ///< both attempts' when `retried`
  /// A warm start at a new command that the stall guard stopped and restarted with
  /// GaitOptions::warm_retry_mu_init (iterations and times count both attempts).
  bool retried = false;
  double solve_time = 0.0;       ///< s, wall, whole nlpsol call
  double eval_time = 0.0;        ///< s, wall, spent evaluating NLP functions
  /// What evaluated the derivatives: "compiled" (node kernels), "vm" or "vm-split".
  std::string derivatives;
  double objective = 0.0;
  double max_violation = 0.0;    ///< worst scaled constraint or bound violation
  std::string worst_constraint;  ///< name[index] of that constraint
  GaitCommand command;
  bool two_domain = false;       ///< false: one step solved, the second mirrored
  double period = 0.0;           ///< s, full cycle (two steps)
  std::vector<DomainTrajectory> domains;  ///< always 2: right stance, left stance
  // Warm start data (only valid for the same variant key).
  std::string variant;
  std::vector<double> x, lam_g, lam_x;
};

class GaitProblem {
 public:
  GaitProblem(RobotModel robot, GaitOptions options);
  ~GaitProblem();
  GaitProblem(GaitProblem&&) noexcept;

  /// Solve for `command`. Initial point, in order of preference: `warm` (a result of
  /// the same variant: primal and dual), then `guess` trajectories, then a built-in
  /// standing-pose guess (`standing_q`, dim nu; empty = zero). Without a warm start, a
  /// two-domain (vy != 0) gait starts from the solved straight gait (vx, 0) of its phase,
  /// and a state-phase one-step gait from the time-phase solution; iterations and times add up. With
  /// `direct`, the guess is used as the initial point of the command's own variant (no
  /// pre-solve): for guesses that already are gaits of that kind (e.g. a coarser solution).
  /// A one-step `warm` of the same phase for a two-domain command starts from its lift
  /// (twoDomainStart; `warm->command.vx` must be its command).
  GaitResult solve(const GaitCommand& command, const std::vector<DomainGuess>& guess = {},
                   const GaitResult* warm = nullptr,
                   const Eigen::VectorXd& standing_q = Eigen::VectorXd(), bool direct = false);

  /// The primal-dual point of the two-domain variant at (vx, 0) made from a converged
  /// one-step (mirrored) result at (vx, 0): the second step made explicit, the multipliers
  /// mapped through the mirror (domain 1 rows matched to domain 0 rows numerically), the
  /// anchor multipliers set to zero. It is feasible for the two-domain problem at vy = 0
  /// with the same objective (the one-step problem counts its step twice) and nearly
  /// stationary, so a warm start from it continues the gait in vy (the symmetric gait need
  /// not be a minimum of the two-domain problem). Throws ModelError unless `one_step` is a
  /// one-step result of this problem at its command's vx.
  GaitResult twoDomainStart(const GaitResult& one_step);

  /// The NLP variant a command uses ("1d-time", "2d-state+", ...).
  std::string variantFor(const GaitCommand& command) const;
  /// Number of decision variables and constraints of a command's variant (builds it).
  std::pair<int, int> size(const GaitCommand& command);

  /// The symbolic (casadi::SX) constraint functions of domain `domain` (0: right stance,
  /// 1: left stance) of a command's variant, by name: "node" (q, v, a, u, lam, alpha, pth,
  /// tau, T) -> (dyn, contact_acc, output_dyn, swing_z, separation); "first" (q, v, alpha,
  /// pth, tau, T) -> [y; dy]; "phase" (q) -> theta; "guard" (q, v) -> ([z, R20, R21], vz);
  /// "impact" (q, v-, v+, Lambda) -> (M dv - J^T Lambda, J v+, vz_old_stance); "anchor"
  /// (q) -> (x, y, R10) of the stance sole; "stance_hold" (q, v, q0) -> (pose error of the
  /// stance sole against q0 [p; rot], its LOCAL velocity J v). For unit tests and
  /// benchmarks/codegen.py.
  std::map<std::string, casadi::Function> constraintFunctions(const GaitCommand& command,
                                                              int domain = 0);

  /// Compile (GaitOptions::derivatives "compiled" semantics) the node kernels of a command's
  /// variant that the cache lacks; returns the number of node functions compiled. `progress`
  /// gets one line per compiled unit. Throws ModelError without a compiler.
  int compileKernels(const GaitCommand& command,
                     const std::function<void(const std::string&)>& progress = {});

  /// The constraints and derivatives of a command's variant at a scaled NLP point x (dim nx)
  /// as Ipopt gets them (GaitOptions::derivatives): g (dim ng), the constraint Jacobian
  /// (ng x nx, sparse) and the upper triangle of the Hessian of lam_f f + lam_g' g (nx x nx).
  /// For tests of the derivative paths against each other.
  struct NlpDerivatives {
    std::vector<double> g;
    casadi::DM jac, hess;
    std::string derivatives;  ///< as GaitResult::derivatives
  };
  NlpDerivatives derivatives(const GaitCommand& command, const std::vector<double>& x,
                             double lam_f, const std::vector<double>& lam_g);

  const RobotModel& robot() const;
  const GaitOptions& options() const;

 private:
  GaitResult solveVariant(const GaitCommand& command, const std::string& key,
                          const std::vector<DomainGuess>& guess, const GaitResult* warm,
                          const Eigen::VectorXd& standing_q);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hzd
