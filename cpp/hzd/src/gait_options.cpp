// Options of the gait problem: names of the enums, range checks, the descriptor list and
// the GAITOPT_IPOPT override parser.
#include "hzd/gait_options.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <type_traits>

#include "hzd/robot_model.hpp"

namespace hzd {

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

namespace {

void check(bool ok, const std::string& what) {
  if (!ok) throw ModelError("invalid option: " + what);
}
std::string num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

}  // namespace

void FormulationOptions::validate() const {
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
  check(sole_half_length > 0.0 && sole_half_width > 0.0, "sole half extents must be > 0");
  check(style == "human" || style == "torque", "style must be 'human' or 'torque', got '" + style + "'");
  for (const auto& [name, v] : {std::pair<const char*, double>{"pelvis_roll_max", pelvis_roll_max},
                                {"pelvis_pitch_max", pelvis_pitch_max}, {"pelvis_yaw_max", pelvis_yaw_max},
                                {"torso_roll_max", torso_roll_max}, {"torso_yaw_max", torso_yaw_max},
                                {"torso_pitch_max", torso_pitch_max}, {"hip_yaw_max", hip_yaw_max},
                                {"shoulder_abduction_max", shoulder_abduction_max},
                                {"shoulder_yaw_max", shoulder_yaw_max},
                                {"elbow_flexion_max", elbow_flexion_max}})
    check(v > 0.0 && v <= 180.0, std::string(name) + " must be in (0, 180] deg, got " + num(v));
  check(arm_swing_weight >= 0.0, "arm_swing_weight must be >= 0, got " + num(arm_swing_weight));
  check(arm_swing_gain >= 0.0 && arm_swing_gain <= 5.0,
        "arm_swing_gain must be in [0, 5], got " + num(arm_swing_gain));
  check(swing_knee_min >= 0.0 && swing_knee_min < 150.0,
        "swing_knee_min must be in [0, 150) deg, got " + num(swing_knee_min));
  check(step_width_max >= 0.0 && step_width_max <= 1.0,
        "step_width_max must be in [0, 1] m, got " + num(step_width_max));
  check(walk_ratio_min > 0.0 && walk_ratio_min < walk_ratio_max && walk_ratio_max < 0.1,
        "walk ratio window must satisfy 0 < min < max < 0.1 m per step/min, got [" +
            num(walk_ratio_min) + ", " + num(walk_ratio_max) + "]");
  check(walk_ratio_speed > 0.0, "walk_ratio_speed must be > 0, got " + num(walk_ratio_speed));
  check(walk_ratio_lateral > 0.0, "walk_ratio_lateral must be > 0, got " + num(walk_ratio_lateral));
  if (human()) {
    const auto [lo, hi] = stepTimeBounds(walk_ratio_speed);
    check(lo < hi, "the walk-ratio window [" + num(walk_ratio_min) + ", " + num(walk_ratio_max) +
                       "] leaves no step time within [min_step_time, max_step_time] at " +
                       num(walk_ratio_speed) + " m/s");
  }
}

std::pair<double, double> FormulationOptions::stepTimeBounds(double vx, double vy) const {
  double lo = min_step_time, hi = max_step_time;
  if (!human()) return {lo, hi};
  const double s = std::abs(vx), se = std::max(s, walk_ratio_speed);
  const double fade = std::min(1.0, s / walk_ratio_speed) *
                      std::max(0.0, 1.0 - std::abs(vy) / walk_ratio_lateral);
  const double wlo = std::sqrt(60.0 * walk_ratio_min / se), whi = std::sqrt(60.0 * walk_ratio_max / se);
  lo = std::max(lo, min_step_time + fade * (wlo - min_step_time));
  hi = std::min(hi, whi);
  // keep a non-empty interval (a window that misses [min, max] is refused by validate()
  // at walk_ratio_speed; faster commands can only shorten it)
  if (lo > hi - 0.01) lo = std::max(min_step_time, hi - 0.01);
  return {lo, hi};
}

void SolverOptions::validate() const {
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
  check(state_phase_min_speed >= 0.0, "state_phase_min_speed must be >= 0");
  check(cold_coarse_nodes == 0 || cold_coarse_nodes >= 4,
        "cold_coarse_nodes must be 0 (off) or >= 4, got " + std::to_string(cold_coarse_nodes));
}

std::vector<double> FormulationOptions::meshFractions() const {
  std::vector<double> s(nodes);
  for (int k = 0; k < nodes; ++k) {
    const double u = k / (nodes - 1.0);
    s[k] = (1.0 - mesh_grading) * u + mesh_grading * 0.5 * (1.0 - std::cos(M_PI * u));
  }
  s.front() = 0.0;
  s.back() = 1.0;
  return s;
}

// ---- descriptors -------------------------------------------------------------------------

namespace {

/// Text of a value and back, per field type.
std::string text(int v) { return std::to_string(v); }
std::string text(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}
std::string text(bool v) { return v ? "true" : "false"; }
std::string text(const std::string& v) { return v; }
std::string text(Collocation v) { return toString(v); }
std::string text(PhaseType v) { return toString(v); }

void parse(const std::string& name, const std::string& s, int& v) {
  char* end = nullptr;
  const long x = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0') throw ModelError("invalid option: " + name + " must be an integer, got '" + s + "'");
  v = static_cast<int>(x);
}
void parse(const std::string& name, const std::string& s, double& v) {
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0') throw ModelError("invalid option: " + name + " must be a number, got '" + s + "'");
  v = x;
}
void parse(const std::string& name, const std::string& s, bool& v) {
  if (s == "true" || s == "1" || s == "True") v = true;
  else if (s == "false" || s == "0" || s == "False") v = false;
  else throw ModelError("invalid option: " + name + " must be true or false, got '" + s + "'");
}
void parse(const std::string&, const std::string& s, std::string& v) { v = s; }
void parse(const std::string&, const std::string& s, Collocation& v) { v = collocationFromString(s); }
void parse(const std::string&, const std::string& s, PhaseType& v) { v = phaseFromString(s); }

template <class T> const char* typeName() {
  if constexpr (std::is_same_v<T, int>) return "int";
  else if constexpr (std::is_same_v<T, double>) return "float";
  else if constexpr (std::is_same_v<T, bool>) return "bool";
  else return "str";
}

/// The descriptor of field `pm` of the options struct S (a base of GaitOptions).
template <class S, class T>
OptionDescriptor field(T S::*pm, const std::string& name, const std::string& group,
                       const std::string& help, std::vector<std::string> choices = {}) {
  OptionDescriptor d;
  d.name = name;
  d.type = typeName<T>();
  d.group = group;
  d.help = help;
  d.choices = std::move(choices);
  d.stored = group == "formulation" || group == "contact" || name == "tol" || name == "max_iter";
  d.flag = group != "contact";
  d.default_text = text(GaitOptions{}.*pm);
  d.get = [pm](const GaitOptions& o) { return text(o.*pm); };
  d.set = [pm, name](GaitOptions& o, const std::string& s) { parse(name, s, o.*pm); };
  d.address = [pm](const GaitOptions& o) -> const void* { return &(o.*pm); };
  return d;
}

std::vector<OptionDescriptor> makeDescriptors() {
  using F = FormulationOptions;
  using S = SolverOptions;
  const std::string form = "formulation", contact = "contact", solver = "solver",
                    warm = "warm_start", deriv = "derivatives";
  return {
      field(&F::nodes, "nodes", form, "collocation nodes per domain"),
      field(&F::mesh_grading, "mesh_grading", form,
            "node spacing: 0 uniform .. 1 Chebyshev (shorter intervals at lift-off/touchdown)"),
      field(&F::degree, "degree", form, "Bezier degree of the virtual constraints (5..7)"),
      field(&F::collocation, "collocation", form, "trapezoidal | hermite-simpson",
            {"trapezoidal", "hermite-simpson"}),
      field(&F::phase, "phase", form,
            "auto (default: state if |vx| >= state_phase_min_speed, else time) | state (HZD, hip "
            "progression) | time",
            {"auto", "state", "time"}),
      field(&F::mu, "mu", form, "friction coefficient"),
      field(&F::min_normal_force, "min_normal_force", form, "N, stance normal force lower bound"),
      field(&F::yaw_friction, "yaw_friction", form, "m, |m_z| <= yaw_friction * f_z"),
      field(&F::clearance, "clearance", form, "m, swing sole height at mid-step"),
      field(&F::foot_separation, "foot_separation", form, "m, minimum lateral distance of the soles"),
      field(&F::min_step_time, "min_step_time", form, "s, lower bound of each step duration"),
      field(&F::max_step_time, "max_step_time", form, "s, upper bound of each step duration"),
      field(&F::bezier_bound_margin, "bezier_bound_margin", form,
            "Bezier coefficient bounds: joint limits widened by this fraction of the range (default 0)"),
      field(&F::output_gain, "output_gain", form, "1/s, gain eps of the output dynamics"),
      field(&F::reg_acceleration, "reg_acceleration", form,
            "weight of the acceleration regularisation against the torque cost"),
      field(&F::step_width_weight, "step_width_weight", form,
            "weight of the step-width cost ((width - step_width) / 0.1 m)^2 (0 = off)"),
      field(&F::step_width, "step_width", form,
            "m, target step width of step_width_weight (default 0.18, hip width)"),
      field(&F::normalize_by_distance, "normalize_by_distance", form,
            "divide the cost by the distance of the cycle"),
      field(&F::style, "style", form,
            "human (default: posture, knee, step width and walk-ratio terms, docs/hzd.md) | torque "
            "(pure torque cost)",
            {"human", "torque"}),
      field(&F::pelvis_roll_max, "pelvis_roll_max", form, "deg, human style: |pelvis roll| bound"),
      field(&F::pelvis_pitch_max, "pelvis_pitch_max", form, "deg, human style: |pelvis pitch| bound"),
      field(&F::pelvis_yaw_max, "pelvis_yaw_max", form, "deg, human style: |pelvis yaw| bound"),
      field(&F::torso_roll_max, "torso_roll_max", form, "deg, human style: |torso roll| bound"),
      field(&F::torso_yaw_max, "torso_yaw_max", form, "deg, human style: |torso yaw| bound"),
      field(&F::torso_pitch_max, "torso_pitch_max", form, "deg, human style: |torso pitch| bound"),
      field(&F::hip_yaw_max, "hip_yaw_max", form, "deg, human style: |hip yaw| bound"),
      field(&F::shoulder_abduction_max, "shoulder_abduction_max", form,
            "deg, human style: shoulder roll in [0, max] away from the body"),
      field(&F::shoulder_yaw_max, "shoulder_yaw_max", form, "deg, human style: |shoulder yaw| bound"),
      field(&F::elbow_flexion_max, "elbow_flexion_max", form, "deg, human style: elbow flexion in [0, max]"),
      field(&F::arm_swing_weight, "arm_swing_weight", form,
            "human style: weight of the arm-swing cost (shoulder pitch against the legs; 0 = off)"),
      field(&F::arm_swing_gain, "arm_swing_gain", form,
            "human style: shoulder pitch per half hip-pitch difference of the arm-swing cost"),
      field(&F::swing_knee_min, "swing_knee_min", form,
            "deg, human style: swing knee flexion at 40 % of the step (>=)"),
      field(&F::step_width_max, "step_width_max", form,
            "m, human style: step width bound at touchdown of vy = 0 gaits (0 = none)"),
      field(&F::walk_ratio_min, "walk_ratio_min", form,
            "m per step/min, human style: lower end of the walk-ratio window of the step time"),
      field(&F::walk_ratio_max, "walk_ratio_max", form,
            "m per step/min, human style: upper end of the walk-ratio window"),
      field(&F::walk_ratio_speed, "walk_ratio_speed", form,
            "m/s, human style: below this |vx| the walk-ratio window fades out"),
      field(&F::walk_ratio_lateral, "walk_ratio_lateral", form,
            "m/s, human style: the walk-ratio lower bound fades out as |vy| grows to this"),
      field(&F::left_sole, "left_sole", contact, "frame of the left sole"),
      field(&F::right_sole, "right_sole", contact, "frame of the right sole"),
      field(&F::sole_half_length, "sole_half_length", contact, "m, half length of the sole (CoP bound)"),
      field(&F::sole_half_width, "sole_half_width", contact, "m, half width of the sole (CoP bound)"),
      field(&S::state_phase_min_speed, "state_phase_min_speed", solver,
            "m/s, |vx| from which phase auto uses the state phase"),
      field(&S::warm_mu_strategy, "warm_mu_strategy", warm,
            "barrier strategy of warm starts at a new command: monotone (default) | adaptive",
            {"monotone", "adaptive"}),
      field(&S::warm_mu_init, "warm_mu_init", warm,
            "initial barrier parameter of those warm starts (default 1e-7)"),
      field(&S::warm_mu_init_slower, "warm_mu_init_slower", warm,
            "the same at a slower command than the source's (default 0: warm_mu_init)"),
      field(&S::warm_retry_mu_init, "warm_retry_mu_init", warm,
            "a warm start from a smaller mu that stalls restarts with this one (default 1e-6; 0: no guard)"),
      field(&S::warm_stall_change, "warm_stall_change", warm,
            "relative change of the constraint violation that the stall guard counts as none (default 0.01)"),
      field(&S::warm_watchdog_trigger, "warm_watchdog_trigger", warm,
            "warm starts: shortened steps before Ipopt's watchdog tries full steps (default 2; 0: Ipopt's 10)"),
      field(&S::warm_watchdog_trials, "warm_watchdog_trials", warm,
            "warm starts: iterations the watchdog may try (default 6; 0: Ipopt's 3)"),
      field(&S::derivatives, "derivatives", deriv,
            "Jacobian/Hessian evaluation: auto (compiled node kernels if cached, else vm; default) | "
            "compiled (compile missing kernels first, ~1 min once) | vm (CasADi's VM) | vm-split",
            {"auto", "compiled", "vm", "vm-split"}),
      field(&S::cold_coarse_nodes, "cold_coarse_nodes", solver,
            "cold starts of two-domain time-phase gaits solve a mesh of this many nodes first (default 8; 0: off)"),
      field(&S::max_iter, "max_iter", solver, "Ipopt iteration limit"),
      field(&S::tol, "tol", solver, "Ipopt tolerance"),
      field(&S::print_level, "print_level", solver, "Ipopt print level (0..12)"),
      field(&S::linear_solver_threads, "linear_solver_threads", solver,
            "BLAS threads under MUMPS (0: the library's default)"),
  };
}

}  // namespace

const std::vector<OptionDescriptor>& optionDescriptors() {
  static const std::vector<OptionDescriptor> list = makeDescriptors();
  return list;
}

casadi::Dict parseIpoptOverrides(const std::string& text) {
  casadi::Dict o;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) continue;
    const std::string name = "ipopt." + item.substr(0, eq), val = item.substr(eq + 1);
    char* end = nullptr;
    const double x = std::strtod(val.c_str(), &end);
    if (end && *end == '\0' && !val.empty()) {
      if (val.find_first_of(".eE") == std::string::npos) o[name] = static_cast<casadi_int>(x);
      else o[name] = x;
    } else {
      o[name] = val;
    }
  }
  return o;
}

}  // namespace hzd
