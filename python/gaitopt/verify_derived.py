"""Checks of what is DERIVED from a cell's trajectories (part of :func:`gaitopt.verify.verify_gait`).

The physics checks of :mod:`gaitopt.verify` recompute dynamics, contacts and limits at the
nodes; these ones tie the rest of a gait file to its trajectories, so that an edit of any
stored number the RL side or a warm start reads is caught:

(h) ``collocation defects q`` / ``collocation defects v``: the transcription's own equations
    between neighbouring nodes, on the joints (the base follows from the held stance sole,
    checked by (c)).  Trapezoidal: ``q_{k+1} - q_k - h/2 (v_k + v_{k+1})`` and the same for
    (v, a); Hermite-Simpson: ``q_{k+1} - q_k - h/6 (v_k + 4 v_m + v_{k+1})`` with
    ``v_m = (v_k + v_{k+1})/2 + h/8 (a_k - a_{k+1})`` and ``v_{k+1} - v_k - h/6 (a_k + 4 a_mid
    + a_{k+1})``.  Applicable when ``options["collocation"]`` names the scheme.  Measured on
    the bundled library (189 cells): worst 2.3e-9 rad and 5.4e-8 rad/s; a 0.01 rad edit of
    one joint at one node makes the q defect 0.01 (tolerances ``defect_q`` 1e-5 rad,
    ``defect_v`` 1e-4 rad/s: 4000x and 1800x above the measured worst, 1000x below the edit).
    The node dynamics (a) alone miss such an edit of a swing-ankle joint (residual 0.9x its
    tolerance, measured on the (0.3, 0.1) cell) and barely see it at an arm yaw or elbow
    (1.5-2x).  ``mid-points = Hermite of the nodes`` (Hermite-Simpson): the stored ``t_mid``,
    ``q_mid``, ``v_mid`` are what the optimizer derives from the nodes (the interval middle
    and the cubic Hermite interpolants), to the ``position`` / ``velocity`` tolerances, in
    units of which it is reported (tolerance 1).
(i) ``virtual constraints (Bezier outputs)``: the output dynamics the NLP enforces at every
    node (and Hermite-Simpson mid-point), ``y'' + 2 e y' + e^2 y = 0`` with ``y = q_out -
    b(s)``, ``b`` the Bezier polynomial of the stored coefficients, ``s = (theta -
    phase_min) / (phase_max - phase_min)`` (theta = t, or the pelvis x for a state phase),
    ``e = options["output_gain"]``, reported as ``|residual| / e^2`` [rad]; and ``y = y' =
    0`` at the domain start.  Measured worst on the bundled library 2.3e-7 rad; tolerance
    ``outputs`` 1e-4 rad; a +0.05 coefficient gives >= 1e-2.  ``phase range = pelvis x``
    (state phase only): ``phase_min`` / ``phase_max`` equal the pelvis x at the domain ends.
(j) ``reference/<field>`` (a cell read from a file): the stored dense ``/reference`` row
    (``phase``, ``q``, ``dq``, ``feet_rel_com``, ``base_height``, ``base_quat``,
    ``frequency``) against the one rebuilt from the trajectories
    (:func:`gaitopt.gaits.reference.gait_reference`, what the writer stored), ``|stored -
    rebuilt| / (1 + |rebuilt|)`` <= ``reference_rtol`` (1e-5), and ``reference/valid`` equal
    to the cell's ``valid``.  Measured worst over the 189 bundled cells: 5.2e-8 (dq; the
    library stores float32, which rounds to ~6e-8 relative), 200x below the tolerance; an
    edit of 1e-4 rad of one stored sample is caught.
(k) file level, :func:`check_grid`: ``/grid/vx``, ``/grid/vy`` at a cell's indices equal
    the cell's command attributes (which (g) ties to the trajectories);
    :func:`check_valid_flags`: ``/reference/valid`` equals every cell's ``valid``, failed
    cells included.
"""

from __future__ import annotations

import os
from math import comb
from typing import Any

import h5py
import numpy as np

from gaitopt.gaits.reference import gait_reference
from gaitopt.gaits.schema import DOMAINS, REFERENCE_FIELDS
from gaitopt.robot.pinmodel import NB
from gaitopt.verify_types import Check, Tolerances, make_check, optional_check

__all__ = [
    "check_collocation",
    "check_outputs",
    "check_reference",
    "check_grid",
    "check_valid_flags",
    "cells_of",
    "bezier",
    "DERIVED_CHECKS",
]

_NAN = float("nan")


def _worst_interval(values: np.ndarray, name: str) -> tuple[float, str]:
    flat = np.abs(values).reshape(values.shape[0], -1).max(axis=1)
    k = int(np.argmax(flat))
    return float(flat[k]), f"{name} nodes {k}-{k + 1}"


def check_collocation(g: Any, tol: Tolerances) -> list[Check]:
    """(h): the collocation defects of the joints between neighbouring nodes."""
    scheme = str(g.opts.get("collocation", ""))
    if scheme not in ("trapezoidal", "hermite-simpson"):
        why = f"collocation option {scheme!r}" if scheme else "no collocation option"
        return [
            Check("collocation defects q", _NAN, tol.defect_q, "rad", why, applicable=False),
            Check("collocation defects v", _NAN, tol.defect_v, "rad/s", why, applicable=False),
            Check(MID_CHECK, _NAN, tol.position, "m, rad", why, applicable=False),
        ]
    qp, vp, mp = [], [], []
    for d in g.doms:
        if scheme == "hermite-simpson" and d["has_mid"]:
            mp += _mid_points(d, tol)
        h = np.diff(d["t"])[:, None]
        Q, V, A = d["q"][:, NB:], d["v"][:, NB:], d["a"][:, NB:]
        if scheme == "trapezoidal":
            dq = Q[1:] - Q[:-1] - h / 2 * (V[:-1] + V[1:])
            dv = V[1:] - V[:-1] - h / 2 * (A[:-1] + A[1:])
        elif d["has_mid"]:
            vm = (V[:-1] + V[1:]) / 2 + h / 8 * (A[:-1] - A[1:])
            dq = Q[1:] - Q[:-1] - h / 6 * (V[:-1] + 4 * vm + V[1:])
            dv = V[1:] - V[:-1] - h / 6 * (A[:-1] + 4 * d["a_mid"][:, NB:] + A[1:])
        else:  # a Hermite-Simpson gait without its mid-points: cannot be checked, fails
            qp.append((_NAN, f"{d['name']}: no mid-point data"))
            vp.append((_NAN, f"{d['name']}: no mid-point data"))
            continue
        qp.append(_worst_interval(dq, d["name"]))
        vp.append(_worst_interval(dv, d["name"]))
    mid = (
        _nan_aware(MID_CHECK, mp, 1.0, "x tol", "q: position, v: velocity tolerance")
        if mp
        else Check(
            MID_CHECK,
            _NAN,
            1.0,
            "x tol",
            "trapezoidal: no mid-points" if scheme == "trapezoidal" else "no mid-point data",
            applicable=False,
        )
    )
    return [
        _nan_aware("collocation defects q", qp, tol.defect_q, "rad", scheme),
        _nan_aware("collocation defects v", vp, tol.defect_v, "rad/s", scheme),
        mid,
    ]


#: The stored Hermite-Simpson mid-points against the interpolation of the nodes.
MID_CHECK = "mid-points = Hermite of the nodes"


def _mid_points(d: dict, tol: Tolerances) -> list[tuple[float, str]]:
    """The optimizer stores derived mid-points (cpp/hzd/src/gait/trajectory.cpp): ``t_m`` the
    interval middle, ``q_m = (q_k + q_{k+1})/2 + h/8 (v_k - v_{k+1})``, ``v_m = (v_k +
    v_{k+1})/2 + h/8 (a_k - a_{k+1})``; the errors in units of the position / velocity
    tolerances (every coordinate, the base included)."""
    t, q, v, a = d["t"], d["q"], d["v"], d["a"]
    h = np.diff(t)[:, None]
    et = np.abs(d["t_mid"] - (t[:-1] + t[1:]) / 2)[:, None] / tol.position
    eq = np.abs(d["q_mid"] - (q[:-1] + q[1:]) / 2 - h / 8 * (v[:-1] - v[1:])) / tol.position
    ev = np.abs(d["v_mid"] - (v[:-1] + v[1:]) / 2 - h / 8 * (a[:-1] - a[1:])) / tol.velocity
    return [_worst_interval(e, f"{d['name']} {k}_mid") for k, e in (("t", et), ("q", eq), ("v", ev))]


def _nan_aware(name: str, parts: list[tuple[float, str]], tol: float, unit: str, suffix: str) -> Check:
    bad = [p for p in parts if not np.isfinite(p[0])]
    if bad:
        return Check(name, _NAN, tol, unit, bad[0][1])
    return make_check(name, parts, tol, unit, f" ({suffix})")


def _bernstein(M: int, s: np.ndarray) -> np.ndarray:
    """(len(s), M+1) Bernstein basis of degree M (zeros for M < 0)."""
    if M < 0:
        return np.zeros((len(s), 1))
    k = np.arange(M + 1)[None, :]
    c = np.array([comb(M, i) for i in range(M + 1)], dtype=float)[None, :]
    s = s[:, None]
    return c * s**k * (1.0 - s) ** (M - k)


def bezier(coeffs: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Values and first two derivatives in ``s`` (len(s), n_out) of Bezier curves (n_out, M+1),
    as ``hzd::bezier`` (cpp/hzd/include/hzd/bezier.hpp)."""
    b = np.asarray(coeffs, float)
    M = b.shape[1] - 1
    s = np.asarray(s, float)
    val = _bernstein(M, s) @ b.T
    d1 = M * (_bernstein(M - 1, s) @ np.diff(b, axis=1).T) if M >= 1 else np.zeros_like(val)
    d2 = M * (M - 1) * (_bernstein(M - 2, s) @ np.diff(b, 2, axis=1).T) if M >= 2 else np.zeros_like(val)
    return val, d1, d2


def _output_residuals(d: dict, eps: float, t, Q, V, A) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(|output dynamics| / eps^2 per point, y, y') of one domain at points (t, Q, V, A)."""
    b, oj = d["bezier"], d["output_joints"]
    span = d["phase_max"] - d["phase_min"]
    if d["phase_type"] == "state":
        th, dth, ddth = Q[:, 0], V[:, 0], A[:, 0]
    else:
        th, dth, ddth = t, np.ones_like(t), np.zeros_like(t)
    s, ds, dds = (th - d["phase_min"]) / span, dth / span, ddth / span
    B, dB, ddB = bezier(b, s)
    j = NB + oj
    y = Q[:, j] - B
    dy = V[:, j] - dB * ds[:, None]
    ddy = A[:, j] - ddB * ds[:, None] ** 2 - dB * dds[:, None]
    return np.abs(ddy + 2 * eps * dy + eps**2 * y) / eps**2, y, dy


def check_outputs(g: Any, tol: Tolerances) -> list[Check]:
    """(i): the virtual constraints (Bezier outputs) against the trajectories."""
    eps = g.opts.get("output_gain")
    doms = [d for d in g.doms if d.get("bezier") is not None]
    if eps is None or len(doms) != len(g.doms) or float(eps) <= 0:
        why = "no Bezier outputs" if len(doms) != len(g.doms) else "no output_gain option"
        return [
            Check("virtual constraints (Bezier outputs)", _NAN, tol.outputs, "rad", why, applicable=False),
            Check("phase range = pelvis x", _NAN, tol.position, "m", why, applicable=False),
        ]
    eps = float(eps)
    parts, phase = [], []
    for d in g.doms:
        span = d["phase_max"] - d["phase_min"]
        if not np.isfinite(span) or span == 0.0:
            parts.append((_NAN, f"{d['name']}: empty phase range"))
            continue
        r, y, dy = _output_residuals(d, eps, d["t"], d["q"], d["v"], d["a"])
        k = int(np.argmax(r.max(axis=1)))
        parts.append((float(r.max()), f"{d['name']} node {k}"))
        parts.append((float(max(np.abs(y[0]).max(), np.abs(dy[0]).max() / eps)), f"{d['name']} start"))
        if d["has_mid"]:
            rm, _, _ = _output_residuals(d, eps, d["t_mid"], d["q_mid"], d["v_mid"], d["a_mid"])
            k = int(np.argmax(rm.max(axis=1)))
            parts.append((float(rm.max()), f"{d['name']} mid node {k}"))
        if d["phase_type"] == "state":
            phase.append(
                (float(max(abs(d["q"][0, 0] - d["phase_min"]), abs(d["q"][-1, 0] - d["phase_max"]))), d["name"])
            )
    return [
        _nan_aware("virtual constraints (Bezier outputs)", parts, tol.outputs, "rad", "/ output_gain^2"),
        optional_check("phase range = pelvis x", phase, tol.position, "m"),
    ]


def check_reference(g: Any, tol: Tolerances) -> list[Check]:
    """(j): the stored dense reference row of the cell against the one rebuilt from it."""
    ref = g.reference or {}
    fields = ("phase", *REFERENCE_FIELDS, "frequency")
    names = [f"reference/{k}" for k in (*fields, "valid")]
    if "phase" not in ref:
        return [Check(n, _NAN, tol.reference_rtol, "", "no stored reference", applicable=False) for n in names]
    n_s = int(np.asarray(ref["phase"]).shape[0])
    rebuilt = gait_reference(dict(zip(DOMAINS, g.doms)), g.spec, n_s, model_data=(g.model, g.data))
    out = []
    for k in fields:
        want = np.asarray(rebuilt[k], float)
        try:
            have = np.asarray(ref[k], float).reshape(want.shape)
        except (KeyError, ValueError):
            out.append(Check(f"reference/{k}", _NAN, tol.reference_rtol, "rel", "missing or of another shape"))
            continue
        err = np.abs(have - want) / (1.0 + np.abs(want))
        err = np.where(np.isfinite(err), err, np.inf)
        if err.ndim:
            i = int(np.argmax(err.reshape(n_s, -1).max(axis=1)))
            where = f"phase sample {i}"
        else:
            where = f"stored {float(have):.6g}, rebuilt {float(want):.6g}"
        out.append(Check(f"reference/{k}", float(err.max()), tol.reference_rtol, "rel", where))
    stored_valid, cell_valid = ref.get("valid"), g.valid
    if cell_valid is None or stored_valid is None:
        out.append(Check("reference/valid", _NAN, 0.5, "", "cell valid attribute absent", applicable=False))
    else:
        out.append(
            Check(
                "reference/valid",
                float(bool(stored_valid) != bool(cell_valid)),
                0.5,
                "",
                f"stored {bool(stored_valid)}, cell {bool(cell_valid)}",
            )
        )
    return out


#: The derived checks of :func:`gaitopt.verify.verify_gait`, after the physics ones.
DERIVED_CHECKS = (check_collocation, check_outputs, check_reference)


def check_grid(path: str | os.PathLike, tol: float = 1e-9) -> Check:
    """(k): ``/grid/vx``, ``/grid/vy`` at every cell's indices equal its ``vx``, ``vy``."""
    worst, where = 0.0, ""
    with h5py.File(path, "r") as f:
        gx = np.asarray(f["grid/vx"][()], float).reshape(-1)
        gy = np.asarray(f["grid/vy"][()], float).reshape(-1)
        for name, c in f["cells"].items():
            ix, iy = (int(x) for x in name.split("_"))
            if ix >= len(gx) or iy >= len(gy):
                return Check("grid = the cells' commands", _NAN, tol, "m/s", f"cell {name} outside the grid")
            e = max(abs(gx[ix] - float(c.attrs["vx"])), abs(gy[iy] - float(c.attrs["vy"])))
            if not np.isfinite(e) or e > worst:
                worst, where = (
                    (np.inf if not np.isfinite(e) else e),
                    (
                        f"cell {name}: grid ({gx[ix]:.6g}, {gy[iy]:.6g}), cell ({float(c.attrs['vx']):.6g}, "
                        f"{float(c.attrs['vy']):.6g})"
                    ),
                )
        if len(f["cells"]) != len(gx) * len(gy):
            return Check(
                "grid = the cells' commands",
                _NAN,
                tol,
                "m/s",
                f"{len(f['cells'])} cells for a {len(gx)} x {len(gy)} grid",
            )
    return Check("grid = the cells' commands", float(worst), tol, "m/s", where or "every cell")


def check_valid_flags(path: str | os.PathLike) -> Check:
    """(k): ``/reference/valid`` at every cell's indices (failed cells included: the RL side
    samples only valid ones) equals the cell's ``valid`` attribute."""
    name = "reference/valid = the cells' valid"
    with h5py.File(path, "r") as f:
        if "reference/valid" not in f:
            return Check(name, _NAN, 0.5, "", "no /reference/valid")
        flags = np.asarray(f["reference/valid"][()], bool)
        for cname, valid in cells_of(path, f):
            ix, iy = (int(x) for x in cname.split("_"))
            if flags.ndim != 2 or ix >= flags.shape[0] or iy >= flags.shape[1]:
                return Check(name, _NAN, 0.5, "", f"cell {cname} outside /reference/valid {flags.shape}")
            if bool(flags[ix, iy]) != valid:
                return Check(name, 1.0, 0.5, "", f"cell {cname}: stored {bool(flags[ix, iy])}, cell {valid}")
    return Check(name, 0.0, 0.5, "", "every cell")


def cells_of(path: str | os.PathLike, f: h5py.File | None = None) -> list[tuple[str, bool]]:
    """(cell group name, valid) of every cell of a gait file or library, in grid order."""
    if f is None:
        with h5py.File(path, "r") as f:
            return cells_of(path, f)
    items = [(k, bool(c.attrs.get("valid", c.attrs.get("status") == "ok"))) for k, c in f["cells"].items()]
    return sorted(items, key=lambda kv: tuple(int(x) for x in kv[0].split("_")))
