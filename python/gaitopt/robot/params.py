"""params.yaml: reading, validation and expansion into a model description.

``robots/<name>/params.yaml`` is the one description of a robot; :func:`expand_params`
expands its ``{side}`` templates and mirrors the right side (by the one mirror rule,
:mod:`gaitopt.robot.mirror`), and :func:`forward_kinematics` poses the expanded model.
The loader (:mod:`gaitopt.robot.spec`) and the model generator
(:mod:`gaitopt.robot.modelgen`) both read params.yaml through this module.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import yaml

from gaitopt.robot.errors import RobotError
from gaitopt.robot.mirror import flips
from gaitopt.robot.rotations import axis_rotation

__all__ = [
    "PARAMS_FILE",
    "AXES",
    "JointDesc",
    "BodyDesc",
    "FrameDesc",
    "ModelDesc",
    "read_params",
    "expand_params",
    "forward_kinematics",
    "standing_base_height",
]

PARAMS_FILE = "params.yaml"
#: Unit vectors for the axis letters used in params.yaml.
AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def read_params(robot_dir: str | os.PathLike) -> dict:
    """Parse ``<robot_dir>/params.yaml``.

    Raises:
        RobotError: missing directory / file, or malformed YAML.
    """
    d = Path(robot_dir)
    if not d.is_dir():
        raise RobotError(f"robot directory not found: {d}")
    f = d / PARAMS_FILE
    if not f.is_file():
        raise RobotError(f"{PARAMS_FILE} not found in {d}")
    try:
        data = yaml.safe_load(f.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        problem = getattr(exc, "problem", None) or type(exc).__name__
        raise RobotError(f"malformed {f}{where}: {problem}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise RobotError(f"cannot read {f}: {exc}") from None
    if not isinstance(data, dict):
        raise RobotError(f"malformed {f}: top level must be a mapping")
    return data


# --------------------------------------------------------------------------
# Expanded model description (shared with modelgen)
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class JointDesc:
    """One actuated revolute joint (right side already mirrored)."""

    name: str
    type: str  # key into params["joint_types"], e.g. "hip_pitch"
    axis: str  # "x", "y" or "z"
    lower: float
    upper: float
    velocity: float
    torque: float
    armature: float
    damping: float
    kp: float
    kd: float


@dataclass(frozen=True)
class BodyDesc:
    """One rigid body.  Vectors are tuples of 3 floats in the body frame,
    except ``origin`` (joint position in the parent frame)."""

    name: str
    parent: str | None  # None for the base
    joint: str | None  # joint name (None for the base)
    joint_type: str | None  # joint type key, "fixed", or None for the base
    origin: tuple[float, float, float]
    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float]  # principal moments about the CoM
    collision: tuple[dict, ...]  # {"capsule"/"sphere"/"box": {...}}


@dataclass(frozen=True)
class FrameDesc:
    """A named frame attached to a body (translation only, axes parallel)."""

    name: str
    parent: str
    origin: tuple[float, float, float]

    @property
    def is_body_frame(self) -> bool:
        """True when the frame is its parent body's own frame."""
        return self.name == self.parent


@dataclass(frozen=True)
class ModelDesc:
    """params.yaml after template expansion and mirroring.

    ``bodies`` are in depth-first order (parents before children, children
    in the order listed); ``joints`` are the actuated joints in that same
    order, which equals ``params["joint_order"]``.
    """

    name: str
    base: str
    bodies: tuple[BodyDesc, ...]
    joints: tuple[JointDesc, ...]
    frames: tuple[FrameDesc, ...]
    sole_body: tuple[str, ...]  # per side
    sole_frame: tuple[str, ...]  # per side
    sole_bottom_center: tuple[tuple[float, float, float], ...]  # per side
    sole_size: tuple[float, float, float]  # full extents
    standing_q: tuple[float, ...]  # (n,)
    contact: Mapping[str, Any]
    simulation: Mapping[str, Any]
    target_height: float
    target_mass: float

    def body(self, name: str) -> BodyDesc:
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(name)


def _vec3(value: Any, what: str) -> tuple[float, float, float]:
    try:
        arr = [float(v) for v in value]
    except (TypeError, ValueError):
        raise RobotError(f"{what}: expected 3 numbers, got {value!r}") from None
    if len(arr) != 3 or not all(np.isfinite(arr)):
        raise RobotError(f"{what}: expected 3 finite numbers, got {value!r}")
    return (arr[0], arr[1], arr[2])


def _num(value: Any, what: str, positive: bool = False, nonneg: bool = False) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise RobotError(f"{what}: expected a number, got {value!r}") from None
    if not np.isfinite(x):
        raise RobotError(f"{what}: not finite ({value!r})")
    if positive and x <= 0:
        raise RobotError(f"{what}: must be > 0, got {x}")
    if nonneg and x < 0:
        raise RobotError(f"{what}: must be >= 0, got {x}")
    return x


def _req(d: Any, key: str, where: str) -> Any:
    if not isinstance(d, Mapping):
        raise RobotError(f"{where}: expected a mapping, got {type(d).__name__}")
    if key not in d:
        raise RobotError(f"{where}: missing key '{key}'")
    return d[key]


def _mirror_point(p: Sequence[float], sign: float) -> tuple[float, float, float]:
    return (float(p[0]), sign * float(p[1]) + 0.0, float(p[2]))  # + 0.0: no -0.0


def _mirror_geom(geom: Mapping[str, Any], sign: float, where: str) -> dict:
    if not isinstance(geom, Mapping) or len(geom) != 1:
        raise RobotError(f"{where}: a collision entry needs exactly one of capsule/sphere/box")
    ((kind, spec),) = geom.items()
    if kind == "capsule":
        ft = list(_req(spec, "fromto", where))
        if len(ft) != 6:
            raise RobotError(f"{where}: capsule fromto needs 6 numbers")
        a = _mirror_point(_vec3(ft[:3], where), sign)
        b = _mirror_point(_vec3(ft[3:], where), sign)
        return {"capsule": {"fromto": a + b, "radius": _num(_req(spec, "radius", where), where, positive=True)}}
    if kind == "sphere":
        return {
            "sphere": {
                "pos": _mirror_point(_vec3(_req(spec, "pos", where), where), sign),
                "radius": _num(_req(spec, "radius", where), where, positive=True),
            }
        }
    if kind == "box":
        half = _vec3(_req(spec, "half", where), where)
        if min(half) <= 0:
            raise RobotError(f"{where}: box half extents must be > 0")
        return {"box": {"pos": _mirror_point(_vec3(_req(spec, "pos", where), where), sign), "half": half}}
    raise RobotError(f"{where}: unknown collision type '{kind}'")


def _joint_types(params: Mapping[str, Any]) -> Mapping[str, Any]:
    """``joint_types``, validated."""
    jtypes = _req(params, "joint_types", "params")
    if not isinstance(jtypes, Mapping) or not jtypes:
        raise RobotError("params.joint_types: expected a non-empty mapping")
    for tname, t in jtypes.items():
        where = f"joint_types.{tname}"
        axis = _req(t, "axis", where)
        if axis not in AXES:
            raise RobotError(f"{where}.axis: expected x, y or z, got {axis!r}")
        rng = _req(t, "range", where)
        if not isinstance(rng, Sequence) or len(rng) != 2 or float(rng[0]) >= float(rng[1]):
            raise RobotError(f"{where}.range: expected [lo, hi] with lo < hi")
        for key in ("velocity", "torque", "kp", "kd"):
            _num(_req(t, key, where), f"{where}.{key}", positive=True)
        for key in ("armature", "damping"):
            _num(_req(t, key, where), f"{where}.{key}", nonneg=True)
    return jtypes


def _bodies(
    params: Mapping[str, Any], base: str, sides: list, side_sign: dict, jtypes: Mapping
) -> tuple[list[BodyDesc], list[JointDesc]]:
    """Bodies (depth-first, children in listed order) and their actuated joints, templates
    expanded and the right side mirrored; checked against ``joint_order``."""
    raw_bodies = _req(params, "bodies", "params")
    if not isinstance(raw_bodies, Sequence) or not raw_bodies:
        raise RobotError("params.bodies: expected a non-empty list")

    bodies: list[BodyDesc] = []
    joints_by_name: dict[str, JointDesc] = {}
    for i, rb in enumerate(raw_bodies):
        where = f"bodies[{i}]"
        bname_t = str(_req(rb, "name", where))
        templated = "{side}" in bname_t
        for side in sides if templated else [None]:
            sign = side_sign[side] if side else 1.0
            fmt = (lambda s, side=side: str(s).replace("{side}", side)) if side else str
            bname = fmt(bname_t)
            w = f"bodies.{bname}"
            mass = _num(_req(rb, "mass", w), f"{w}.mass", positive=True)
            com = _mirror_point(_vec3(_req(rb, "com", w), f"{w}.com"), sign)
            gyr = _vec3(_req(rb, "gyration", w), f"{w}.gyration")
            if min(gyr) <= 0:
                raise RobotError(f"{w}.gyration: radii must be > 0")
            inertia = tuple(mass * k * k for k in gyr)
            coll = tuple(_mirror_geom(g, sign, f"{w}.collision") for g in (rb.get("collision") or []))
            if "parent" not in rb:
                if bname != base or bodies:
                    raise RobotError(f"{w}: only the first body (the base '{base}') may lack a parent")
                bodies.append(BodyDesc(bname, None, None, None, (0.0, 0.0, 0.0), mass, com, inertia, coll))
                continue
            parent = fmt(rb["parent"])
            if parent not in {b.name for b in bodies}:
                raise RobotError(f"{w}: parent '{parent}' not defined before it")
            rj = _req(rb, "joint", w)
            jname = fmt(_req(rj, "name", f"{w}.joint"))
            jtype = str(_req(rj, "type", f"{w}.joint"))
            origin = _mirror_point(_vec3(_req(rj, "origin", f"{w}.joint"), f"{w}.joint.origin"), sign)
            if jtype != "fixed":
                if jtype not in jtypes:
                    raise RobotError(f"{w}.joint.type: unknown joint type '{jtype}'")
                t = jtypes[jtype]
                lo, hi = float(t["range"][0]), float(t["range"][1])
                if sign < 0 and flips(t["axis"]):
                    lo, hi = -hi, -lo
                if jname in joints_by_name:
                    raise RobotError(f"{w}.joint: duplicate joint name '{jname}'")
                joints_by_name[jname] = JointDesc(
                    jname,
                    jtype,
                    t["axis"],
                    lo,
                    hi,
                    float(t["velocity"]),
                    float(t["torque"]),
                    float(t["armature"]),
                    float(t["damping"]),
                    float(t["kp"]),
                    float(t["kd"]),
                )
            bodies.append(BodyDesc(bname, parent, jname, jtype, origin, mass, com, inertia, coll))

    names = [b.name for b in bodies]
    if len(set(names)) != len(names):
        raise RobotError("params.bodies: duplicate body names")

    # depth-first order (children in listed order)
    children: dict[str, list[BodyDesc]] = {n: [] for n in names}
    for b in bodies[1:]:
        children[b.parent].append(b)
    dfs: list[BodyDesc] = []
    stack = [bodies[0]]
    while stack:
        b = stack.pop()
        dfs.append(b)
        stack.extend(reversed(children[b.name]))
    dfs_joints = [joints_by_name[b.joint] for b in dfs if b.joint_type not in (None, "fixed")]

    order = [str(j) for j in _req(params, "joint_order", "params")]
    if order != [j.name for j in dfs_joints]:
        raise RobotError(
            "params.joint_order does not match the depth-first joint order of the "
            f"body tree: {[j.name for j in dfs_joints]}"
        )
    return dfs, dfs_joints


def _soles(params: Mapping[str, Any], sides: list, side_sign: dict, names: list) -> tuple[tuple, list, list, list]:
    """(size, body, frame, bottom centre per side) of the sole."""
    rs = _req(params, "sole", "params")
    size = _vec3(_req(rs, "size", "sole"), "sole.size")
    if min(size) <= 0:
        raise RobotError("sole.size: must be > 0")
    sole_body, sole_frame, sole_bc = [], [], []
    for side in sides:
        sign = side_sign[side]
        sb = str(_req(rs, "body", "sole")).replace("{side}", side)
        if sb not in names:
            raise RobotError(f"sole.body: unknown body '{sb}'")
        sole_body.append(sb)
        sole_frame.append(str(_req(rs, "frame", "sole")).replace("{side}", side))
        sole_bc.append(_mirror_point(_vec3(_req(rs, "bottom_center", "sole"), "sole.bottom_center"), sign))
    return size, sole_body, sole_frame, sole_bc


def _frames(params: Mapping[str, Any], sides: list, side_sign: dict, names: list, soles: tuple) -> list[FrameDesc]:
    """The named frames (templates expanded, mirrored) and one frame per sole."""
    _, sole_body, sole_frame, sole_bc = soles
    frames: list[FrameDesc] = []
    for i, rf in enumerate(params.get("frames") or []):
        where = f"frames[{i}]"
        ft = str(_req(rf, "name", where))
        for side in sides if "{side}" in ft else [None]:
            sign = side_sign[side] if side else 1.0
            fname = ft.replace("{side}", side) if side else ft
            parent = str(_req(rf, "parent", where))
            parent = parent.replace("{side}", side) if side else parent
            if parent not in names:
                raise RobotError(f"{where}: unknown parent body '{parent}'")
            origin = _mirror_point(_vec3(_req(rf, "origin", where), f"{where}.origin"), sign)
            if fname == parent and any(origin):
                raise RobotError(f"{where}: a body's own frame must have a zero origin")
            frames.append(FrameDesc(fname, parent, origin))
    for sb, sf, bc in zip(sole_body, sole_frame, sole_bc):
        frames.append(FrameDesc(sf, sb, bc))
    fnames = [f.name for f in frames]
    if len(set(fnames)) != len(fnames) or any(f.name in names and not f.is_body_frame for f in frames):
        raise RobotError("params.frames: duplicate frame names or a name clashing with a body")
    return frames


def _standing(params: Mapping[str, Any], sides: list, jtypes: Mapping, dfs_joints: list) -> list[float]:
    """The standing pose per joint (by joint type; mirrored on the right side), within the limits."""
    pose = params.get("standing_pose") or {}
    if not isinstance(pose, Mapping) or any(k not in jtypes for k in pose):
        raise RobotError("params.standing_pose: keys must be joint types")
    standing = []
    for j in dfs_joints:
        val = _num(pose.get(j.type, 0.0), f"standing_pose.{j.type}")
        if j.name.startswith(sides[1] + "_") and flips(j.axis):
            val = -val + 0.0
        if not (j.lower <= val <= j.upper):
            raise RobotError(f"standing_pose: {j.name}={val} outside [{j.lower}, {j.upper}]")
        standing.append(val)
    return standing


def expand_params(params: Mapping[str, Any]) -> ModelDesc:
    """Expand ``{side}`` templates and mirror the right side.

    Args:
        params: the parsed params.yaml mapping.
    Returns:
        A :class:`ModelDesc`.
    Raises:
        RobotError: on any missing / inconsistent entry (one-line message).
    """
    if not isinstance(params, Mapping):
        raise RobotError("params.yaml: top level must be a mapping")
    name = str(_req(params, "name", "params"))
    base = str(_req(params, "base", "params"))
    sides = list(_req(params, "sides", "params"))
    if len(sides) != 2:
        raise RobotError("params.sides: expected [left, right]")
    side_sign = {sides[0]: 1.0, sides[1]: -1.0}
    target = _req(params, "target", "params")
    target_height = _num(_req(target, "height", "params.target"), "target.height", positive=True)
    target_mass = _num(_req(target, "mass", "params.target"), "target.mass", positive=True)
    jtypes = _joint_types(params)
    dfs, dfs_joints = _bodies(params, base, sides, side_sign, jtypes)
    names = [b.name for b in dfs]
    soles = _soles(params, sides, side_sign, names)
    size, sole_body, sole_frame, sole_bc = soles
    frames = _frames(params, sides, side_sign, names, soles)
    standing = _standing(params, sides, jtypes, dfs_joints)

    contact = _req(params, "contact", "params")
    simulation = _req(params, "simulation", "params")
    for key in ("friction", "condim", "solref", "solimp"):
        _req(contact, key, "contact")
    for key in ("timestep", "gravity"):
        _req(simulation, key, "simulation")

    mass = sum(b.mass for b in dfs)
    if abs(mass - target_mass) > 1e-9:
        raise RobotError(f"sum of body masses {mass!r} != target.mass {target_mass!r}")

    return ModelDesc(
        name=name,
        base=base,
        bodies=tuple(dfs),
        joints=tuple(dfs_joints),
        frames=tuple(frames),
        sole_body=tuple(sole_body),
        sole_frame=tuple(sole_frame),
        sole_bottom_center=tuple(sole_bc),
        sole_size=size,
        standing_q=tuple(standing),
        contact=dict(contact),
        simulation=dict(simulation),
        target_height=target_height,
        target_mass=target_mass,
    )


# --------------------------------------------------------------------------
# Forward kinematics (base fixed at the identity pose)
# --------------------------------------------------------------------------


def forward_kinematics(desc: ModelDesc, q: Sequence[float]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Poses of all bodies and frames with the base at the world origin.

    Args:
        desc: expanded model.
        q: (n,) joint angles in canonical order.
    Returns:
        ``{name: (R (3, 3), p (3,))}`` for every body and named frame.
    """
    q = np.asarray(q, dtype=float)
    if q.shape != (len(desc.joints),):
        raise ValueError(f"q must have shape ({len(desc.joints)},), got {q.shape}")
    angle = {j.name: (j.axis, float(qi)) for j, qi in zip(desc.joints, q)}
    poses: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for b in desc.bodies:
        if b.parent is None:
            poses[b.name] = (np.eye(3), np.zeros(3))
            continue
        Rp, pp = poses[b.parent]
        R = Rp
        if b.joint in angle:
            R = Rp @ axis_rotation(*angle[b.joint])
        poses[b.name] = (R, pp + Rp @ np.asarray(b.origin))
    for f in desc.frames:
        R, p = poses[f.parent]
        poses[f.name] = (R, p + R @ np.asarray(f.origin))
    return poses


def standing_base_height(desc: ModelDesc) -> float:
    """Pelvis origin height (m) when standing in ``desc.standing_q`` with the
    base upright and the lowest sole bottom on z = 0."""
    poses = forward_kinematics(desc, desc.standing_q)
    return float(-min(poses[f][1][2] for f in desc.sole_frame))
