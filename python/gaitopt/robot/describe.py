"""robot.yaml: a robot described by an existing URDF plus the few facts a URDF lacks.

A robot folder with a ``robot.yaml`` (instead of our generator's ``params.yaml``) is imported
(:mod:`gaitopt.robot.importer`): limits, masses, inertias and kinematics come from the URDF,
and ``robot.yaml`` says only

* ``urdf``: where the model is -- ``{package: NAME, path: REL}`` (a file of an installed Python
  distribution's data, e.g. example-robot-data's ``cmeel.prefix/share/example-robot-data/REL``)
  or ``{file: PATH}`` (relative to the robot folder);
* ``rename``: ``[regex, replacement]`` pairs applied in order (``re.sub``) to every URDF joint
  name, giving the toolkit's canonical names (``left_hip_pitch``, ``torso_yaw``, ...; the
  optimizer's human-style terms and the naturalness metrics find joints by these names);
* ``lock``: ``{regex: angle}``: joints (canonical names, full match) welded at ``angle`` rad;
* ``sides``: the two name prefixes of the mirror rule (default ``[left, right]``, left = +y);
* ``sole``: the foot link (``{side}`` template), the sole's bottom centre in it and its size;
* ``frames``: further frames ``name: {parent: LINK, xyz: [x, y, z]}`` (``head_top`` required,
  ``{side}_hand`` and ``head`` optional), ``{side}`` templates mirrored (y -> -y);
* ``standing``, ``gains`` (``[kp, kd]``), ``armature``, ``damping``: per joint, keyed by the
  canonical name without its side prefix, or a shell pattern of it (``hip_*``; first match);
  the right side's standing angle is the mirror of the left one;
* ``symmetrize: true`` (or ``{tolerance: METRES, inertia: FRACTION}``, default 1 mm /
  1e-3 rad and 5 % of a link's largest inertia entry): make the model the exact mirror
  image of itself, refusing larger changes (:mod:`gaitopt.robot.symmetry`;
  the optimizer's mirrored domains and its two-domain start need it);
* optional ``contact``, ``timestep``, ``options`` (GaitOptions defaults for this robot) and
  ``gait_scale`` (the Froude length scale; default leg length / 0.87 m).

:func:`read_description` validates all of it (one-line :class:`RobotError`).
"""

from __future__ import annotations

import fnmatch
import os
import re
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any, Mapping, Sequence

import yaml

from gaitopt.robot.errors import RobotError

__all__ = [
    "DESCRIPTION_FILE",
    "CONTACT_DEFAULTS",
    "RobotDescription",
    "read_description",
    "resolve_source",
    "package_share_dir",
]

DESCRIPTION_FILE = "robot.yaml"
#: Contact parameters when robot.yaml gives none (humanoid23's, docs/robot.md).
CONTACT_DEFAULTS = {
    "friction": [1.0, 0.005, 0.0001],
    "condim": 3,
    "solref": [0.005, 1.0],
    "solimp": [0.9, 0.95, 0.001, 0.5, 2.0],
}
#: Model packages that gaitopt offers as an optional extra (pyproject.toml).
OPTIONAL_EXTRAS = ("example-robot-data",)
_KEYS = {
    "name",
    "urdf",
    "base",
    "sides",
    "rename",
    "lock",
    "sole",
    "frames",
    "standing",
    "gains",
    "armature",
    "damping",
    "contact",
    "timestep",
    "options",
    "gait_scale",
    "symmetrize",
}


@dataclass(frozen=True)
class RobotDescription:
    """robot.yaml, validated (names still templated; per-joint tables by pattern)."""

    name: str
    robot_dir: Path
    path: Path  # robot.yaml
    source: Path  # the URDF it points at (resolved)
    package_dirs: dict[str, Path]  # package name -> share dir, for package:// mesh URIs
    base: str | None
    sides: tuple[str, str]
    rename: tuple[tuple[str, str], ...]
    lock: tuple[tuple[str, float], ...]
    sole_link: str  # "{side}" template
    sole_center: tuple[float, float, float]  # left side, in the foot link frame
    sole_size: tuple[float, float, float]
    frames: tuple[tuple[str, str, tuple[float, float, float]], ...]  # (name, parent, xyz), templated
    standing: tuple[tuple[str, float], ...]
    gains: tuple[tuple[str, tuple[float, float]], ...]
    armature: tuple[tuple[str, float], ...]
    damping: tuple[tuple[str, float], ...]
    contact: dict = field(default_factory=lambda: dict(CONTACT_DEFAULTS))
    timestep: float = 0.001
    options: dict = field(default_factory=dict)
    gait_scale: float | None = None
    symmetrize: bool = False
    symmetrize_tolerance: float | None = None  # m / rad; None: symmetry.MIRROR_TOL
    symmetrize_inertia: float = 0.05  # largest inertia change, fraction of the link's largest entry

    def canonical(self, urdf_name: str) -> str:
        """The toolkit's name of a URDF joint (the ``rename`` rules applied in order)."""
        out = urdf_name
        for pattern, repl in self.rename:
            out = re.sub(pattern, repl, out)
        return out

    def locked(self, name: str) -> float | None:
        """Lock angle of canonical joint ``name``, or None if it stays actuated."""
        for pattern, angle in self.lock:
            if re.fullmatch(pattern, name):
                return angle
        return None

    def kind(self, name: str) -> str:
        """A canonical joint name without its side prefix (``left_hip_pitch`` -> ``hip_pitch``)."""
        for s in self.sides:
            if name.startswith(s + "_"):
                return name[len(s) + 1 :]
        return name

    def lookup(self, table: Sequence[tuple[str, Any]], name: str, what: str, default: Any = None) -> Any:
        """The first entry of a per-joint table whose pattern matches the joint's kind."""
        kind = self.kind(name)
        for pattern, value in table:
            if fnmatch.fnmatchcase(kind, pattern):
                return value
        if default is None:
            raise RobotError(f"{self.path}: {what} has no entry for joint '{name}' (key '{kind}')")
        return default


def package_share_dir(package: str, robot: str | None = None) -> Path:
    """Data directory of an installed distribution: ``<prefix>/share/<package>`` of a cmeel
    wheel (example-robot-data), else the distribution's own folder ``<package>``.

    Raises:
        RobotError: not installed: "robot g1 needs example-robot-data: pip install ..."
    """
    try:
        dist = metadata.distribution(package)
    except metadata.PackageNotFoundError:
        who = f"robot {robot}" if robot else "this robot"
        extra = f" (or pip install 'gaitopt[{package}]')" if package in OPTIONAL_EXTRAS else ""
        raise RobotError(f"{who} needs {package}: pip install {package}{extra}") from None
    for rel in (f"cmeel.prefix/share/{package}", package.replace("-", "_"), package):
        p = Path(str(dist.locate_file(rel)))
        if p.is_dir():
            return p.resolve()
    raise RobotError(f"package '{package}' has no data directory share/{package}")


def resolve_source(spec: Any, robot_dir: Path, where: str, robot: str | None = None) -> tuple[Path, dict[str, Path]]:
    """(URDF path, package dirs) of robot.yaml's ``urdf`` entry (``robot``: its name, for
    the message when the package is missing)."""
    if isinstance(spec, str):
        spec = {"file": spec}
    if not isinstance(spec, Mapping) or not ({"file"} <= set(spec) or {"package", "path"} <= set(spec)):
        raise RobotError(f"{where}: expected {{package: NAME, path: REL}} or {{file: PATH}}")
    dirs: dict[str, Path] = {}
    if "package" in spec:
        pkg = str(spec["package"])
        dirs[pkg] = package_share_dir(pkg, robot)
        path = dirs[pkg] / str(spec["path"])
    else:
        path = Path(os.path.expanduser(str(spec["file"])))
        if not path.is_absolute():
            path = robot_dir / path
    for pkg in spec.get("packages", []) or []:  # further packages its meshes refer to
        dirs[str(pkg)] = package_share_dir(str(pkg), robot)
    if not path.is_file():
        raise RobotError(f"{where}: model file not found: {path}")
    return path.resolve(), dirs


def _num(x: Any, what: str) -> float:
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise RobotError(f"{what}: expected a number, got {x!r}") from None
    if v != v or v in (float("inf"), float("-inf")):
        raise RobotError(f"{what}: not finite")
    return v


def _vec(x: Any, n: int, what: str) -> tuple[float, ...]:
    if not isinstance(x, Sequence) or isinstance(x, str) or len(x) != n:
        raise RobotError(f"{what}: expected {n} numbers, got {x!r}")
    return tuple(_num(v, what) for v in x)


def _table(raw: Any, what: str, conv) -> tuple:
    if raw is None:
        return ()
    if not isinstance(raw, Mapping):
        raise RobotError(f"{what}: expected a mapping of joint name (or pattern) -> value")
    return tuple((str(k), conv(v, f"{what}.{k}")) for k, v in raw.items())


def read_description(robot_dir: str | os.PathLike) -> RobotDescription:
    """Parse and validate ``<robot_dir>/robot.yaml`` (and find its URDF).

    Raises:
        RobotError: missing / malformed file, unknown keys, bad values (one line).
    """
    d = Path(robot_dir)
    f = d / DESCRIPTION_FILE
    try:
        raw = yaml.safe_load(f.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        raise RobotError(f"malformed {f}{where}: {getattr(exc, 'problem', None) or type(exc).__name__}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise RobotError(f"cannot read {f}: {exc}") from None
    if not isinstance(raw, dict):
        raise RobotError(f"malformed {f}: top level must be a mapping")
    unknown = sorted(set(raw) - _KEYS)
    if unknown:
        raise RobotError(f"{f}: unknown key(s) {', '.join(unknown)} (known: {', '.join(sorted(_KEYS))})")
    for key in ("name", "urdf", "sole", "frames", "standing", "gains"):
        if key not in raw:
            raise RobotError(f"{f}: missing key '{key}'")
    name = str(raw["name"])
    if not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
        raise RobotError(f"{f}: name must be a plain file name, got {name!r}")
    source, dirs = resolve_source(raw["urdf"], d.resolve(), f"{f}: urdf", robot=name)
    sides = tuple(str(s) for s in raw.get("sides", ["left", "right"]))
    if len(sides) != 2 or sides[0] == sides[1]:
        raise RobotError(f"{f}: sides must be two different prefixes, e.g. [left, right]")
    rename = []
    for i, rule in enumerate(raw.get("rename") or []):
        if not isinstance(rule, Sequence) or isinstance(rule, str) or len(rule) != 2:
            raise RobotError(f"{f}: rename[{i}] must be [regex, replacement]")
        try:
            re.compile(str(rule[0]))
        except re.error as e:
            raise RobotError(f"{f}: rename[{i}]: bad regex {rule[0]!r}: {e}") from None
        rename.append((str(rule[0]), str(rule[1])))
    lock = _table(raw.get("lock"), f"{f}: lock", _num)
    for pattern, _ in lock:
        try:
            re.compile(pattern)
        except re.error as e:
            raise RobotError(f"{f}: lock: bad regex {pattern!r}: {e}") from None
    sole = raw["sole"]
    if not isinstance(sole, Mapping) or not {"link", "center", "size"} <= set(sole):
        raise RobotError(f"{f}: sole needs link, center and size")
    size = _vec(sole["size"], 3, f"{f}: sole.size")
    if min(size) <= 0:
        raise RobotError(f"{f}: sole.size must be > 0")
    frames = []
    if not isinstance(raw["frames"], Mapping):
        raise RobotError(f"{f}: frames must map a frame name to {{parent: LINK, xyz: [x, y, z]}}")
    for fname, fr in raw["frames"].items():
        if not isinstance(fr, Mapping) or "parent" not in fr:
            raise RobotError(f"{f}: frames.{fname} needs a parent link")
        frames.append((str(fname), str(fr["parent"]), _vec(fr.get("xyz", [0, 0, 0]), 3, f"{f}: frames.{fname}.xyz")))
    if "head_top" not in [n for n, _, _ in frames]:
        raise RobotError(f"{f}: frames must define head_top (the top of the robot: its height)")
    gains = _table(raw["gains"], f"{f}: gains", lambda v, w: _vec(v, 2, w))
    if any(min(g) < 0 for _, g in gains):
        raise RobotError(f"{f}: gains must be >= 0")
    contact = dict(CONTACT_DEFAULTS)
    contact.update(raw.get("contact") or {})
    options = raw.get("options") or {}
    if not isinstance(options, Mapping):
        raise RobotError(f"{f}: options must be a mapping of gait option -> value")
    scale = raw.get("gait_scale")
    sym, sym_tol, sym_inertia = raw.get("symmetrize", False), None, 0.05
    usage = f"{f}: symmetrize: expected true, false or {{tolerance: METRES, inertia: FRACTION}}"
    if isinstance(sym, Mapping):
        if set(sym) - {"tolerance", "inertia"}:
            raise RobotError(usage)
        sym_tol = _num(sym.get("tolerance", 1e-3), f"{f}: symmetrize.tolerance")
        sym_inertia = _num(sym.get("inertia", 0.05), f"{f}: symmetrize.inertia")
        if not (0 < sym_tol <= 0.05 and 0 < sym_inertia <= 1.0):
            raise RobotError(f"{f}: symmetrize: tolerance must be in (0, 0.05] m, inertia in (0, 1]")
        sym = True
    elif not isinstance(sym, bool):
        raise RobotError(usage)
    return RobotDescription(
        name=name,
        robot_dir=d.resolve(),
        path=f.resolve(),
        source=source,
        package_dirs=dirs,
        base=str(raw["base"]) if raw.get("base") else None,
        sides=(sides[0], sides[1]),
        rename=tuple(rename),
        lock=lock,
        sole_link=str(sole["link"]),
        sole_center=_vec(sole["center"], 3, f"{f}: sole.center"),
        sole_size=size,
        frames=tuple(frames),
        standing=_table(raw["standing"], f"{f}: standing", _num),
        gains=gains,
        armature=_table(raw.get("armature"), f"{f}: armature", _num),
        damping=_table(raw.get("damping"), f"{f}: damping", _num),
        contact=contact,
        timestep=_num(raw.get("timestep", 0.001), f"{f}: timestep"),
        options=dict(options),
        gait_scale=None if scale is None else _num(scale, f"{f}: gait_scale"),
        symmetrize=sym,
        symmetrize_tolerance=sym_tol,
        symmetrize_inertia=sym_inertia,
    )
