// gaitopt HZD core: the options of the gait problem.
//
// FormulationOptions define the NLP (its constraints, cost and mesh) and are stored with
// every gait; SolverOptions tune how Ipopt solves it (iteration limits, warm-start
// barrier, the derivative backend) and do not change which gait is the solution.
// GaitOptions is both. optionDescriptors() lists every field once (name, type, default,
// group, help): the Python option flags and the stored option dict are generated from it.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <casadi/casadi.hpp>

namespace hzd {

enum class Collocation { Trapezoidal, HermiteSimpson };
enum class PhaseType { Auto, State, Time };

std::string toString(Collocation c);
std::string toString(PhaseType p);
Collocation collocationFromString(const std::string& s);
PhaseType phaseFromString(const std::string& s);

/// What the NLP is: mesh, virtual constraints, contact and cost. Stored in gait files and
/// library manifests (a gait is the solution of exactly these options).
struct FormulationOptions {
  int nodes = 16;          ///< collocation nodes per domain (>= 4)
  /// Node spacing in a domain: node k at t_k = T s_k, s_k = (1 - g) k/(N-1) + g (1 -
  /// cos(pi k/(N-1)))/2; g = 0 is uniform, g = 1 Chebyshev-Lobatto. Grading puts shorter
  /// intervals at lift-off and touchdown, where the motion changes fastest and the
  /// discretisation error peaks (benchmarks/solve.py measures it).
  double mesh_grading = 0.5;
  int degree = 5;          ///< Bezier degree of the virtual constraints (5..7)
  Collocation collocation = Collocation::Trapezoidal;
  /// Auto by default: the state-based phase (HZD, monotonic hip progression) where the
  /// hip progresses, |vx| >= SolverOptions::state_phase_min_speed, the time-based one
  /// otherwise (stepping in place or sideways has no monotonic progression along the
  /// heading).
  PhaseType phase = PhaseType::Auto;
  double mu = 0.6;                     ///< friction coefficient of the pyramid
  double min_normal_force = 20.0;      ///< N, stance normal force lower bound
  double yaw_friction = 0.02;          ///< m: |m_z| <= yaw_friction * f_z
  double clearance = 0.05;             ///< m, swing sole height at mid-step (>=)
  double foot_separation = 0.14;       ///< m, lateral sole distance (no crossing, >=)
  double min_step_time = 0.3, max_step_time = 1.4;  ///< s, bounds of each step duration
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
  /// "human" (default): the torque cost under the human posture and step-timing terms
  /// below (docs/hzd.md "Human-like gaits"); "torque": the pure torque-optimal gait (the
  /// terms below do not apply). Joints are found by name (`left_hip_yaw`, `torso_roll`,
  /// ...); a robot without a named joint skips its term.
  std::string style = "human";
  // Human style, every node (angles in degrees; roll/yaw windows mirrored on the right):
  double pelvis_roll_max = 5.0;    ///< |base roll| (obliquity)
  double pelvis_pitch_max = 3.5;   ///< |base pitch| (tilt)
  double pelvis_yaw_max = 6.0;     ///< |base yaw| (rotation; the stance sole's heading is 0)
  double torso_roll_max = 4.0, torso_yaw_max = 8.0, torso_pitch_max = 5.0;  ///< |torso joints|
  double hip_yaw_max = 8.0;        ///< |hip yaw|
  double shoulder_abduction_max = 12.0;  ///< shoulder roll in [0, max] away from the body
  double shoulder_yaw_max = 15.0;  ///< |shoulder yaw|
  double elbow_flexion_max = 60.0; ///< elbow flexion in [0, max]
  /// Arm swing: weight of sum over sides of int ((sp + g (hp - hp') / 2) / 0.1 rad)^2 dt
  /// against the torque cost, sp the shoulder pitch, hp, hp' the same- and other-side hip
  /// pitch, g = arm_swing_gain: the arms swing against the legs (0 = off).
  double arm_swing_weight = 0.01;
  double arm_swing_gain = 0.6;
  /// Swing knee flexion at the node nearest 40 % of the step (>=; human peak ~60 deg).
  double swing_knee_min = 40.0;
  /// m, upper bound of the step width at touchdown (one-step, vy = 0 gaits; 0 = none).
  double step_width_max = 0.20;
  /// Walk ratio (step length / cadence, m per step/min; human 0.0062 +- 0.0008) window
  /// of each step: T in [sqrt(60 r_min / |vx|), sqrt(60 r_max / |vx|)] for |vx| >=
  /// walk_ratio_speed; below it |vx| is taken as walk_ratio_speed and the lower bound
  /// fades linearly to min_step_time at vx = 0 (stepping in place), and likewise as |vy|
  /// grows to walk_ratio_lateral (side steps of long steps would be metres wide).
  double walk_ratio_min = 0.005, walk_ratio_max = 0.008;
  double walk_ratio_speed = 0.3;   ///< m/s
  double walk_ratio_lateral = 0.2; ///< m/s
  bool human() const { return style == "human"; }
  /// Bounds [lo, hi] of each step duration at the command (vx, vy) [s]: [min_step_time,
  /// max_step_time], narrowed by the walk-ratio window in the human style.
  std::pair<double, double> stepTimeBounds(double vx, double vy = 0.0) const;
  // Sole geometry (from the robot's params.yaml in Python).
  std::string left_sole = "left_sole", right_sole = "right_sole";  ///< frame names
  double sole_half_length = 0.11, sole_half_width = 0.05;  ///< m, CoP bounds

  /// Throws ModelError (one line) on an out-of-range value.
  void validate() const;
  /// Normalised node times s_0 = 0 < s_1 < ... < s_{N-1} = 1 of a domain (dim nodes).
  std::vector<double> meshFractions() const;
};

/// How the NLP is solved: Ipopt's limits, warm starts, the derivative backend and which
/// variant serves a command. Not part of a gait's definition (tol and max_iter are still
/// stored with it: the accuracy it was solved to).
struct SolverOptions {
  double state_phase_min_speed = 0.2;  ///< m/s, |vx| from which PhaseType::Auto is State
  /// Barrier strategy and initial barrier parameter of a warm start at a new command (the
  /// library's continuation steps, `--warm-start` from another gait): "monotone" (Fiacco-
  /// McCormick, mu from warm_mu_init down) or "adaptive" (Ipopt's mu oracle, as cold
  /// starts). Measured (benchmarks/solve.py --baseline warm-adaptive): monotone avoids the
  /// long excursions of adaptive warm starts (up to 368 iterations). A warm start at its own
  /// command (re-solve, e.g. from a library cell) takes the same from min(warm_mu_init,
  /// 1e-9); a lifted start keeps the adaptive strategy.
  std::string warm_mu_strategy = "monotone";
  /// 1e-7: with the watchdog below such starts take 5-13 iterations in most cases
  /// (benchmarks/warm_start.py, N = 16), where 1e-6 spends ~6 on the final drop of mu.
  double warm_mu_init = 1e-7;
  /// Initial mu of a warm start at a slower command (|(vx, vy)| below the source's); 0 =
  /// warm_mu_init (an earlier default started only those at 1e-7, the others at 1e-6).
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
  /// Coarse-to-fine cold starts of two-domain time-phase gaits (vy != 0 at |vx| below
  /// state_phase_min_speed): the whole cold start (the straight gait, its lift, the
  /// continuation in vy) is first made on a mesh of this many nodes per domain (derivatives
  /// "auto" there: compiled kernels only if cached), and the command's variant on `nodes`
  /// starts from its trajectories; iterations and times add up. 0 or >= nodes: off.
  /// Measured on humanoid23, N = 16, four guesses a 1e-12 perturbation apart
  /// (docs/benchmarks.md "HZD gait solve"): (0, 0.3) in 5.4-7.5 s against 13-118 s; for the
  /// other kinds of gait it was no better (one-step) or much worse (two-domain state phase).
  int cold_coarse_nodes = 8;
  int max_iter = 1000;
  double tol = 1e-6;
  int print_level = 0;                 ///< Ipopt print level (0..12)
  /// Threads of the BLAS under MUMPS (the casadi wheel's OpenBLAS); 0 keeps its default
  /// (all cores). 1 is measured ~2x faster for these small sparse factorizations on a
  /// 2-core machine, and is what parallel library builds want (benchmarks/solve.py).
  int linear_solver_threads = 1;

  /// Throws ModelError (one line) on an out-of-range value.
  void validate() const;
};

/// Options of the problem: the formulation and the solver's. validate() refuses
/// out-of-range values (ModelError, one line).
struct GaitOptions : FormulationOptions, SolverOptions {
  void validate() const {
    FormulationOptions::validate();
    SolverOptions::validate();
  }
};

/// One field of GaitOptions, for generated option lists (Python flags, stored dicts).
struct OptionDescriptor {
  std::string name;   ///< the field's name
  std::string type;   ///< "int", "float", "bool" or "str"
  /// "formulation" (the NLP), "contact" (sole geometry), "solver" (Ipopt's limits and
  /// the choice of variant), "warm_start" (warm-start barrier and stall guard) or
  /// "derivatives" (the Jacobian/Hessian backend).
  std::string group;
  std::string help;   ///< one line
  std::vector<std::string> choices;  ///< the admissible values of a "str" option (empty: any)
  /// Stored with every gait (the formulation and contact groups, tol and max_iter).
  bool stored = false;
  /// A command-line flag (the contact group comes from the robot instead).
  bool flag = true;
  /// The default (a default-constructed GaitOptions' value) as text.
  std::string default_text;
  /// The field's value as text, and set from text (ModelError if unparsable).
  std::function<std::string(const GaitOptions&)> get;
  std::function<void(GaitOptions&, const std::string&)> set;
  /// Address of the field in `o` (for tests: every field appears exactly once).
  std::function<const void*(const GaitOptions& o)> address;
};

/// Every field of GaitOptions, once, in declaration order (FormulationOptions first).
const std::vector<OptionDescriptor>& optionDescriptors();

/// Ipopt options from a developer override text "name=value,name=value" (the
/// GAITOPT_IPOPT environment variable): each name gets the "ipopt." prefix; values that
/// parse as numbers are numbers (integers unless they contain '.', 'e' or 'E'), others
/// strings; items without '=' are skipped.
casadi::Dict parseIpoptOverrides(const std::string& text);

}  // namespace hzd
