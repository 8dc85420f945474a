"""The gait problem of a robot: its options (from the C++ option descriptors and the robot's
sole geometry) and the :class:`gaitopt._core.GaitProblem` with the robot's mirror map.

Light on purpose (the core, numpy, the robot spec): the build step that compiles the
bundled robot's derivative kernels (:mod:`gaitopt.kernels`) runs it before the package's
other dependencies are installed.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from gaitopt import _core
from gaitopt.robot.spec import RobotSpec


def _flag_bool(text: str) -> bool:
    """A command-line boolean: true/false, yes/no, on/off or 1/0."""
    t = str(text).strip().lower()
    if t in ("1", "true", "yes", "on"):
        return True
    if t in ("0", "false", "no", "off"):
        return False
    raise ValueError(f"not a boolean: {text!r}")


_flag_bool.__name__ = "bool"  # argparse names the type in its error message

#: Python type of each descriptor type (command-line conversion).
_FLAG_TYPES = {"int": int, "float": float, "str": str, "bool": _flag_bool}

#: Every GaitOptions field, as the C++ core lists it (name, type, default, group, help,
#: choices, stored, flag): the one list the flags and the stored dict are made from.
OPTION_DESCRIPTORS = tuple(_core.option_descriptors())

#: Option name -> (type, help) exposed on the command line (the descriptors with ``flag``;
#: the sole geometry comes from the robot instead).
OPTION_FLAGS = {d.name: (_FLAG_TYPES[d.type], d.help) for d in OPTION_DESCRIPTORS if d.flag}

#: Options stored with every gait (the formulation, the sole geometry, tol and max_iter).
STORED_OPTIONS = tuple(d.name for d in OPTION_DESCRIPTORS if d.stored)


#: Froude similarity of the dimensional formulation options (docs/naturalness.md): an option
#: of this table scales with ``RobotSpec.gait_scale ** exponent`` (lengths 1, times and speeds
#: 1/2, the walk ratio = step length / cadence 3/2, forces ~ m g 3, the output gain -1/2).
FROUDE_EXPONENTS = {
    "clearance": 1.0,
    "foot_separation": 1.0,
    "yaw_friction": 1.0,
    "step_width": 1.0,
    "step_width_max": 1.0,
    "min_step_time": 0.5,
    "max_step_time": 0.5,
    "walk_ratio_min": 1.5,
    "walk_ratio_max": 1.5,
    "walk_ratio_speed": 0.5,
    "walk_ratio_lateral": 0.5,
    "min_normal_force": 3.0,
    "output_gain": -0.5,
}


def robot_defaults(core, spec: RobotSpec) -> dict[str, Any]:
    """The option defaults of a robot: the core's, Froude-scaled by ``spec.gait_scale`` (none
    for scale 1: our generator's human-sized robots), then robot.yaml's ``options``."""
    out: dict[str, Any] = {}
    scale = float(getattr(spec, "gait_scale", 1.0))
    if scale != 1.0:
        o = core.GaitOptions()
        out = {k: float(f"{getattr(o, k) * scale**e:.4g}") for k, e in FROUDE_EXPONENTS.items()}
    out.update(getattr(spec, "gait_options", None) or {})
    return out


def make_options(core, spec: RobotSpec, values: Mapping[str, Any]):
    """GaitOptions for `spec` (:func:`robot_defaults`) with the given overrides; validated
    (ModelError if bad)."""
    o = core.GaitOptions()
    o.left_sole, o.right_sole = spec.sole_frames
    o.sole_half_length = float(spec.sole_half_extents[0])
    o.sole_half_width = float(spec.sole_half_extents[1])
    for k, v in robot_defaults(core, spec).items():
        setattr(o, k, v)
    for k, v in values.items():
        if v is not None:
            setattr(o, k, v)
    o.validate()
    return o


def make_problem(core, model, spec: RobotSpec, opts):
    """The GaitProblem of a robot model, with the robot's own mirror map (RobotSpec
    mirror_perm / mirror_sign: the one definition, handed to the core)."""
    mirror = core.MirrorMap([int(i) for i in spec.mirror_perm], [float(s) for s in spec.mirror_sign])
    return core.GaitProblem(model, opts, mirror=mirror)


def options_dict(o) -> dict:
    """Plain dict of the stored options of a GaitOptions (written to the gait file and the
    library manifest, read by verify): :data:`STORED_OPTIONS`."""
    return {k: getattr(o, k) for k in STORED_OPTIONS}


#: The options that define the NLP (stored with every gait): a library start needs them equal.
FORMULATION_OPTIONS = tuple(d.name for d in OPTION_DESCRIPTORS if d.group in ("formulation", "contact"))
