"""Write and read ONE solved gait cycle in the gait-library format (a 1x1 grid).

The file is a valid format-v2 gait library (see ``docs/gait-format.md`` and
:mod:`gaitopt.library`): root attributes, ``/joint_names``, ``/grid/vx``,
``/grid/vy``, the dense ``/reference`` arrays, plus the full solution under
``/cells/0_0`` (section "Cell contents" of ``docs/gait-format.md``).

The in-memory gait dict (argument of :func:`write_gait`, result of
:func:`read_gait`; nq = nv = 6 + n, n = number of joints, N nodes per domain):

* cell scalars: ``vx``, ``vy`` [m/s] (command), ``status`` (str; written as
  the library format's ``"ok"``/``"failed"`` from ``valid``, the given
  solver status, e.g. Ipopt's, is kept as ``solver_status``), ``reason``
  (str), ``period`` [s], ``iterations``, ``solve_time`` [s], ``objective``,
  ``max_violation``; optional ``eval_time``, ``worst_constraint``,
  ``two_domain`` (bool), ``variant``, ``valid`` (bool, default: ``status`` in
  :data:`SUCCESS_STATUS`) and any other scalar in ``extra`` (a dict);
* ``domain0`` (right stance), ``domain1`` (left stance), each a dict with
  ``t (N,)`` [s], ``q (N, nq)``, ``v (N, nv)``, ``a (N, nv)``, ``u (N, n)`` [N m],
  ``wrench (N, 6)`` (stance-sole contact wrench fx fy fz [N] mx my mz [N m]
  in the sole's LOCAL frame), optional Hermite-Simpson mid-points
  ``t_mid (N-1,)``, ``q_mid``, ``v_mid``, ``a_mid``, ``u_mid``, ``wrench_mid``,
  optional ``bezier (n_out, M+1)`` and ``output_joints (n_out,)`` (int
  indices into the n joints), attributes ``stance`` ("right"/"left"),
  ``phase_type`` ("state"/"time"), ``phase_min``, ``phase_max``, and
  ``impact``: ``{"v_minus" (nv,), "v_plus" (nv,), "impulse" (6,)}`` -- the
  impact that ENDS this domain, impulse at the NEW stance sole, LOCAL frame;
* optional ``solver``: the optimizer's primal/dual point for warm starts
  (``variant`` str, ``x``, ``lam_g``, ``lam_x`` 1-D arrays), under
  ``/cells/0_0/solver``;
* ``options``: solver options (``mu``, ``min_normal_force``, ``clearance``,
  ``collocation``, ``nodes``, ``degree``, ...); on write they are passed
  separately.

Times: each domain's ``t`` may start anywhere (absolute cycle time or 0); the
cycle is domain0 then domain1 with durations ``t[-1] - t[0]``, and the
period must equal their sum.
"""

from __future__ import annotations

import os
from typing import Any, Mapping

import h5py
import numpy as np
import pinocchio

from gaitopt.atomic import atomic_path
from gaitopt.library import FORMAT_NAME, FORMAT_VERSION, REFERENCE_FIELDS, LibraryError
from gaitopt.pinmodel import NB, build_model, euler_zyx_to_quat_wxyz, frame_id
from gaitopt.robot import RobotSpec

__all__ = ["GaitFileError", "SUCCESS_STATUS", "write_gait", "read_gait", "gait_reference",
           "CELL", "DOMAINS"]

#: Solver statuses counted as a valid (usable) cell when ``valid`` is not given.
SUCCESS_STATUS = ("ok", "solved", "success", "optimal", "acceptable", "Solve_Succeeded",
                  "Solved_To_Acceptable_Level")
#: Group of the single cell.
CELL = "cells/0_0"
DOMAINS = ("domain0", "domain1")
CELL_SCALARS = ("vx", "vy", "status", "reason", "period", "iterations", "solve_time",
                "objective", "max_violation", "eval_time", "worst_constraint", "two_domain",
                "variant")
NODE_FIELDS = ("q", "v", "a", "u", "wrench")
MID_FIELDS = ("t_mid", "q_mid", "v_mid", "a_mid", "u_mid", "wrench_mid")
STANCE = {"domain0": "right", "domain1": "left"}


class GaitFileError(LibraryError):
    """Bad gait data or an unreadable / malformed gait file (one-line message)."""

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).split()))


# --------------------------------------------------------------------- checks
def check_array(dom: Mapping, key: str, shape: tuple, where: str, *,
                error: type[Exception] = GaitFileError, finite: bool = True) -> np.ndarray:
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
        if oj.shape != (b.shape[0],) or not np.issubdtype(oj.dtype, np.integer) \
                or np.any(oj < 0) or np.any(oj >= n):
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
    out["impact"] = {"v_minus": check_array(imp, "v_minus", (nq,), f"gait.{name}.impact"),
                     "v_plus": check_array(imp, "v_plus", (nq,), f"gait.{name}.impact"),
                     "impulse": check_array(imp, "impulse", (6,), f"gait.{name}.impact")}
    return out


def _attr_value(v: Any, where: str) -> Any:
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
    except Exception:  # noqa: BLE001
        a = None
    if a is not None and a.dtype.kind in "biuf" and a.ndim == 1:
        return a
    raise GaitFileError(f"{where}: unsupported attribute value {v!r} (scalar, string or 1-D numeric)")


def _period(doms: list[dict]) -> float:
    return float(sum(d["t"][-1] - d["t"][0] for d in doms))


# ------------------------------------------------------------------ reference
def _hermite(t: np.ndarray, q: np.ndarray, v: np.ndarray, tau: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray]:
    """Cubic Hermite interpolation of (q, v) at times tau; returns (q, dq/dt) (len(tau), nq)."""
    i = np.clip(np.searchsorted(t, tau, side="right") - 1, 0, len(t) - 2)
    h = (t[i + 1] - t[i])[:, None]
    s = ((tau - t[i])[:, None]) / h
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    d00, d10, d01, d11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
    q0, q1, v0, v1 = q[i], q[i + 1], v[i], v[i + 1]
    qi = h00 * q0 + h10 * h * v0 + h01 * q1 + h11 * h * v1
    vi = (d00 * q0 + d01 * q1) / h + d10 * v0 + d11 * v1
    return qi, vi


def gait_reference(gait: Mapping, spec: RobotSpec, num_samples: int = 100,
                   model_data=None) -> dict[str, np.ndarray]:
    """Dense reference of one cycle, uniformly sampled in normalised phase [0, 1).

    Sample k is at cycle time ``k / num_samples * period`` (domain0 first),
    interpolated by cubic Hermite splines of (q, v) within the domain.

    Returns:
        ``phase (n_s,)``, ``q``/``dq (n_s, n)`` (joints), ``feet_rel_com
        (n_s, 2, 3)`` (left, right sole origin minus CoM, world axes),
        ``base_height (n_s,)`` (q z), ``base_quat (n_s, 4)`` (wxyz of the ZYX
        Euler angles), ``frequency`` (1 / period) -- all float64.
    """
    model, data = model_data or build_model(spec)
    doms = [gait[d] for d in DOMAINS]
    durations = [float(d["t"][-1] - d["t"][0]) for d in doms]
    period = sum(durations)
    n_s = int(num_samples)
    phase = np.arange(n_s) / n_s
    tc = phase * period
    Q = np.empty((n_s, model.nq))
    V = np.empty((n_s, model.nv))
    in0 = tc < durations[0]
    for d, mask, offset in ((0, in0, 0.0), (1, ~in0, durations[0])):
        if mask.any():
            dom = doms[d]
            t = np.asarray(dom["t"], dtype=float)
            Q[mask], V[mask] = _hermite(t, np.asarray(dom["q"], float), np.asarray(dom["v"], float),
                                        t[0] + tc[mask] - offset)
    fl, fr = frame_id(model, spec.sole_frames[0]), frame_id(model, spec.sole_frames[1])
    feet = np.empty((n_s, 2, 3))
    for k in range(n_s):
        pinocchio.framesForwardKinematics(model, data, Q[k])
        com = pinocchio.centerOfMass(model, data, Q[k], False)
        feet[k, 0] = data.oMf[fl].translation - com
        feet[k, 1] = data.oMf[fr].translation - com
    return {"phase": phase, "q": Q[:, NB:], "dq": V[:, NB:], "feet_rel_com": feet,
            "base_height": Q[:, 2].copy(), "base_quat": euler_zyx_to_quat_wxyz(Q[:, 3:6]),
            "frequency": 1.0 / period}


# ---------------------------------------------------------------------- write
def write_gait(path: str | os.PathLike, gait: Mapping, spec: RobotSpec, options: Mapping | None = None,
               *, num_samples: int = 100, created_by: str = "gaitopt") -> None:
    """Write one gait as a 1x1 gait library, atomically (temp file + ``os.replace``).

    Args:
        path: destination .h5 file (replaced only if the whole write succeeds).
        gait: the gait dict (module docstring).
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
            cell_attrs[k] = _attr_value(gait[k], f"gait.{k}")
    for k in ("vx", "vy"):
        if k not in cell_attrs:
            raise GaitFileError(f"gait: missing '{k}' (the command)")
    cell_attrs["period"] = period
    cell_attrs.setdefault("status", "unknown")
    cell_attrs.setdefault("reason", "")
    for k, v in (gait.get("extra") or {}).items():
        cell_attrs[str(k)] = _attr_value(v, f"gait.extra.{k}")
    valid = bool(gait["valid"]) if "valid" in gait else str(cell_attrs["status"]) in SUCCESS_STATUS
    cell_attrs["valid"] = valid
    # the library format's cell status is "ok" / "failed"; keep the solver's own word apart
    if cell_attrs["status"] not in ("ok", "failed"):
        cell_attrs.setdefault("solver_status", cell_attrs["status"])
    cell_attrs["status"] = "ok" if valid else "failed"
    opts = {str(k): _attr_value(v, f"options.{k}") for k, v in (options or {}).items() if v is not None}
    ref = gait_reference({d: dom for d, dom in zip(DOMAINS, doms)}, spec, num_samples)

    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            _write_root(f, spec, created_by, cell_attrs)
            _write_cell(f, cell_attrs, doms, opts, gait.get("solver"))
            _write_reference(f, ref, valid)


def _write_root(f: h5py.File, spec: RobotSpec, created_by: str, cell_attrs: Mapping) -> None:
    f.attrs["format"] = FORMAT_NAME
    f.attrs["version"] = FORMAT_VERSION
    f.attrs["robot_name"] = spec.name
    f.attrs["robot_hash"] = spec.model_hash
    f.attrs["created_by"] = created_by
    f.attrs["configuration"] = "q = [x, y, z, yaw, pitch, roll, joints]; v = dq/dt (base linear in world)"
    f.create_dataset("joint_names", data=np.array(list(spec.joint_names), dtype=h5py.string_dtype()))
    f.create_dataset("grid/vx", data=np.array([cell_attrs["vx"]], dtype=np.float64))
    f.create_dataset("grid/vy", data=np.array([cell_attrs["vy"]], dtype=np.float64))


def _write_cell(f: h5py.File, cell_attrs: Mapping, doms: list[dict], opts: Mapping,
                solver: Mapping | None = None) -> None:
    g = f.create_group(CELL)
    for k, v in cell_attrs.items():
        g.attrs[k] = v
    for name, dom in zip(DOMAINS, doms):
        dg = g.create_group(name)
        for k in ("t",) + NODE_FIELDS + MID_FIELDS + ("bezier",):
            if k in dom:
                dg.create_dataset(k, data=np.asarray(dom[k], dtype=np.float64))
        if "output_joints" in dom:
            dg.create_dataset("output_joints", data=np.asarray(dom["output_joints"], dtype=np.int64))
        for k in ("stance", "phase_type", "phase_min", "phase_max"):
            dg.attrs[k] = dom[k]
        ig = dg.create_group("impact")
        for k, v in dom["impact"].items():
            ig.create_dataset(k, data=v)
    og = g.create_group("options")
    for k, v in opts.items():
        og.attrs[k] = v
    if solver:
        sg = g.create_group("solver")
        for k, v in solver.items():
            if isinstance(v, str):
                sg.attrs[k] = v
            else:
                sg.create_dataset(k, data=np.asarray(v, dtype=np.float64), compression="gzip")


def _write_reference(f: h5py.File, ref: Mapping, valid: bool) -> None:
    r = f.create_group("reference")
    r.create_dataset("phase", data=np.asarray(ref["phase"], dtype=np.float32))
    for name in REFERENCE_FIELDS:
        r.create_dataset(name, data=np.asarray(ref[name], dtype=np.float32)[None, None])
    r.create_dataset("frequency", data=np.full((1, 1), ref["frequency"], dtype=np.float32))
    r.create_dataset("valid", data=np.full((1, 1), valid, dtype=bool))


# ----------------------------------------------------------------------- read
def _py(v: Any) -> Any:
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.generic):
        return v.item()
    return v


def read_gait(path: str | os.PathLike, cell: str = "0_0", spec: RobotSpec | None = None) -> dict:
    """Read a gait written by :func:`write_gait` (or one cell of a library).

    A library cell stored as a mirror by reference (format v2: attribute ``mirror_of_cell``
    = the source cell's group name, no domain groups; written by
    :func:`gaitopt.libbuild.assemble_library`) is rebuilt as
    :func:`gaitopt.libbuild.mirror_gait` of the source cell, with the mirrored cell's own
    attributes and reference and the source cell's options; that needs ``spec``, the robot
    the library was made for.

    Args:
        path: the .h5 file.
        cell: the cell group name under ``/cells`` ("ix_iy").
        spec: the robot, only used for a mirrored-by-reference cell (default: the bundled
            robot, :func:`gaitopt.robot.load_robot`).
    Returns:
        The gait dict (module docstring) plus ``options`` (dict), ``attrs``
        (root attributes), ``joint_names`` (tuple) and ``reference`` (this
        cell's dense arrays: ``phase (n_s,)``, ``q``, ``dq``, ``feet_rel_com``,
        ``base_height``, ``base_quat``, ``frequency`` (float), ``valid`` (bool)).
    Raises:
        GaitFileError: missing / non-HDF5 file, missing groups or datasets; a
            mirrored-by-reference cell read with a robot of another model hash.
    """
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise GaitFileError(f"gait file {path!r} does not exist")
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise GaitFileError(f"{path!r} is not a readable HDF5 file: {exc}") from None
    try:
        with f:
            if _py(f.attrs.get("format")) != FORMAT_NAME:
                raise GaitFileError(f"{path!r} is not a gait file (format={_py(f.attrs.get('format'))!r})")
            gname = f"cells/{cell}"
            if gname not in f:
                raise GaitFileError(f"{path!r} lacks group /{gname}")
            g = f[gname]
            source_cell = _py(g.attrs.get("mirror_of_cell")) if DOMAINS[0] not in g else None
            if source_cell is None:
                return _read_cell(f, path, cell)
            own = _read_cell(f, path, cell, domains=False)
            if f"cells/{source_cell}" not in f or DOMAINS[0] not in f[f"cells/{source_cell}"]:
                raise GaitFileError(f"{path!r}: cell {cell} is stored as the mirror of cell {source_cell}, "
                                    "which has no trajectories")
            source = _read_cell(f, path, str(source_cell))
    except GaitFileError:
        raise
    except (OSError, KeyError, ValueError, IndexError) as exc:
        raise GaitFileError(f"{path!r} is malformed: {type(exc).__name__}: {exc}") from None
    return _mirrored_cell(path, cell, str(source_cell), own, source, spec)


def _mirrored_cell(path: str, cell: str, source_cell: str, own: dict, source: dict,
                   spec: RobotSpec | None) -> dict:
    """The gait dict of a cell stored as the mirror of ``source_cell`` (see :func:`read_gait`)."""
    from gaitopt.libbuild import mirror_gait  # lazy: libbuild imports this module
    from gaitopt.robot import RobotError, load_robot

    file_hash = str(own["attrs"].get("robot_hash") or "")
    if spec is None:
        try:
            spec = load_robot()
        except RobotError as exc:
            raise GaitFileError(f"{path!r}: cell {cell} is stored as the mirror of cell {source_cell} and "
                                f"reading it needs the robot it was made for: {exc}") from None
    if file_hash != spec.model_hash:
        raise GaitFileError(
            f"{path!r}: cell {cell} is stored as the mirror of cell {source_cell} and reading it needs the "
            f"robot it was made for (model hash {file_hash[:16] or '<none>'}..., not "
            f"{spec.model_hash[:16]}... of robot {spec.name}); pass spec= / --robot")
    try:
        out = mirror_gait(source, spec)
    except (RobotError, KeyError, ValueError, IndexError) as exc:
        raise GaitFileError(f"{path!r}: cannot mirror cell {source_cell} into cell {cell}: "
                            f"{type(exc).__name__}: {exc}") from None
    out.pop("options", None)
    out.update({k: v for k, v in own.items() if k not in DOMAINS})
    out["options"] = dict(source.get("options") or {})
    return out


def _read_cell(f: h5py.File, path: str, cell: str, domains: bool = True) -> dict:
    """One cell as stored (:func:`read_gait` without following ``mirror_of_cell``)."""
    gname = f"cells/{cell}"
    if gname not in f:
        raise GaitFileError(f"{path!r} lacks group /{gname}")
    g = f[gname]
    out: dict[str, Any] = {k: _py(v) for k, v in g.attrs.items()}
    out["attrs"] = {k: _py(v) for k, v in f.attrs.items()}
    out["joint_names"] = tuple(_py(x) for x in f["joint_names"][()])
    for name in DOMAINS if domains else ():
        if name not in g:
            raise GaitFileError(f"{path!r} lacks group /{gname}/{name}")
        dg = g[name]
        dom: dict[str, Any] = {k: _py(v) for k, v in dg.attrs.items()}
        for k in dg:
            if isinstance(dg[k], h5py.Dataset):
                dom[k] = dg[k][()]
        for k in ("t",) + NODE_FIELDS:
            if k not in dom:
                raise GaitFileError(f"{path!r} lacks dataset /{gname}/{name}/{k}")
        if "impact" not in dg:
            raise GaitFileError(f"{path!r} lacks group /{gname}/{name}/impact")
        dom["impact"] = {k: dg["impact"][k][()] for k in dg["impact"]}
        out[name] = dom
    out["options"] = {k: _py(v) for k, v in g["options"].attrs.items()} if "options" in g else {}
    if "solver" in g:
        sg = g["solver"]
        out["solver"] = {k: _py(v) for k, v in sg.attrs.items()}
        out["solver"].update({k: sg[k][()] for k in sg})
    ref: dict[str, Any] = {}
    if "reference" in f:
        ix, iy = (int(x) for x in cell.split("_"))
        r = f["reference"]
        ref["phase"] = r["phase"][()]
        for name in REFERENCE_FIELDS:
            ref[name] = r[name][ix, iy]
        ref["frequency"] = float(r["frequency"][ix, iy])
        ref["valid"] = bool(r["valid"][ix, iy])
    out["reference"] = ref
    return out
