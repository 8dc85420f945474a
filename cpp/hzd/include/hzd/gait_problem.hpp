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
//
// Implementation, one job per file (hzd/gait/*.hpp): the domain functions, the
// transcription of a variant into its NLP (VariantModel), the derivative plan, the Ipopt
// instances of a variant (VariantData), the initial point, trajectory packing, the lift of
// a one-step gait to a two-domain start, and the solve orchestration (gait_problem.cpp).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <casadi/casadi.hpp>

#include "hzd/gait_options.hpp"
#include "hzd/mirror.hpp"
#include "hzd/robot_model.hpp"
#include "hzd/variant.hpp"

namespace hzd {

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
  /// How the solve started (its first attempt); StartKind::Lifted for a lifted point.
  StartKind start = StartKind::Cold;
  /// A lifted point (twoDomainStart), not a solution: a warm start from it is a
  /// StartKind::Lifted start.
  bool lifted = false;
  double solve_time = 0.0;       ///< s, wall, whole nlpsol call
  double eval_time = 0.0;        ///< s, wall, spent evaluating NLP functions
  double build_time = 0.0;       ///< s, wall, building NLP variants, derivatives and Ipopt instances
  /// What evaluated the derivatives: "compiled" (node kernels), "vm" or "vm-split".
  std::string derivatives;
  double objective = 0.0;
  double max_violation = 0.0;    ///< worst scaled constraint or bound violation
  std::string worst_constraint;  ///< name[index] of that constraint
  GaitCommand command;
  bool two_domain = false;       ///< false: one step solved, the second mirrored
  double period = 0.0;           ///< s, full cycle (two steps)
  std::vector<DomainTrajectory> domains;  ///< always 2: right stance, left stance
  // Warm start data (only valid for a variant that Variant::canWarm from this one).
  Variant variant;
  std::vector<double> x, lam_g, lam_x;
};

class GaitProblem {
 public:
  /// `mirror`: the robot's left/right map (joint order of `robot`); empty: derived from the
  /// joint names (MirrorMap::fromJointNames).
  GaitProblem(RobotModel robot, GaitOptions options, MirrorMap mirror = {});
  ~GaitProblem();
  GaitProblem(GaitProblem&&) noexcept;

  /// Solve for `command`. Initial point, in order of preference: `warm` (a result of
  /// the same variant: primal and dual), then `guess` trajectories, then a built-in
  /// standing-pose guess (`standing_q`, dim nu; empty = zero). Without a warm start, a
  /// two-domain (vy != 0) gait starts from the solved straight gait (vx, 0) of its phase,
  /// and a state-phase one-step gait from the time-phase solution; with
  /// GaitOptions::cold_coarse_nodes the whole cold start of a two-domain time-phase gait is
  /// made on a coarse mesh first and the command's variant starts from its trajectories.
  /// Iterations and times add up. With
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

  /// The NLP variant a command uses (text form "1d-time", "2d-state+", ...).
  Variant variantFor(const GaitCommand& command) const;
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

  /// Cache keys (hzd::kernelKey) of the node kernels that solves of a command may use: its
  /// variant's, the straight gait's for vy != 0, the time-phase cold start's for a state
  /// phase; each with whether it is in the cache or on the kernel search path.
  std::vector<std::pair<std::string, bool>> kernelKeys(const GaitCommand& command);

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
  /// The node functions of the variants that solves of `command` may use (see kernelKeys).
  std::vector<casadi::Function> kernelNodes(const GaitCommand& command);

  /// solve() without its coarse-to-fine step: the pre-solves, then the command's variant.
  GaitResult solveChain(const GaitCommand& command, const std::vector<DomainGuess>& guess,
                        const GaitResult* warm, const Eigen::VectorXd& standing_q, bool direct);
  GaitResult solveVariant(const GaitCommand& command, const Variant& key,
                          const std::vector<DomainGuess>& guess, const GaitResult* warm,
                          const Eigen::VectorXd& standing_q);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hzd
