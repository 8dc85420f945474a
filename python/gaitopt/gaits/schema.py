"""The gait / gait-library HDF5 format: names, versions, fields, errors, attribute coding.

The one statement of the format in code (``docs/gait-format.md`` is the prose): the writer
(:mod:`gaitopt.gaits.writer`), the reader (:mod:`gaitopt.gaits.reader`) and the library
query (:mod:`gaitopt.gaits.library`) take every name from here.
"""

from __future__ import annotations

import os
from typing import Any, Mapping

import h5py
import numpy as np

__all__ = [
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "SUPPORTED_VERSIONS",
    "CONFIGURATION",
    "REFERENCE_FIELDS",
    "CELL",
    "DOMAINS",
    "STANCE",
    "CELL_SCALARS",
    "NODE_FIELDS",
    "MID_FIELDS",
    "DOMAIN_ATTRS",
    "SOLVER_POINTS",
    "SUCCESS_STATUS",
    "LibraryError",
    "GaitFileError",
    "decode_attr",
    "attr_str",
    "attr_bool",
    "cell_is_valid",
    "encode_attr",
    "check_array",
    "cell_group",
    "reference_shape",
    "open_file",
]

FORMAT_NAME = "gaitopt-gait-library"
FORMAT_VERSION = 2
#: Versions the reader accepts (v2 adds mirrored cells stored by reference to their source
#: cell, ``mirror_of_cell``, and optional solver points; ``/reference`` is unchanged).
SUPPORTED_VERSIONS = (1, 2)
#: Root attribute ``configuration``: the coordinates of the stored q and v.
CONFIGURATION = "q = [x, y, z, yaw, pitch, roll, joints]; v = dq/dt (base linear in world)"

#: Fields of ``/reference`` with their trailing shapes (after n_vx, n_vy, n_s).
#: ``None`` stands for the number of joints.
REFERENCE_FIELDS: dict[str, tuple] = {
    "q": (None,),
    "dq": (None,),
    "feet_rel_com": (2, 3),
    "base_height": (),
    "base_quat": (4,),
}

#: Group of the single cell of a gait file (a 1x1 library).
CELL = "cells/0_0"
#: The two domains of a cycle: right stance, then left stance.
DOMAINS = ("domain0", "domain1")
STANCE = {"domain0": "right", "domain1": "left"}
#: Scalar cell attributes taken from a gait dict (further ones come from its ``extra``).
CELL_SCALARS = (
    "vx",
    "vy",
    "status",
    "reason",
    "period",
    "iterations",
    "solve_time",
    "objective",
    "max_violation",
    "eval_time",
    "worst_constraint",
    "two_domain",
    "variant",
)
#: Per-node datasets of a domain (besides ``t``), and the Hermite-Simpson mid-point ones.
NODE_FIELDS = ("q", "v", "a", "u", "wrench")
MID_FIELDS = ("t_mid", "q_mid", "v_mid", "a_mid", "u_mid", "wrench_mid")
#: Attributes of a domain group.
DOMAIN_ATTRS = ("stance", "phase_type", "phase_min", "phase_max")
#: Datasets of a cell's ``solver`` group (the primal-dual point) that ``--slim`` leaves out.
SOLVER_POINTS = ("x", "lam_g", "lam_x")
#: Solver statuses counted as a valid (usable) cell when ``valid`` is not given.
SUCCESS_STATUS = ("ok", "solved", "success", "optimal", "acceptable", "Solve_Succeeded", "Solved_To_Acceptable_Level")


class LibraryError(ValueError):
    """A gait library file is missing, malformed, of another version or for another robot."""


class GaitFileError(LibraryError):
    """Bad gait data or an unreadable / malformed gait file (one-line message)."""

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).split()))


def cell_group(ix: int, iy: int) -> str:
    """Name of the group of grid cell (ix, iy) under ``/cells``."""
    return f"{ix}_{iy}"


def reference_shape(name: str, n_vx: int, n_vy: int, n_s: int, n_joints: int) -> tuple:
    """Full shape of ``/reference/<name>``."""
    return (n_vx, n_vy, n_s) + tuple(n_joints if t is None else t for t in REFERENCE_FIELDS[name])


def open_file(path: str | os.PathLike, what: str, error: type[Exception]) -> h5py.File:
    """Open an HDF5 file of the format for reading; ``error`` (one line) if it is missing or not HDF5."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise error(f"{what} {path!r} does not exist")
    try:
        return h5py.File(path, "r")
    except OSError as exc:
        raise error(f"{path!r} is not an HDF5 file: {exc}") from None


# ------------------------------------------------------------- attributes
def decode_attr(v: Any) -> Any:
    """An HDF5 attribute (or string dataset element) as a Python value: bytes -> str,
    numpy scalars and 0-d arrays -> Python scalars; arrays unchanged."""
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.shape == ():
        return decode_attr(v.item())
    if isinstance(v, np.generic):
        return v.item()
    return v


def attr_bool(v: Any) -> bool:
    """A flag attribute: a bool, a number, or text ``1``/``true``/``yes``/``on`` (any case)."""
    v = decode_attr(v)
    if isinstance(v, str):
        return v.strip().lower() in ("1", "true", "yes", "on")
    return bool(v)


def attr_str(v: Any) -> str:
    """An attribute as text."""
    return str(decode_attr(v))


def cell_is_valid(attrs: Mapping[str, Any]) -> bool:
    """Whether a library cell (the attributes of its ``/cells/<ix>_<iy>`` group) holds a usable
    gait: its ``valid`` flag where it has one (the writer sets it on every cell), else whether
    its ``status`` is ``"ok"``. The one statement of the rule; a reader that also has the
    ``/reference/valid`` grid requires both."""
    if "valid" in attrs:
        return attr_bool(attrs["valid"])
    return attr_str(attrs.get("status", "")) == "ok"


def encode_attr(v: Any, where: str, error: type[Exception] = GaitFileError) -> Any:
    """A value to store as an attribute: bool, int, float, str or a 1-D numeric array."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v)
    if isinstance(v, str):
        return v
    try:
        a = np.asarray(v)
    except Exception:
        a = None
    if a is not None and a.dtype.kind in "biuf" and a.ndim == 1:
        return a
    raise error(f"{where}: unsupported attribute value {v!r} (scalar, string or 1-D numeric)")


def check_array(
    dom: Mapping, key: str, shape: tuple, where: str, *, error: type[Exception] = GaitFileError, finite: bool = True
) -> np.ndarray:
    """``dom[key]`` as a float array of exactly ``shape``; raises ``error`` (one line) if it
    is missing, not numeric, of another shape, or (with ``finite``) has NaN / inf."""
    if key not in dom:
        raise error(f"{where}: missing '{key}'")
    try:
        a = np.asarray(dom[key], dtype=float)
    except (TypeError, ValueError):
        raise error(f"{where}.{key}: not a numeric array") from None
    if a.shape != shape:
        raise error(f"{where}.{key}: shape {a.shape}, expected {shape}")
    if finite and not np.all(np.isfinite(a)):
        raise error(f"{where}.{key}: non-finite values")
    return a
