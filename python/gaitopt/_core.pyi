"""
gaitopt compiled core: robot model, dynamics and HZD optimization (C++)
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['BodyMass', 'DomainGuess', 'DomainTrajectory', 'GaitOptions', 'GaitProblem', 'GaitResult', 'ImpactResult', 'MirrorMap', 'ModelError', 'ModelSummary', 'OptionDescriptor', 'PhaseKind', 'RobotModel', 'StartKind', 'Variant', 'add_kernel_dir', 'bezier', 'frame_jacobian', 'impact_map', 'inverse_dynamics', 'kernel_cache_dir', 'kernel_search_path', 'mass_matrix', 'option_descriptors', 'package_kernel_dir', 'summarize', 'symbolic_center_of_mass', 'symbolic_frame_placement', 'symbolic_inverse_dynamics']
class ModelError(ValueError):
    pass
class RobotModel:
    """
    Floating-base robot from a URDF: q = [p(3), yaw, pitch, roll, joints(nu)], nq == nv == 6 + nu, qdot == v.
    """
    @staticmethod
    def from_urdf(urdf_path: str, required_joints: collections.abc.Sequence[str] = [], armature: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] = ...) -> RobotModel:
        """
        Load a URDF; raises ModelError (one line) on any problem.
        """
    def actuation_matrix(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    def configuration(self, joints: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], base: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] = ...) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def has_frame(self, name: str) -> bool:
        ...
    def joint_index(self, name: str) -> int:
        ...
    def neutral(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def armature(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def effort_limit(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def joint_names(self) -> list[str]:
        ...
    @property
    def nq(self) -> int:
        ...
    @property
    def nu(self) -> int:
        ...
    @property
    def nv(self) -> int:
        ...
    @property
    def position_lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def position_upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def total_mass(self) -> float:
        ...
    @property
    def urdf_path(self) -> str:
        ...
    @property
    def velocity_limit(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class BodyMass:
    @property
    def mass(self) -> float:
        ...
    @property
    def name(self) -> str:
        ...
class ModelSummary:
    @property
    def armature(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def bodies(self) -> list[BodyMass]:
        ...
    @property
    def com_height(self) -> float:
        ...
    @property
    def effort(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def height(self) -> float:
        ...
    @property
    def joint_names(self) -> list[str]:
        ...
    @property
    def lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def nq(self) -> int:
        ...
    @property
    def nu(self) -> int:
        ...
    @property
    def nv(self) -> int:
        ...
    @property
    def total_mass(self) -> float:
        ...
    @property
    def upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def urdf_path(self) -> str:
        ...
    @property
    def velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class ImpactResult:
    @property
    def impulse(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def v_plus(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class MirrorMap:
    @staticmethod
    def from_joint_names(names: collections.abc.Sequence[str]) -> MirrorMap:
        ...
    @staticmethod
    def wrench(w: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[6, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    def __init__(self, perm: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], sign: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        """
        The map as (perm, sign): mirrored joint i takes joint perm[i] times sign[i]; ModelError unless an involution.
        """
    def joints(self, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def state(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def perm(self) -> list[int]:
        ...
    @property
    def sign(self) -> list[float]:
        ...
class OptionDescriptor:
    """
    One field of GaitOptions (see option_descriptors()).
    """
    def __repr__(self) -> str:
        ...
    @property
    def choices(self) -> list[str]:
        """
        admissible values of a 'str' option (empty: any)
        """
    @property
    def default(self) -> typing.Any:
        """
        the default value (typed)
        """
    @property
    def flag(self) -> bool:
        """
        a command-line flag
        """
    @property
    def group(self) -> str:
        """
        'formulation', 'contact', 'solver', 'warm_start' or 'derivatives'
        """
    @property
    def help(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def stored(self) -> bool:
        """
        stored with every gait (formulation, contact, tol, max_iter)
        """
    @property
    def type(self) -> str:
        """
        'int', 'float', 'bool' or 'str'
        """
class GaitOptions:
    """
    Options of the HZD gait problem (see docs/hzd.md): the formulation (stored with each gait) and the solver's; attributes as listed by option_descriptors().
    """
    def __init__(self) -> None:
        ...
    def mesh_fractions(self) -> list[float]:
        ...
    def step_time_bounds(self, vx: typing.SupportsFloat | typing.SupportsIndex, vy: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> tuple[float, float]:
        """
        (lo, hi) [s] of each step duration at the command (vx, vy): [min_step_time, max_step_time], in the human style narrowed by the walk-ratio window.
        """
    def validate(self) -> None:
        """
        Raise ModelError on an out-of-range option.
        """
    @property
    def arm_swing_gain(self) -> float:
        """
        human style: shoulder pitch per half hip-pitch difference of the arm-swing cost (formulation, stored)
        """
    @arm_swing_gain.setter
    def arm_swing_gain(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def arm_swing_weight(self) -> float:
        """
        human style: weight of the arm-swing cost (shoulder pitch against the legs; 0 = off) (formulation, stored)
        """
    @arm_swing_weight.setter
    def arm_swing_weight(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def bezier_bound_margin(self) -> float:
        """
        Bezier coefficient bounds: joint limits widened by this fraction of the range (default 0) (formulation, stored)
        """
    @bezier_bound_margin.setter
    def bezier_bound_margin(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def clearance(self) -> float:
        """
        m, swing sole height at mid-step (formulation, stored)
        """
    @clearance.setter
    def clearance(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def cold_coarse_nodes(self) -> int:
        """
        cold starts of two-domain time-phase gaits solve a mesh of this many nodes first (default 8; 0: off) (solver)
        """
    @cold_coarse_nodes.setter
    def cold_coarse_nodes(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def collocation(self) -> str:
        """
        trapezoidal | hermite-simpson (formulation, stored)
        """
    @collocation.setter
    def collocation(self, arg1: str) -> None:
        ...
    @property
    def degree(self) -> int:
        """
        Bezier degree of the virtual constraints (5..7) (formulation, stored)
        """
    @degree.setter
    def degree(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def derivatives(self) -> str:
        """
        Jacobian/Hessian evaluation: auto (compiled node kernels if cached, else vm; default) | compiled (compile missing kernels first, ~1 min once) | vm (CasADi's VM) | vm-split (derivatives)
        """
    @derivatives.setter
    def derivatives(self, arg1: str) -> None:
        ...
    @property
    def elbow_flexion_max(self) -> float:
        """
        deg, human style: elbow flexion in [0, max] (formulation, stored)
        """
    @elbow_flexion_max.setter
    def elbow_flexion_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def foot_separation(self) -> float:
        """
        m, minimum lateral distance of the soles (formulation, stored)
        """
    @foot_separation.setter
    def foot_separation(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def hip_yaw_max(self) -> float:
        """
        deg, human style: |hip yaw| bound (formulation, stored)
        """
    @hip_yaw_max.setter
    def hip_yaw_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def left_sole(self) -> str:
        """
        frame of the left sole (contact, stored)
        """
    @left_sole.setter
    def left_sole(self, arg1: str) -> None:
        ...
    @property
    def linear_solver_threads(self) -> int:
        """
        BLAS threads under MUMPS (0: the library's default) (solver)
        """
    @linear_solver_threads.setter
    def linear_solver_threads(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_iter(self) -> int:
        """
        Ipopt iteration limit (solver, stored)
        """
    @max_iter.setter
    def max_iter(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_step_time(self) -> float:
        """
        s, upper bound of each step duration (formulation, stored)
        """
    @max_step_time.setter
    def max_step_time(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mesh_grading(self) -> float:
        """
        node spacing: 0 uniform .. 1 Chebyshev (shorter intervals at lift-off/touchdown) (formulation, stored)
        """
    @mesh_grading.setter
    def mesh_grading(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_normal_force(self) -> float:
        """
        N, stance normal force lower bound (formulation, stored)
        """
    @min_normal_force.setter
    def min_normal_force(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_step_time(self) -> float:
        """
        s, lower bound of each step duration (formulation, stored)
        """
    @min_step_time.setter
    def min_step_time(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mu(self) -> float:
        """
        friction coefficient (formulation, stored)
        """
    @mu.setter
    def mu(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def nodes(self) -> int:
        """
        collocation nodes per domain (formulation, stored)
        """
    @nodes.setter
    def nodes(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def normalize_by_distance(self) -> bool:
        """
        divide the cost by the distance of the cycle (formulation, stored)
        """
    @normalize_by_distance.setter
    def normalize_by_distance(self, arg1: bool) -> None:
        ...
    @property
    def output_gain(self) -> float:
        """
        1/s, gain eps of the output dynamics (formulation, stored)
        """
    @output_gain.setter
    def output_gain(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def pelvis_pitch_max(self) -> float:
        """
        deg, human style: |pelvis pitch| bound (formulation, stored)
        """
    @pelvis_pitch_max.setter
    def pelvis_pitch_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def pelvis_roll_max(self) -> float:
        """
        deg, human style: |pelvis roll| bound (formulation, stored)
        """
    @pelvis_roll_max.setter
    def pelvis_roll_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def pelvis_yaw_max(self) -> float:
        """
        deg, human style: |pelvis yaw| bound (formulation, stored)
        """
    @pelvis_yaw_max.setter
    def pelvis_yaw_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def phase(self) -> str:
        """
        auto (default: state if |vx| >= state_phase_min_speed, else time) | state (HZD, hip progression) | time (formulation, stored)
        """
    @phase.setter
    def phase(self, arg1: str) -> None:
        ...
    @property
    def print_level(self) -> int:
        """
        Ipopt print level (0..12) (solver)
        """
    @print_level.setter
    def print_level(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def reg_acceleration(self) -> float:
        """
        weight of the acceleration regularisation against the torque cost (formulation, stored)
        """
    @reg_acceleration.setter
    def reg_acceleration(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def right_sole(self) -> str:
        """
        frame of the right sole (contact, stored)
        """
    @right_sole.setter
    def right_sole(self, arg1: str) -> None:
        ...
    @property
    def shoulder_abduction_max(self) -> float:
        """
        deg, human style: shoulder roll in [0, max] away from the body (formulation, stored)
        """
    @shoulder_abduction_max.setter
    def shoulder_abduction_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shoulder_yaw_max(self) -> float:
        """
        deg, human style: |shoulder yaw| bound (formulation, stored)
        """
    @shoulder_yaw_max.setter
    def shoulder_yaw_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sole_half_length(self) -> float:
        """
        m, half length of the sole (CoP bound) (contact, stored)
        """
    @sole_half_length.setter
    def sole_half_length(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sole_half_width(self) -> float:
        """
        m, half width of the sole (CoP bound) (contact, stored)
        """
    @sole_half_width.setter
    def sole_half_width(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def state_phase_min_speed(self) -> float:
        """
        m/s, |vx| from which phase auto uses the state phase (solver)
        """
    @state_phase_min_speed.setter
    def state_phase_min_speed(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_width(self) -> float:
        """
        m, target step width of step_width_weight (default 0.18, hip width) (formulation, stored)
        """
    @step_width.setter
    def step_width(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_width_max(self) -> float:
        """
        m, human style: step width bound at touchdown of vy = 0 gaits (0 = none) (formulation, stored)
        """
    @step_width_max.setter
    def step_width_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_width_weight(self) -> float:
        """
        weight of the step-width cost ((width - step_width) / 0.1 m)^2 (0 = off) (formulation, stored)
        """
    @step_width_weight.setter
    def step_width_weight(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def style(self) -> str:
        """
        human (default: posture, knee, step width and walk-ratio terms, docs/hzd.md) | torque (pure torque cost) (formulation, stored)
        """
    @style.setter
    def style(self, arg1: str) -> None:
        ...
    @property
    def swing_knee_min(self) -> float:
        """
        deg, human style: swing knee flexion at 40 % of the step (>=) (formulation, stored)
        """
    @swing_knee_min.setter
    def swing_knee_min(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tol(self) -> float:
        """
        Ipopt tolerance (solver, stored)
        """
    @tol.setter
    def tol(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def torso_pitch_max(self) -> float:
        """
        deg, human style: |torso pitch| bound (formulation, stored)
        """
    @torso_pitch_max.setter
    def torso_pitch_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def torso_roll_max(self) -> float:
        """
        deg, human style: |torso roll| bound (formulation, stored)
        """
    @torso_roll_max.setter
    def torso_roll_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def torso_yaw_max(self) -> float:
        """
        deg, human style: |torso yaw| bound (formulation, stored)
        """
    @torso_yaw_max.setter
    def torso_yaw_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def walk_ratio_lateral(self) -> float:
        """
        m/s, human style: the walk-ratio lower bound fades out as |vy| grows to this (formulation, stored)
        """
    @walk_ratio_lateral.setter
    def walk_ratio_lateral(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def walk_ratio_max(self) -> float:
        """
        m per step/min, human style: upper end of the walk-ratio window (formulation, stored)
        """
    @walk_ratio_max.setter
    def walk_ratio_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def walk_ratio_min(self) -> float:
        """
        m per step/min, human style: lower end of the walk-ratio window of the step time (formulation, stored)
        """
    @walk_ratio_min.setter
    def walk_ratio_min(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def walk_ratio_speed(self) -> float:
        """
        m/s, human style: below this |vx| the walk-ratio window fades out (formulation, stored)
        """
    @walk_ratio_speed.setter
    def walk_ratio_speed(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def warm_mu_init(self) -> float:
        """
        initial barrier parameter of those warm starts (default 1e-7) (warm_start)
        """
    @warm_mu_init.setter
    def warm_mu_init(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def warm_mu_init_slower(self) -> float:
        """
        the same at a slower command than the source's (default 0: warm_mu_init) (warm_start)
        """
    @warm_mu_init_slower.setter
    def warm_mu_init_slower(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def warm_mu_strategy(self) -> str:
        """
        barrier strategy of warm starts at a new command: monotone (default) | adaptive (warm_start)
        """
    @warm_mu_strategy.setter
    def warm_mu_strategy(self, arg1: str) -> None:
        ...
    @property
    def warm_retry_mu_init(self) -> float:
        """
        a warm start from a smaller mu that stalls restarts with this one (default 1e-6; 0: no guard) (warm_start)
        """
    @warm_retry_mu_init.setter
    def warm_retry_mu_init(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def warm_stall_change(self) -> float:
        """
        relative change of the constraint violation that the stall guard counts as none (default 0.01) (warm_start)
        """
    @warm_stall_change.setter
    def warm_stall_change(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def warm_watchdog_trials(self) -> int:
        """
        warm starts: iterations the watchdog may try (default 6; 0: Ipopt's 3) (warm_start)
        """
    @warm_watchdog_trials.setter
    def warm_watchdog_trials(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def warm_watchdog_trigger(self) -> int:
        """
        warm starts: shortened steps before Ipopt's watchdog tries full steps (default 2; 0: Ipopt's 10) (warm_start)
        """
    @warm_watchdog_trigger.setter
    def warm_watchdog_trigger(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw_friction(self) -> float:
        """
        m, |m_z| <= yaw_friction * f_z (formulation, stored)
        """
    @yaw_friction.setter
    def yaw_friction(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class PhaseKind:
    """
    Phase variable of the virtual constraints.
    
    Members:
    
      time
    
      state
    """
    __members__: typing.ClassVar[dict[str, PhaseKind]]
    state: typing.ClassVar[PhaseKind]
    time: typing.ClassVar[PhaseKind]
    @typing.overload
    def __eq__(self, other: PhaseKind) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: PhaseKind) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class StartKind:
    """
    How a solve started (GaitResult.start); each kind has its own Ipopt instance per variant.
    
    Members:
    
      cold
    
      resolve
    
      new_command
    
      lifted
    
      slower
    
      retry
    """
    __members__: typing.ClassVar[dict[str, StartKind]]
    cold: typing.ClassVar[StartKind]
    lifted: typing.ClassVar[StartKind]
    new_command: typing.ClassVar[StartKind]
    resolve: typing.ClassVar[StartKind]
    retry: typing.ClassVar[StartKind]
    slower: typing.ClassVar[StartKind]
    @typing.overload
    def __eq__(self, other: StartKind) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: StartKind) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Variant:
    """
    An NLP variant of the gait problem: domains (1: one step, mirrored; 2), phase and direction (+1/-1 for the state phase, 0 for time). Text form '1d-time', '2d-state+', ...; '' (falsy) is no variant.
    """
    phase: PhaseKind
    @staticmethod
    def parse(text: str) -> Variant:
        ...
    def __bool__(self) -> bool:
        ...
    def __eq__(self, arg0: typing.Any) -> bool:
        ...
    def __format__(self, arg0: str) -> typing.Any:
        ...
    def __getstate__(self) -> str:
        ...
    def __hash__(self) -> int:
        ...
    @typing.overload
    def __init__(self) -> None:
        ...
    @typing.overload
    def __init__(self, text: str) -> None:
        """
        From the text form ('1d-time', '2d-state+', '1d-state-'; '' is no variant); ModelError otherwise.
        """
    @typing.overload
    def __init__(self, domains: typing.SupportsInt | typing.SupportsIndex, phase: PhaseKind, direction: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    def __lt__(self, arg0: Variant) -> bool:
        ...
    def __ne__(self, arg0: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: str) -> None:
        ...
    def __str__(self) -> str:
        ...
    def can_warm(self, source: Variant) -> bool:
        """
        Whether a result of variant `source` gives this one a primal-dual warm start: the same variant, or the one-step variant of the same phase (through its lift) when this one has two domains.
        """
    def lifts_from(self, source: Variant) -> bool:
        """
        Whether a result of `source` reaches this variant through a lift.
        """
    def with_domains(self, domains: typing.SupportsInt | typing.SupportsIndex) -> Variant:
        ...
    @property
    def direction(self) -> int:
        ...
    @direction.setter
    def direction(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def domains(self) -> int:
        ...
    @domains.setter
    def domains(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def state_phase(self) -> bool:
        ...
    @property
    def two_domain(self) -> bool:
        ...
class DomainGuess:
    def __init__(self, t: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], v: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> None:
        """
        t: (K,), q, v, a: (K, nq) node arrays of one domain.
        """
class DomainTrajectory:
    @property
    def a(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def a_mid(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def bezier(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def impulse(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def output_joints(self) -> list[int]:
        ...
    @property
    def phase_max(self) -> float:
        ...
    @property
    def phase_min(self) -> float:
        ...
    @property
    def phase_type(self) -> str:
        ...
    @property
    def q(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def q_mid(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def stance(self) -> str:
        ...
    @property
    def t(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def t_mid(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def u(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def u_mid(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def v(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def v_mid(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def v_minus(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def v_plus(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def wrench(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def wrench_mid(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
class GaitResult:
    def __init__(self) -> None:
        ...
    @property
    def build_time(self) -> float:
        """
        s, wall: building NLP variants, derivatives and Ipopt instances in this solve
        """
    @property
    def derivatives(self) -> str:
        ...
    @property
    def domains(self) -> list[DomainTrajectory]:
        ...
    @property
    def eval_time(self) -> float:
        ...
    @property
    def iterations(self) -> int:
        ...
    @property
    def lam_g(self) -> list[float]:
        ...
    @lam_g.setter
    def lam_g(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def lam_x(self) -> list[float]:
        ...
    @lam_x.setter
    def lam_x(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def lifted(self) -> bool:
        """
        a lifted point (two_domain_start), not a solution
        """
    @property
    def max_violation(self) -> float:
        ...
    @property
    def objective(self) -> float:
        ...
    @property
    def period(self) -> float:
        ...
    @property
    def retried(self) -> bool:
        ...
    @property
    def solve_time(self) -> float:
        ...
    @property
    def start(self) -> StartKind:
        """
        how the solve started
        """
    @property
    def status(self) -> str:
        ...
    @property
    def success(self) -> bool:
        ...
    @property
    def two_domain(self) -> bool:
        ...
    @property
    def variant(self) -> Variant:
        """
        the NLP variant of x, lam_g, lam_x (set from a Variant or its text)
        """
    @variant.setter
    def variant(self, arg1: Variant) -> None:
        ...
    @property
    def vx(self) -> float:
        ...
    @vx.setter
    def vx(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def vy(self) -> float:
        ...
    @vy.setter
    def vy(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def worst_constraint(self) -> str:
        ...
    @property
    def x(self) -> list[float]:
        ...
    @x.setter
    def x(self, arg0: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
class GaitProblem:
    """
    HZD gait NLP of a robot; each variant is built once and reused.
    """
    def __init__(self, robot: RobotModel, options: GaitOptions, mirror: MirrorMap | None = None) -> None:
        """
        mirror: the robot's left/right map (gaitopt.robot's RobotSpec mirror_perm / mirror_sign as MirrorMap(perm, sign)); None: derived from the joint names
        """
    def compile_kernels(self, vx: typing.SupportsFloat | typing.SupportsIndex, vy: typing.SupportsFloat | typing.SupportsIndex, progress: typing.Any = None) -> int:
        """
        Compile the derivative kernels that solves of (vx, vy) use and the cache lacks (GaitOptions.derivatives = 'compiled' does it at the first solve); returns the number of node functions compiled. progress(line) gets a line before the compile and one per compiled unit.
        """
    def constraint_functions(self, vx: typing.SupportsFloat | typing.SupportsIndex, vy: typing.SupportsFloat | typing.SupportsIndex, domain: typing.SupportsInt | typing.SupportsIndex) -> dict:
        """
        Serialized casadi.Functions (SX) of the constraint pieces of one domain of the variant for (vx, vy): node, first, phase, guard, impact, anchor, stance_hold.
        """
    def derivatives(self, vx: typing.SupportsFloat | typing.SupportsIndex, vy: typing.SupportsFloat | typing.SupportsIndex, x: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], lam_f: typing.SupportsFloat | typing.SupportsIndex, lam_g: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> dict:
        """
        g, the constraint Jacobian and the upper triangle of the Lagrangian Hessian at a scaled NLP point, as Ipopt gets them: {'g', 'jac': (rows, cols, values, shape), 'hess': (...), 'derivatives'}.
        """
    def kernel_keys(self, vx: typing.SupportsFloat | typing.SupportsIndex, vy: typing.SupportsFloat | typing.SupportsIndex) -> list[tuple[str, bool]]:
        """
        [(key, found)]: the cache keys of the derivative kernels that solves of (vx, vy) use, each with whether it is in the kernel cache or on the kernel search path (building the NLP variants, no compile).
        """
    def size(self, vx: typing.SupportsFloat | typing.SupportsIndex, vy: typing.SupportsFloat | typing.SupportsIndex) -> tuple[int, int]:
        """
        (number of variables, number of constraints)
        """
    def solve(self, vx: typing.SupportsFloat | typing.SupportsIndex, vy: typing.SupportsFloat | typing.SupportsIndex, guess: collections.abc.Sequence[DomainGuess] = [], warm: GaitResult = None, standing_q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] = ..., direct: bool = False) -> GaitResult:
        """
        Solve for (vx, vy); see GaitProblem::solve (direct: start the command's own variant from `guess`, no pre-solve)
        """
    def two_domain_start(self, one_step: GaitResult) -> GaitResult:
        """
        Primal-dual point of the two-domain variant at (vx, 0) from a converged one-step result (use as `warm` for a vy != 0 command)
        """
    def variant_for(self, vx: typing.SupportsFloat | typing.SupportsIndex, vy: typing.SupportsFloat | typing.SupportsIndex) -> Variant:
        """
        The NLP variant that solves of (vx, vy) use.
        """
    @property
    def options(self) -> GaitOptions:
        ...
def add_kernel_dir(dir: str) -> None:
    """
    Add a read-only directory of compiled kernels to the search path.
    """
def bezier(alpha: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], tau: typing.SupportsFloat | typing.SupportsIndex) -> tuple[float, float, float]:
    """
    (b, db/dtau, d2b/dtau2) of a Bezier polynomial.
    """
def frame_jacobian(robot: RobotModel, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], frame: str) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    ...
def impact_map(robot: RobotModel, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], v_minus: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], contact_frame: str, contact_dim: typing.SupportsInt | typing.SupportsIndex = 6) -> ImpactResult:
    """
    Rigid plastic impact of a frame: (v_plus (nv), impulse (contact_dim, LOCAL)).
    """
def inverse_dynamics(robot: RobotModel, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], v: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    tau = RNEA(q, v, a) + armature * a, dim nv (numeric Pinocchio).
    """
def kernel_cache_dir() -> str:
    """
    Directory that derivative kernels are compiled into: $GAITOPT_KERNEL_CACHE, else $XDG_CACHE_HOME/gaitopt/kernels, else ~/.cache/gaitopt/kernels.
    """
def kernel_search_path() -> list[str]:
    """
    Read-only kernel directories searched after the cache: the package's own (package_kernel_dir(), compiled at build time), those of add_kernel_dir, then $GAITOPT_KERNEL_PATH (':'-separated; 'none': no directory but the cache).
    """
def mass_matrix(robot: RobotModel, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    ...
def option_descriptors() -> list[OptionDescriptor]:
    """
    Every field of GaitOptions once, in declaration order: name, type, default, group, help, choices, stored, flag.
    """
def package_kernel_dir() -> str:
    """
    <directory of this module>/kernels: the kernels compiled when the package was built (on the kernel search path).
    """
def summarize(robot: RobotModel, top_frame: str, foot_frames: collections.abc.Sequence[str], joints: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] = ...) -> ModelSummary:
    """
    Masses, limits, height (top frame over lowest foot) and CoM height at `joints`.
    """
def symbolic_center_of_mass(robot: RobotModel) -> bytes:
    """
    Serialized casadi.Function com(q) -> c.
    """
def symbolic_frame_placement(robot: RobotModel, frame: str) -> bytes:
    """
    Serialized casadi.Function pose(q) -> (p, R).
    """
def symbolic_inverse_dynamics(robot: RobotModel) -> bytes:
    """
    Serialized casadi.Function rnea(q, v, a) -> tau built on casadi::SX.
    """
__version__: str = '0.1.0'
