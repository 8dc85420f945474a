"""Import a robot from its own URDF: ``robots/<name>/robot.yaml`` -> the fields of a RobotSpec.

:func:`gaitopt.robot.load_robot` comes here for a folder with a ``robot.yaml``
(:mod:`gaitopt.robot.describe`).  The reduced URDF (:mod:`gaitopt.robot.urdfgen`) and the
MJCF made from it (:mod:`gaitopt.robot.mjcfgen`) are generated files: they name the
installed mesh files by absolute path, so they live in a cache, not in the repository:
``$GAITOPT_ROBOT_CACHE/<name>-<key>/`` (default ``$XDG_CACHE_HOME/gaitopt/robots``, else
``~/.cache/gaitopt/robots``), ``key`` a hash of robot.yaml, the source URDF, the package
folders and the generator version.  A stamp file holds each generated file's sha256; a load
regenerates files that are missing or differ from it, and

    python -m gaitopt.robot.regenerate robots/g1 [--check]

(re)writes them, or with ``--check`` exits 1 naming the files that differ from a fresh
generation.  The mirror map comes from the names (``sides`` prefixes) with signs from the
geometry (a joint whose mirrored axis is its partner's axis flips sign); a robot that is not
mirror-symmetric is refused.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from gaitopt.atomic import atomic_path
from gaitopt.robot.describe import DESCRIPTION_FILE, RobotDescription, read_description
from gaitopt.robot.errors import RobotError
from gaitopt.robot.mirror import partner
from gaitopt.robot.mjcfgen import build_mjcf
from gaitopt.robot.symmetry import MIRROR_TOL
from gaitopt.robot.urdfgen import Kinematics, reduce_urdf

__all__ = [
    "GENERATOR_VERSION",
    "ENV_CACHE",
    "REFERENCE_LEG_LENGTH",
    "cache_root",
    "generate",
    "check",
    "import_robot",
    "write_generated",
]

GENERATOR_VERSION = "3"
ENV_CACHE = "GAITOPT_ROBOT_CACHE"
#: Leg length (hip joint over the sole, m) the gait option defaults and the naturalness
#: targets are made for: humanoid23's 0.87 m (a 1.62 m human-sized robot).  An imported
#: robot's Froude length scale is its leg length over this (docs/naturalness.md).
REFERENCE_LEG_LENGTH = 0.87
_MIRROR = np.diag([1.0, -1.0, 1.0])
_STAMP = "stamp.json"


def cache_root() -> Path:
    env = os.environ.get(ENV_CACHE)
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "gaitopt" / "robots"


def _inputs_hash(desc: RobotDescription, with_paths: bool) -> str:
    h = hashlib.sha256(f"gaitopt.robot.importer {GENERATOR_VERSION}\n".encode())
    h.update(desc.path.read_bytes())
    h.update(desc.source.read_bytes())
    if with_paths:  # the generated files name these folders
        h.update(json.dumps({k: str(v) for k, v in sorted(desc.package_dirs.items())}).encode())
        h.update(str(desc.source).encode())
    return h.hexdigest()


def _mirror_map(desc: RobotDescription, kin: Kinematics) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """(perm, sign, axis letters) from the names and the zero-configuration geometry."""
    poses = kin.poses()
    names = [j.name for j in kin.joints]
    index = {n: i for i, n in enumerate(names)}
    world = {j.name: (poses[j.child][:3, :3] @ j.axis, poses[j.child][:3, 3]) for j in kin.joints}
    perm, sign, axes = [], [], []
    for n in names:
        other = partner(n, desc.sides)
        if other not in index:
            raise RobotError(f"{desc.path}: joint '{n}' has no mirror partner '{other}' (check rename / lock)")
        a, p = world[n]
        b, pb = world[other]
        s = -float((_MIRROR @ a) @ b)
        if abs(abs(s) - 1.0) > MIRROR_TOL or np.abs(_MIRROR @ p - pb).max() > MIRROR_TOL:
            raise RobotError(
                f"{desc.path}: joints '{n}' and '{other}' are not mirror images about the "
                "x-z plane of the base (the toolkit needs a left-right symmetric robot)"
            )
        perm.append(index[other])
        sign.append(1.0 if s > 0 else -1.0)
        axes.append("xyz"[int(np.argmax(np.abs(a)))])
    return np.array(perm, dtype=np.int64), np.array(sign), tuple(axes)


def _per_joint(desc: RobotDescription, kin: Kinematics, perm, sign) -> dict[str, np.ndarray]:
    J = kin.joints
    out = {"kp": [], "kd": [], "armature": [], "damping": []}
    for j in J:
        kp, kd = desc.lookup(desc.gains, j.name, "gains")
        out["kp"].append(kp)
        out["kd"].append(kd)
        out["armature"].append(desc.lookup(desc.armature, j.name, "armature", 0.0))
        out["damping"].append(desc.lookup(desc.damping, j.name, "damping", 0.0))
    q = np.array([desc.lookup(desc.standing, j.name, "standing", 0.0) for j in J], dtype=float)
    right = [i for i, j in enumerate(J) if j.name.startswith(desc.sides[1] + "_")]
    for i in right:  # the right side is the mirror of the left
        q[i] = sign[i] * q[perm[i]] + 0.0  # no -0.0
    for i, j in enumerate(J):
        if perm[i] == i and sign[i] < 0 and q[i] != 0.0:
            raise RobotError(
                f"{desc.path}: standing {desc.kind(j.name)} must be 0 (a joint on the "
                "symmetry plane that flips under the mirror)"
            )
        if not (j.lower <= q[i] <= j.upper):
            raise RobotError(f"{desc.path}: standing {j.name} = {q[i]} outside [{j.lower}, {j.upper}]")
        if j.effort <= 0 or j.velocity <= 0:
            raise RobotError(f"{desc.path}: joint '{j.source_name}' lacks effort / velocity limits")
    res = {k: np.array(v, dtype=float) for k, v in out.items()}
    res["standing_q"] = q
    return res


def _geometry(desc: RobotDescription, kin: Kinematics, q: np.ndarray) -> dict[str, float]:
    soles = [f"{s}_sole" for s in desc.sides]
    zero, stand = kin.poses(), kin.poses(q)
    sole_zero = min(zero[f][2, 3] for f in soles)
    hip = next((j.child for j in kin.joints if j.name == f"{desc.sides[0]}_hip_pitch"), None)
    if hip is None:  # the first joint on the way from the base to the left foot
        link = f"{desc.sides[0]}_sole"
        while kin.parent.get(link) is not None:
            if kin.joint_of.get(link):
                hip = link
            link = kin.parent[link]
    return {
        "zero_height": float(-sole_zero),
        "standing_height": float(-min(stand[f][2, 3] for f in soles)),
        "leg_length": float(zero[hip][2, 3] - sole_zero) if hip else float(-sole_zero),
        "height": float(zero["head_top"][2, 3] - sole_zero),
    }


def _model(desc: RobotDescription):
    """Everything but the MJCF: (urdf text, kinematics, mirror, per-joint tables, geometry)."""
    header = (
        f"Generated by gaitopt.robot.importer {GENERATOR_VERSION} from {DESCRIPTION_FILE} "
        f"(sha256 {hashlib.sha256(desc.path.read_bytes()).hexdigest()}) and {desc.source.name} "
        f"(sha256 {hashlib.sha256(desc.source.read_bytes()).hexdigest()}). Do not edit: "
        "python -m gaitopt.robot.regenerate rewrites it."
    )
    urdf, kin = reduce_urdf(desc, header)
    perm, sign, axes = _mirror_map(desc, kin)
    tables = _per_joint(desc, kin, perm, sign)
    geo = _geometry(desc, kin, tables["standing_q"])
    return header, urdf, kin, (perm, sign, axes), tables, geo


def _frames(desc: RobotDescription) -> list[str]:
    out = [f"{s}_sole" for s in desc.sides]
    for name, _, _ in desc.frames:
        out += [name.replace("{side}", s) for s in desc.sides] if "{side}" in name else [name]
    return out


def generate(robot_dir: str | os.PathLike, urdf_path: Path | None = None) -> dict[str, str]:
    """``{file name: text}`` of the generated URDF and MJCF of a robot.yaml folder.

    The MJCF is compiled from the URDF written at ``urdf_path`` (default: a temporary file).
    """
    desc = read_description(robot_dir)
    header, urdf, kin, (perm, sign, axes), t, geo = _model(desc)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{desc.name}.urdf"
        path.write_text(urdf, encoding="utf-8")
        J = kin.joints
        xml = build_mjcf(
            str(path),
            header=header,
            base=kin.base,
            base_height=geo["zero_height"],
            joints=[j.name for j in J],
            armature=t["armature"],
            damping=t["damping"],
            kp=t["kp"],
            kd=t["kd"],
            effort=[j.effort for j in J],
            frames={f: f for f in _frames(desc)},
            sole_links=[desc.sole_link.replace("{side}", s) for s in desc.sides],
            contact=desc.contact,
            timestep=desc.timestep,
            standing_q=t["standing_q"],
            standing_height=geo["standing_height"],
        )
    return {f"{desc.name}.urdf": urdf, f"{desc.name}.xml": xml}


def _cache_dir(desc: RobotDescription) -> Path:
    return cache_root() / f"{desc.name}-{_inputs_hash(desc, with_paths=True)[:16]}"


def _sha(text: str | bytes) -> str:
    return hashlib.sha256(text.encode() if isinstance(text, str) else text).hexdigest()


def write_generated(robot_dir: str | os.PathLike) -> list[Path]:
    """(Re)write the generated URDF and MJCF of a robot.yaml folder into the cache; their paths."""
    desc = read_description(robot_dir)
    files = generate(robot_dir)
    out = _cache_dir(desc)
    try:
        _write(out, files)
    except OSError as e:
        raise RobotError(f"cannot write the generated model of {desc.name} to {out}: {e}") from None
    return [out / n for n in files]


def _write(out: Path, files: dict[str, str]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        with atomic_path(out / name) as tmp:
            Path(tmp).write_text(text, encoding="utf-8")
    with atomic_path(out / _STAMP) as tmp:
        Path(tmp).write_text(json.dumps({n: _sha(t) for n, t in files.items()}, indent=1, sort_keys=True))


def _current(out: Path, names: Sequence[str]) -> bool:
    try:
        stamp = json.loads((out / _STAMP).read_text())
        return all(stamp.get(n) == _sha((out / n).read_bytes()) for n in names)
    except (OSError, ValueError):
        return False


def check(robot_dir: str | os.PathLike) -> list[str]:
    """Generated files (in the cache) that differ from a fresh generation, or are missing."""
    desc = read_description(robot_dir)
    out = _cache_dir(desc)
    return [
        str(out / n)
        for n, text in generate(robot_dir).items()
        if not (out / n).is_file() or (out / n).read_text(encoding="utf-8") != text
    ]


def import_robot(robot_dir: str | os.PathLike) -> dict[str, Any]:
    """The RobotSpec fields of a robot.yaml folder (generating the cached files if needed)."""
    desc = read_description(robot_dir)
    header, urdf, kin, (perm, sign, axes), t, geo = _model(desc)
    out = _cache_dir(desc)
    names = [f"{desc.name}.urdf", f"{desc.name}.xml"]
    if not _current(out, names):
        try:
            _write(out, generate(robot_dir))
        except OSError as e:
            raise RobotError(f"cannot write the generated model of {desc.name} to {out}: {e}") from None
    J = kin.joints
    frames = _frames(desc)
    hands = tuple(f"{s}_hand" for s in desc.sides)
    hands = hands if all(h in frames for h in hands) else ()
    masses = []
    for link in ET.fromstring(urdf).findall("link"):
        m = link.find("inertial/mass")
        masses.append(float(m.get("value")) if m is not None else 0.0)
    scale = desc.gait_scale if desc.gait_scale is not None else round(geo["leg_length"] / REFERENCE_LEG_LENGTH, 3)
    return dict(
        name=desc.name,
        robot_dir=desc.robot_dir,
        joint_names=tuple(j.name for j in J),
        joint_axes=axes,
        torque_limit=np.array([j.effort for j in J]),
        q_min=np.array([j.lower for j in J]),
        q_max=np.array([j.upper for j in J]),
        v_max=np.array([j.velocity for j in J]),
        armature=t["armature"],
        damping=t["damping"],
        kp=t["kp"],
        kd=t["kd"],
        standing_q=t["standing_q"],
        standing_base_height=geo["standing_height"],
        mirror_perm=perm,
        mirror_sign=sign,
        urdf_path=out / names[0],
        mjcf_path=out / names[1],
        params_path=desc.path,
        total_mass=float(sum(masses)),
        sole_half_extents=np.array(desc.sole_size) / 2,
        friction=float(desc.contact["friction"][0]),
        timestep=desc.timestep,
        base_link=kin.base,
        sole_frames=tuple(frames[:2]),
        hand_frames=hands,
        head_frame="head" if "head" in frames else None,
        head_top_frame="head_top",
        frame_names=tuple(frames),
        link_names=kin.links,
        model_hash=_inputs_hash(desc, with_paths=False),
        leg_length=geo["leg_length"],
        height=geo["height"],
        gait_scale=float(scale),
        gait_options=dict(desc.options),
    )
