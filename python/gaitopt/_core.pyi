"""
gaitopt compiled core: robot model, dynamics and HZD optimization (C++)
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['BodyMass', 'DomainGuess', 'DomainTrajectory', 'GaitOptions', 'GaitProblem', 'GaitResult', 'ImpactResult', 'MirrorMap', 'ModelError', 'ModelSummary', 'RobotModel', 'bezier', 'frame_jacobian', 'impact_map', 'inverse_dynamics', 'mass_matrix', 'summarize', 'symbolic_center_of_mass', 'symbolic_frame_placement', 'symbolic_inverse_dynamics']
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
class GaitOptions:
    """
    Options of the HZD gait problem (see docs/hzd.md).
    """
    collocation: str
    derivatives: str
    left_sole: str
    normalize_by_distance: bool
    phase: str
    right_sole: str
    warm_mu_strategy: str
    def __init__(self) -> None:
        ...
    def mesh_fractions(self) -> list[float]:
        ...
    def validate(self) -> None:
        """
        Raise ModelError on an out-of-range option.
        """
    @property
    def bezier_bound_margin(self) -> float:
        ...
    @bezier_bound_margin.setter
    def bezier_bound_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def clearance(self) -> float:
        ...
    @clearance.setter
    def clearance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def degree(self) -> int:
        ...
    @degree.setter
    def degree(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def foot_separation(self) -> float:
        ...
    @foot_separation.setter
    def foot_separation(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def linear_solver_threads(self) -> int:
        ...
    @linear_solver_threads.setter
    def linear_solver_threads(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_iter(self) -> int:
        ...
    @max_iter.setter
    def max_iter(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_step_time(self) -> float:
        ...
    @max_step_time.setter
    def max_step_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mesh_grading(self) -> float:
        ...
    @mesh_grading.setter
    def mesh_grading(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_normal_force(self) -> float:
        ...
    @min_normal_force.setter
    def min_normal_force(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_step_time(self) -> float:
        ...
    @min_step_time.setter
    def min_step_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mu(self) -> float:
        ...
    @mu.setter
    def mu(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def nodes(self) -> int:
        ...
    @nodes.setter
    def nodes(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def output_gain(self) -> float:
        ...
    @output_gain.setter
    def output_gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def print_level(self) -> int:
        ...
    @print_level.setter
    def print_level(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def reg_acceleration(self) -> float:
        ...
    @reg_acceleration.setter
    def reg_acceleration(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sole_half_length(self) -> float:
        ...
    @sole_half_length.setter
    def sole_half_length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sole_half_width(self) -> float:
        ...
    @sole_half_width.setter
    def sole_half_width(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def state_phase_min_speed(self) -> float:
        ...
    @state_phase_min_speed.setter
    def state_phase_min_speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_width(self) -> float:
        ...
    @step_width.setter
    def step_width(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_width_weight(self) -> float:
        ...
    @step_width_weight.setter
    def step_width_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tol(self) -> float:
        ...
    @tol.setter
    def tol(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def warm_mu_init(self) -> float:
        ...
    @warm_mu_init.setter
    def warm_mu_init(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def warm_mu_init_slower(self) -> float:
        ...
    @warm_mu_init_slower.setter
    def warm_mu_init_slower(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def warm_retry_mu_init(self) -> float:
        ...
    @warm_retry_mu_init.setter
    def warm_retry_mu_init(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def warm_stall_change(self) -> float:
        ...
    @warm_stall_change.setter
    def warm_stall_change(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def warm_watchdog_trials(self) -> int:
        ...
    @warm_watchdog_trials.setter
    def warm_watchdog_trials(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def warm_watchdog_trigger(self) -> int:
        ...
    @warm_watchdog_trigger.setter
    def warm_watchdog_trigger(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw_friction(self) -> float:
        ...
    @yaw_friction.setter
    def yaw_friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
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
    variant: str
    def __init__(self) -> None:
        ...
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
    def status(self) -> str:
        ...
    @property
    def success(self) -> bool:
        ...
    @property
    def two_domain(self) -> bool:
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
    def __init__(self, robot: RobotModel, options: GaitOptions) -> None:
        ...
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
    def variant_for(self, vx: typing.SupportsFloat | typing.SupportsIndex, vy: typing.SupportsFloat | typing.SupportsIndex) -> str:
        ...
    @property
    def options(self) -> GaitOptions:
        ...
class MirrorMap:
    @staticmethod
    def from_joint_names(names: collections.abc.Sequence[str]) -> MirrorMap:
        ...
    @staticmethod
    def wrench(w: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[6, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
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
class ImpactResult:
    @property
    def impulse(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def v_plus(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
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
def mass_matrix(robot: RobotModel, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    ...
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
