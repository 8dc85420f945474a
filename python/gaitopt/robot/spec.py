"""The robot loader: :func:`load_robot` -> :class:`RobotSpec` (pure Python: numpy + PyYAML).

RL, evaluation and optimizer code use :func:`load_robot` to get the per-joint tables
(limits, gains, armature, ...) in the canonical joint order, without any simulator.

Notation: ``n`` is the number of actuated (revolute) joints, taken from the params file
(23 for ``humanoid23``); every per-joint array is shape ``(n,)`` in
:attr:`RobotSpec.joint_names` order.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from gaitopt.robot.describe import DESCRIPTION_FILE
from gaitopt.robot.errors import RobotError
from gaitopt.robot.importer import import_robot
from gaitopt.robot.mirror import joint_mirror, mirror_states
from gaitopt.robot.params import PARAMS_FILE, expand_params, read_params, standing_base_height

__all__ = ["DEFAULT_ROBOT", "ENV_ROBOTS", "RobotSpec", "default_robot_dir", "load_robot"]

DEFAULT_ROBOT = "humanoid23"
ENV_ROBOTS = "GAITOPT_ROBOTS"


@dataclass(frozen=True, eq=False)
class RobotSpec:
    """Everything RL / eval code needs about the robot, simulator-free.

    All arrays are read-only float64 of shape ``(n,)`` in ``joint_names``
    order (``n = len(joint_names)``), except where stated.
    """

    name: str
    robot_dir: Path
    joint_names: tuple[str, ...]
    joint_axes: tuple[str, ...]  # "x"/"y"/"z" per joint
    torque_limit: np.ndarray  # N m (paper Table I)
    q_min: np.ndarray  # rad
    q_max: np.ndarray  # rad
    v_max: np.ndarray  # rad/s
    armature: np.ndarray  # kg m^2 (reflected rotor inertia)
    damping: np.ndarray  # N m s/rad
    kp: np.ndarray  # N m/rad
    kd: np.ndarray  # N m s/rad
    standing_q: np.ndarray  # rad, nominal standing pose
    standing_base_height: float  # m, pelvis origin z when standing on flat ground
    mirror_perm: np.ndarray  # (n,) int: joint i of the mirrored robot is joint mirror_perm[i]
    mirror_sign: np.ndarray  # (n,) +-1: q_mirrored = mirror_sign * q[mirror_perm]
    urdf_path: Path
    mjcf_path: Path
    params_path: Path
    total_mass: float  # kg
    sole_half_extents: np.ndarray  # (3,) m: half length x, half width y, half thickness z
    friction: float  # sliding friction coefficient
    timestep: float  # s
    base_link: str
    sole_frames: tuple[str, str]  # (left, right)
    hand_frames: tuple[str, ...]  # (left, right); () for a robot without arms
    head_frame: str | None  # None for a robot without a head frame
    head_top_frame: str
    frame_names: tuple[str, ...]  # all named frames
    link_names: tuple[str, ...]  # all bodies, depth-first
    model_hash: str  # sha256 hex of params.yaml + URDF + MJCF bytes (robot.yaml: + source URDF)
    # Froude scaling of the gait option defaults and naturalness targets (docs/naturalness.md):
    # 1 for our generator's human-sized robots; imported: leg length / 0.87 m (robot.yaml
    # gait_scale overrides); gait_options: robot.yaml's GaitOptions defaults.
    gait_scale: float = 1.0
    gait_options: Mapping[str, Any] = field(default_factory=dict)
    leg_length: float = float("nan")  # m, hip joint over the sole, zero configuration (imported)
    height: float = float("nan")  # m, head_top over the sole, zero configuration (imported)

    @property
    def nu(self) -> int:
        """Number of actuated joints."""
        return len(self.joint_names)

    def mirror(self, q: np.ndarray) -> np.ndarray:
        """Mirror joint-space vectors about the x-z plane.

        Args:
            q: (..., n) joint positions / velocities / torques.
        Returns:
            (..., n) mirrored array (left <-> right; roll and yaw negated).
        """
        q = np.asarray(q)
        return q[..., self.mirror_perm] * self.mirror_sign

    def mirror_states(self, X: np.ndarray) -> np.ndarray:
        """Mirror (..., 6 + n) configurations / velocities (:func:`gaitopt.robot.mirror.mirror_states`)."""
        return mirror_states(self, X)


#: The gaitopt package directory (it holds ``robots/`` in a non-editable install).
_PACKAGE_DIR = Path(__file__).resolve().parents[1]


def _repo_root() -> Path:
    return Path(__file__).resolve().parents[3]


def default_robot_dir(name: str = DEFAULT_ROBOT) -> Path:
    """Directory of the bundled robot ``name``.

    ``$GAITOPT_ROBOTS/<name>`` if the environment variable ``GAITOPT_ROBOTS``
    is set (a directory holding robot folders), else ``<repo>/robots/<name>``
    with the repo root located relative to this package, else the copy installed
    inside the package (``gaitopt/robots``, non-editable installs).
    """
    env = os.environ.get(ENV_ROBOTS)
    root = Path(env) if env else _repo_root() / "robots"
    if not env and not (root / name).is_dir():
        # a non-editable install: the robots are shipped inside the package
        root = _PACKAGE_DIR / "robots"
    return (root / name).resolve()


def _resolve_dir(path: str | os.PathLike | None) -> Path:
    if path is None:
        return default_robot_dir()
    p = Path(path)
    if not p.is_absolute() and not p.exists():
        for base in (_repo_root(), _PACKAGE_DIR):  # repo, installed copy
            if (base / p).exists():
                p = base / p
                break
        else:
            if len(p.parts) == 1 and default_robot_dir(p.name).is_dir():  # a bundled robot's name: "g1"
                p = default_robot_dir(p.name)
    return p.resolve()


def _ro(x: Sequence[float], dtype=float) -> np.ndarray:
    arr = np.array(x, dtype=dtype)
    arr.flags.writeable = False
    return arr


def load_robot(path: str | os.PathLike | None = None) -> RobotSpec:
    """Load a robot directory (default: the bundled ``robots/humanoid23``).

    A directory with ``robot.yaml`` is imported from its URDF (:mod:`gaitopt.robot.importer`),
    one with ``params.yaml`` is our generator's.

    Args:
        path: robot directory, or the name of a bundled robot (``"g1"``).  ``None`` ->
            :func:`default_robot_dir`.  A
            relative path is taken relative to the working directory, or
            to the repository root if it does not exist there (so
            ``load_robot("robots/humanoid23")`` works from anywhere).
    Returns:
        A frozen :class:`RobotSpec`.
    Raises:
        RobotError: missing directory, missing/malformed params.yaml, or
            missing generated URDF/MJCF (one-line message).
    """
    d = _resolve_dir(path)
    if (d / DESCRIPTION_FILE).is_file():  # a robot imported from its own URDF (robot.yaml)
        fields = import_robot(d)
        ro = {
            k: _ro(v, np.int64 if k == "mirror_perm" else float) for k, v in fields.items() if isinstance(v, np.ndarray)
        }
        return RobotSpec(**{**fields, **ro})
    params = read_params(d)
    desc = expand_params(params)
    params_path = d / PARAMS_FILE
    urdf = d / f"{desc.name}.urdf"
    mjcf = d / f"{desc.name}.xml"
    h = hashlib.sha256()
    for f in (params_path, urdf, mjcf):
        if not f.is_file():
            raise RobotError(f"generated file missing: {f} (run: python -m gaitopt.robot.modelgen {d})")
        h.update(f.read_bytes())
    sides = [str(s) for s in params["sides"]]
    mirror = joint_mirror([j.name for j in desc.joints], [j.axis for j in desc.joints], sides)
    frames = {f.name for f in desc.frames}
    hands = tuple(f"{s}_hand" for s in sides)
    if not any(h in frames for h in hands):
        hands = ()  # a robot without arms (e.g. robots/rabbit)
    head = "head" if "head" in frames else None  # None: a robot without a head
    for fn in hands + ((head,) if head else ()) + ("head_top",):
        if fn not in frames:
            raise RobotError(f"params.frames: required frame '{fn}' missing")
    J = desc.joints
    return RobotSpec(
        name=desc.name,
        robot_dir=d,
        joint_names=tuple(j.name for j in J),
        joint_axes=tuple(j.axis for j in J),
        torque_limit=_ro([j.torque for j in J]),
        q_min=_ro([j.lower for j in J]),
        q_max=_ro([j.upper for j in J]),
        v_max=_ro([j.velocity for j in J]),
        armature=_ro([j.armature for j in J]),
        damping=_ro([j.damping for j in J]),
        kp=_ro([j.kp for j in J]),
        kd=_ro([j.kd for j in J]),
        standing_q=_ro(desc.standing_q),
        standing_base_height=standing_base_height(desc),
        mirror_perm=_ro(mirror.perm, np.int64),
        mirror_sign=_ro(mirror.sign),
        urdf_path=urdf,
        mjcf_path=mjcf,
        params_path=params_path,
        total_mass=float(sum(b.mass for b in desc.bodies)),
        sole_half_extents=_ro([0.5 * s for s in desc.sole_size]),
        friction=float(desc.contact["friction"][0]),
        timestep=float(desc.simulation["timestep"]),
        base_link=desc.base,
        sole_frames=tuple(desc.sole_frame),
        hand_frames=hands,
        head_frame=head,
        head_top_frame="head_top",
        frame_names=tuple(f.name for f in desc.frames),
        link_names=tuple(b.name for b in desc.bodies),
        model_hash=h.hexdigest(),
    )
