"""THE writer of the gait / gait-library HDF5 format (``docs/gait-format.md``).

Every file of the format is written through this module: a single solved gait
(:func:`write_gait`, a 1x1 library), a library from in-memory arrays (:func:`write_library`,
e.g. :mod:`gaitopt.gaits.synthetic`), and a library assembled from stored cell files
(:mod:`gaitopt.libbuild.assembly`, through :func:`write_root`, :func:`copy_cell`,
:func:`write_failed_cell` and :func:`write_reference`).  Files are written atomically
(temporary file, then ``os.replace``); their last step stores the content hash
(:mod:`gaitopt.gaits.content`).
"""

from __future__ import annotations

import json
import os
from typing import Any, Iterable, Mapping, Sequence

import h5py
import numpy as np

from gaitopt.atomic import atomic_path
from gaitopt.gaits.content import seal_open_file
from gaitopt.gaits.reference import gait_reference
from gaitopt.gaits.schema import (
    CELL,
    CELL_SCALARS,
    CONFIGURATION,
    DOMAIN_ATTRS,
    DOMAINS,
    FORMAT_NAME,
    FORMAT_VERSION,
    MID_FIELDS,
    NODE_FIELDS,
    REFERENCE_FIELDS,
    STANCE,
    SUCCESS_STATUS,
    GaitFileError,
    check_array,
    encode_attr,
)
from gaitopt.robot.pinmodel import NB
from gaitopt.robot.spec import RobotSpec

__all__ = [
    "write_gait",
    "write_library",
    "write_root",
    "write_cell",
    "write_failed_cell",
    "write_reference",
    "copy_cell",
    "libver",
    "CELL_ATTRS",
    "COMPRESS_MIN_BYTES",
]

#: Cell attributes :func:`write_library` takes from its ``cells`` dicts.
CELL_ATTRS = ("vx", "vy", "status", "reason", "period", "iterations", "solve_time", "objective", "max_violation")
#: Datasets larger than this (bytes) are gzip-compressed by :func:`copy_cell`; smaller ones contiguous.
COMPRESS_MIN_BYTES = 4096
_GZIP = {"compression": "gzip", "compression_opts": 4, "shuffle": True}


def libver():
    """HDF5 format bounds (h5py ``libver``) of an assembled library file: the newest object
    formats up to HDF5 1.14 (v2 object headers, compact groups: much less per-dataset overhead
    than the default "earliest").  Not HDF5 2.0's "latest": its datatype messages (e.g. of
    bool attributes) cannot be read by HDF5 1.x, i.e. by h5py wheels older than 3.16."""
    return ("v110", "v114") if h5py.version.hdf5_version_tuple[:2] >= (1, 14) else "latest"


# ------------------------------------------------------------------ parts
def write_root(
    f: h5py.File,
    *,
    robot_name: str,
    robot_hash: str,
    created_by: str,
    joint_names: Sequence[str],
    grid_vx: Sequence[float],
    grid_vy: Sequence[float],
    extra_attrs: Mapping[str, Any] | None = None,
) -> None:
    """Root attributes, ``/joint_names`` and ``/grid``."""
    f.attrs["format"] = FORMAT_NAME
    f.attrs["version"] = FORMAT_VERSION
    f.attrs["robot_name"] = robot_name
    f.attrs["robot_hash"] = robot_hash
    f.attrs["created_by"] = created_by
    f.attrs["configuration"] = CONFIGURATION
    for k, v in (extra_attrs or {}).items():
        f.attrs[k] = v
    f.create_dataset("joint_names", data=np.array(list(joint_names), dtype=h5py.string_dtype()))
    f.create_dataset("grid/vx", data=np.asarray(grid_vx, dtype=np.float64).reshape(-1))
    f.create_dataset("grid/vy", data=np.asarray(grid_vy, dtype=np.float64).reshape(-1))


def write_cell(
    f: h5py.File | h5py.Group,
    group: str,
    attrs: Mapping[str, Any],
    domains: Sequence[Mapping],
    options: Mapping[str, Any] | None = None,
    solver: Mapping[str, Any] | None = None,
) -> h5py.Group:
    """One cell group: its attributes, its domains (datasets ``t``, node and mid-point fields,
    ``bezier``, ``output_joints``; attributes :data:`DOMAIN_ATTRS` present in the dict; the
    ``impact`` group if present), ``options`` (attributes) and the ``solver`` point."""
    g = f.create_group(group)
    for k, v in attrs.items():
        g.attrs[k] = v
    for name, dom in zip(DOMAINS, domains):
        dg = g.create_group(name)
        for k in ("t",) + NODE_FIELDS + MID_FIELDS + ("bezier",):
            if dom.get(k) is not None:
                dg.create_dataset(k, data=np.asarray(dom[k], dtype=np.float64))
        if dom.get("output_joints") is not None:
            dg.create_dataset("output_joints", data=np.asarray(dom["output_joints"], dtype=np.int64))
        for k in DOMAIN_ATTRS:
            if k in dom:
                dg.attrs[k] = dom[k]
        if dom.get("impact") is not None:
            ig = dg.create_group("impact")
            for k, v in dom["impact"].items():
                ig.create_dataset(k, data=v)
    if options is not None:
        og = g.create_group("options")
        for k, v in options.items():
            og.attrs[k] = v
    if solver:
        sg = g.create_group("solver")
        for k, v in solver.items():
            if isinstance(v, str):
                sg.attrs[k] = v
            else:
                sg.create_dataset(k, data=np.asarray(v, dtype=np.float64), compression="gzip")
    return g


def write_failed_cell(
    f: h5py.File | h5py.Group, group: str, vx: float, vy: float, info: Mapping[str, Any]
) -> h5py.Group:
    """A failed cell: ``status = "failed"``, ``valid = False``, the ``reason`` and the solver
    statistics of ``info`` (``iterations``, ``solve_time``, ``start``, ``attempts``)."""
    g = f.create_group(group)
    g.attrs["vx"], g.attrs["vy"] = float(vx), float(vy)
    g.attrs["status"] = "failed"
    g.attrs["valid"] = False
    g.attrs["reason"] = str(info.get("reason", ""))
    g.attrs["iterations"] = int(info.get("iterations") or 0)
    g.attrs["solve_time"] = float(info.get("solve_time") or 0.0)
    g.attrs["start"] = str(info.get("start", ""))
    if info.get("attempts"):
        g.attrs["attempts_json"] = json.dumps(info["attempts"])
    return g


def copy_cell(src: h5py.Group, dst: h5py.Group, exclude: Iterable[str] = (), _prefix: str = "") -> None:
    """Recursively copy a stored cell group (attributes too) into ``dst``, gzip-compressing
    datasets larger than :data:`COMPRESS_MIN_BYTES`; the others are contiguous and
    uncompressed (a chunked, filtered dataset costs several KB of B-tree and header: most
    cell datasets are tiny).  ``exclude``: dataset paths relative to ``src`` (e.g.
    ``"solver/x"``) not to copy."""
    exclude = set(exclude)
    for k, v in src.attrs.items():
        dst.attrs[k] = v
    for key, item in src.items():
        rel = _prefix + key
        if isinstance(item, h5py.Group):
            copy_cell(item, dst.create_group(key), exclude, rel + "/")
        elif rel not in exclude:
            data = item[()]
            kw = _GZIP if getattr(data, "nbytes", 0) > COMPRESS_MIN_BYTES and data.dtype.kind in "fiub" else {}
            ds = dst.create_dataset(key, data=data, **kw)
            for a, av in item.attrs.items():
                ds.attrs[a] = av


def write_reference(f: h5py.File, reference: Mapping[str, Any], *, compress: bool = False) -> None:
    """``/reference``: ``phase (n_s,)``, the :data:`REFERENCE_FIELDS` ``(n_vx, n_vy, n_s, ...)``
    (float32; ``compress``: gzip, chunked per cell), ``frequency`` and ``valid`` ``(n_vx, n_vy)``."""
    r = f.create_group("reference")
    r.create_dataset("phase", data=np.asarray(reference["phase"], dtype=np.float32))
    for name in REFERENCE_FIELDS:
        data = np.asarray(reference[name], dtype=np.float32)
        kw = {"chunks": (1, 1) + data.shape[2:], **_GZIP} if compress else {}
        r.create_dataset(name, data=data, **kw)
    r.create_dataset("frequency", data=np.asarray(reference["frequency"], dtype=np.float32))
    r.create_dataset("valid", data=np.asarray(reference["valid"], dtype=bool))


# --------------------------------------------------------------- libraries
def write_library(
    path: str | os.PathLike,
    *,
    robot_name: str,
    robot_hash: str,
    created_by: str,
    joint_names: Sequence[str],
    grid_vx: Sequence[float],
    grid_vy: Sequence[float],
    reference: dict[str, np.ndarray],
    cells: dict[tuple[int, int], dict[str, Any]] | None = None,
    extra_attrs: dict[str, Any] | None = None,
) -> None:
    """Write a format-v2 library from arrays, atomically.

    Args:
        path: destination file.
        robot_name, robot_hash, created_by: root attributes.
        joint_names: the n joint names, in the order of the ``q``/``dq`` columns.
        grid_vx, grid_vy: ascending grid values (n_vx,), (n_vy,).
        reference: dense arrays ``phase`` (n_s,), ``q``, ``dq`` (n_vx, n_vy, n_s, n),
            ``feet_rel_com`` (n_vx, n_vy, n_s, 2, 3), ``base_height`` (n_vx, n_vy, n_s),
            ``base_quat`` (n_vx, n_vy, n_s, 4), ``frequency`` (n_vx, n_vy), ``valid`` (n_vx, n_vy).
        cells: per solved cell (ix, iy): the attributes of :data:`CELL_ATTRS` and
            ``domains``: a list of two dicts of domain datasets and ``phase_min``/``phase_max``
            (default the cycle halves).
        extra_attrs: further root attributes (e.g. ``synthetic=True``).
    """
    with atomic_path(os.fspath(path)) as tmp:
        with h5py.File(tmp, "w") as f:
            write_root(
                f,
                robot_name=robot_name,
                robot_hash=robot_hash,
                created_by=created_by,
                joint_names=joint_names,
                grid_vx=grid_vx,
                grid_vy=grid_vy,
                extra_attrs=extra_attrs,
            )
            for (ix, iy), cell in (cells or {}).items():
                doms = [
                    {
                        **dom,
                        "phase_min": float(dom.get("phase_min", 0.5 * d)),
                        "phase_max": float(dom.get("phase_max", 0.5 * (d + 1))),
                    }
                    for d, dom in enumerate(cell.get("domains", []))
                ]
                write_cell(f, f"cells/{ix}_{iy}", {a: cell[a] for a in CELL_ATTRS if a in cell}, doms)
            write_reference(f, reference)
            seal_open_file(f)


# -------------------------------------------------------------------- gaits
def _check_domain(dom: Any, name: str, nq: int, n: int) -> dict:
    """Validate one domain dict; return a clean copy (float arrays)."""
    if not isinstance(dom, Mapping):
        raise GaitFileError(f"gait.{name}: expected a dict")
    if "t" not in dom:
        raise GaitFileError(f"gait.{name}: missing 't'")
    t = np.asarray(dom["t"], dtype=float).reshape(-1)
    N = t.shape[0]
    if N < 2 or np.any(np.diff(t) <= 0) or not np.all(np.isfinite(t)):
        raise GaitFileError(f"gait.{name}.t: need >= 2 strictly increasing finite times")
    out: dict[str, Any] = {"t": t}
    widths = {"q": nq, "v": nq, "a": nq, "u": n, "wrench": 6}
    for k in NODE_FIELDS:
        out[k] = check_array(dom, k, (N, widths[k]), f"gait.{name}")
    mids = [k for k in MID_FIELDS if k in dom and dom[k] is not None]
    if mids:
        if len(mids) != len(MID_FIELDS):
            raise GaitFileError(f"gait.{name}: mid-point data needs all of {list(MID_FIELDS)}")
        out["t_mid"] = check_array(dom, "t_mid", (N - 1,), f"gait.{name}")
        for k in MID_FIELDS[1:]:
            out[k] = check_array(dom, k, (N - 1, widths[k[:-4]]), f"gait.{name}")
        if np.any(out["t_mid"] <= t[:-1]) or np.any(out["t_mid"] >= t[1:]):
            raise GaitFileError(f"gait.{name}.t_mid: must lie strictly inside the node intervals")
    if dom.get("bezier") is not None:
        b = np.asarray(dom["bezier"], dtype=float)
        if b.ndim != 2 or not np.all(np.isfinite(b)):
            raise GaitFileError(f"gait.{name}.bezier: expected a finite (n_out, M+1) array")
        oj = np.asarray(dom.get("output_joints", np.arange(b.shape[0])))
        if oj.shape != (b.shape[0],) or not np.issubdtype(oj.dtype, np.integer) or np.any(oj < 0) or np.any(oj >= n):
            raise GaitFileError(f"gait.{name}.output_joints: expected {b.shape[0]} int indices in [0, {n})")
        out["bezier"], out["output_joints"] = b, oj.astype(np.int64)
    stance = str(dom.get("stance", STANCE[name]))
    if stance != STANCE[name]:
        raise GaitFileError(f"gait.{name}.stance: expected '{STANCE[name]}', got '{stance}'")
    out["stance"] = stance
    out["phase_type"] = str(dom.get("phase_type", "time"))
    if out["phase_type"] not in ("state", "time"):
        raise GaitFileError(f"gait.{name}.phase_type: expected 'state' or 'time'")
    out["phase_min"] = float(dom.get("phase_min", t[0]))
    out["phase_max"] = float(dom.get("phase_max", t[-1]))
    imp = dom.get("impact")
    if not isinstance(imp, Mapping):
        raise GaitFileError(f"gait.{name}: missing 'impact' dict (v_minus, v_plus, impulse)")
    out["impact"] = {
        "v_minus": check_array(imp, "v_minus", (nq,), f"gait.{name}.impact"),
        "v_plus": check_array(imp, "v_plus", (nq,), f"gait.{name}.impact"),
        "impulse": check_array(imp, "impulse", (6,), f"gait.{name}.impact"),
    }
    return out


def _period(doms: list[dict]) -> float:
    return float(sum(d["t"][-1] - d["t"][0] for d in doms))


def write_gait(
    path: str | os.PathLike,
    gait: Mapping,
    spec: RobotSpec,
    options: Mapping | None = None,
    *,
    num_samples: int = 100,
    created_by: str = "gaitopt",
) -> None:
    """Write one gait as a 1x1 gait library, atomically (temp file + ``os.replace``).

    Args:
        path: destination .h5 file (replaced only if the whole write succeeds).
        gait: the gait dict (:mod:`gaitopt.gaits`).
        spec: the robot (joint names, hash, sole frames for the reference).
        options: solver options, written as attributes of ``/cells/0_0/options``
            (scalars, strings or 1-D numeric arrays; None values are skipped).
        num_samples: phase samples of ``/reference``.
        created_by: root attribute.
    Raises:
        GaitFileError: invalid gait data (nothing is written).
    """
    if not isinstance(gait, Mapping):
        raise GaitFileError("gait: expected a dict")
    nq, n = NB + spec.nu, spec.nu
    doms = [_check_domain(gait.get(d), d, nq, n) for d in DOMAINS]
    period = float(gait.get("period", _period(doms)))
    if abs(period - _period(doms)) > 1e-9 * max(1.0, period):
        raise GaitFileError(f"gait.period {period} != sum of the domain durations {_period(doms)}")
    if int(num_samples) < 2:
        raise GaitFileError("num_samples must be >= 2")
    cell_attrs: dict[str, Any] = {}
    for k in CELL_SCALARS:
        if k in gait and gait[k] is not None:
            cell_attrs[k] = encode_attr(gait[k], f"gait.{k}")
    for k in ("vx", "vy"):
        if k not in cell_attrs:
            raise GaitFileError(f"gait: missing '{k}' (the command)")
    cell_attrs["period"] = period
    cell_attrs.setdefault("status", "unknown")
    cell_attrs.setdefault("reason", "")
    for k, v in (gait.get("extra") or {}).items():
        cell_attrs[str(k)] = encode_attr(v, f"gait.extra.{k}")
    valid = bool(gait["valid"]) if "valid" in gait else str(cell_attrs["status"]) in SUCCESS_STATUS
    cell_attrs["valid"] = valid
    # the library format's cell status is "ok" / "failed"; keep the solver's own word apart
    if cell_attrs["status"] not in ("ok", "failed"):
        cell_attrs.setdefault("solver_status", cell_attrs["status"])
    cell_attrs["status"] = "ok" if valid else "failed"
    opts = {str(k): encode_attr(v, f"options.{k}") for k, v in (options or {}).items() if v is not None}
    ref = gait_reference(dict(zip(DOMAINS, doms)), spec, num_samples)
    reference = {
        "phase": ref["phase"],
        "frequency": np.full((1, 1), ref["frequency"]),
        "valid": np.full((1, 1), valid),
        **{k: np.asarray(ref[k])[None, None] for k in REFERENCE_FIELDS},
    }
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            write_root(
                f,
                robot_name=spec.name,
                robot_hash=spec.model_hash,
                created_by=created_by,
                joint_names=spec.joint_names,
                grid_vx=[cell_attrs["vx"]],
                grid_vy=[cell_attrs["vy"]],
            )
            write_cell(f, CELL, cell_attrs, doms, opts, gait.get("solver"))
            write_reference(f, reference)
            seal_open_file(f)
