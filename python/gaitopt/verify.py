"""Independent re-check of a solved gait with numeric Pinocchio (no CasADi).

:func:`verify_gait` takes a gait file (:mod:`gaitopt.gaitfile`) or a gait dict
and recomputes, from q, v, a, u, wrench and the impact data alone:

(a) ``dynamics (nodes)``: ``rnea(q, v, a) - B u - J_st^T w`` at every node,
    J_st the (6, nv) LOCAL frame Jacobian of the stance sole, w the wrench
    (fx fy fz mx my mz, LOCAL).  rnea includes the rotor armature.  Worst
    component [N or N m]; tolerance ``dyn_rtol * m g``.
(b) ``dynamics (mid-points)``: the same at the interval mid-points: the stored
    Hermite-Simpson mid-point data if present, else (trapezoidal gaits) a cubic
    Hermite interpolation of (q, v) and a linear interpolation of a, u, w.  It
    measures discretisation error; tolerance ``mid_rtol * m g`` (looser).
(c) stance sole fixed: position / orientation drift from the first node, LOCAL
    6-D velocity ``J_st v`` (should be 0), and the stance sole on the ground
    (z = 0, flat) at the first node.
(d) impacts (the one ending each domain, at the NEW stance sole):
    ``M(q)(v+ - v-) = J_new^T impulse`` (M = crba, symmetrised, with armature),
    ``J_new v+ = 0``; continuity ``v- = v[-1]``, ``v+ = next domain v[0]``,
    ``q[-1] = next domain q[0]``; impulse in the friction pyramid.
(e) periodicity: (q, v+) after the second impact equals (q, v) at the start of
    domain0 up to the base x, y translation by the cycle displacement.  If
    ``options["symmetric"]`` is true or the cell attribute ``two_domain`` is
    false (a gait made of one domain and its mirror), also the half cycle: (q, v+) after the first impact equals the
    mirror of the start state (joints by ``spec.mirror``; base y, yaw and roll
    negated), again up to the base x, y translation.
(f) limits at nodes (and stored mid-points): joint position, velocity, torque
    ``|u| <= torque_limit``; the friction cone used by the optimizer, a
    4-sided pyramid in the sole LOCAL frame, ``|fx| <= mu fz`` and
    ``|fy| <= mu fz`` (``mu = options["mu"]``, default ``spec.friction``);
    ``fz >= options["min_normal_force"]`` (default 0); centre of pressure in
    the sole (sole frame at the centre of the sole's bottom face):
    ``|mx| <= half_width fz``, ``|my| <= half_length fz``; yaw torque
    ``|mz| <= options["yaw_friction"] * fz`` (yaw_friction in m) when that
    option exists; the soles' lateral separation ``side * (p_swing -
    p_stance) . y_stance >= options["foot_separation"]`` (y_stance the stance
    sole's y axis, side = +1 when the left foot swings) when that option
    exists; swing sole origin height ``>= 0`` at every node but the last,
    ``>= options["clearance"]`` at node ``(N-1)//2`` (integer division, as in
    the optimizer), and at touchdown (last node) at z = 0 and flat.  CoP
    bounds use ``options["sole_half_length"/"sole_half_width"]`` if present,
    else ``spec.sole_half_extents``.
(g) ``average base velocity``: cycle displacement of the base x, y / period
    equals the command (vx, vy).

Each check reports its worst value, the tolerance and pass/fail; limit checks
report the worst *violation* (negative = margin).
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import dataclass, field, fields, replace
from typing import Any, Mapping, Sequence

import numpy as np
import pinocchio

from gaitopt.gaitfile import DOMAINS, GaitFileError, check_array, read_gait
from gaitopt.pinmodel import NB, actuation_matrix, build_model, frame_id
from gaitopt.robot import RobotError, RobotSpec, load_robot

__all__ = ["Tolerances", "Check", "Report", "VerifyError", "verify_gait", "check_impact",
           "mirror_state", "main_verify"]

EXIT_OK, EXIT_VIOLATION, EXIT_BAD_INPUT = 0, 1, 2


class VerifyError(ValueError):
    """Bad input to the verifier (malformed gait, wrong robot); one-line message."""

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).split()))


@dataclass(frozen=True)
class Tolerances:
    """Tolerances of :func:`verify_gait` (SI units; ``*_rtol`` relative to m g)."""

    dyn_rtol: float = 1e-5  # node inverse dynamics, x m g [N]
    mid_rtol: float = 2e-2  # mid-point inverse dynamics (discretisation error), x m g
    position: float = 1e-5  # m: stance drift, ground contact, touchdown, periodicity of q
    angle: float = 1e-5  # rad
    velocity: float = 1e-4  # m/s, rad/s: J v, periodicity of v, continuity
    impulse_rtol: float = 1e-5  # impact momentum residual, x m (1 m/s) [N s]
    limit: float = 1e-6  # rad, rad/s, and relative to the torque limits
    force: float = 1e-3  # N, N m: friction, normal force, CoP, yaw torque
    height: float = 1e-5  # m: swing sole height and clearance
    command: float = 1e-4  # m/s: average base velocity vs command


@dataclass
class Check:
    """One verification result."""

    name: str
    value: float
    tol: float
    unit: str = ""
    where: str = ""
    applicable: bool = True  # False: skipped (e.g. its option is absent); counts as passed

    @property
    def passed(self) -> bool:
        if not self.applicable:
            return True
        return bool(np.isfinite(self.value) and self.value <= self.tol)


@dataclass
class Report:
    """All checks of one gait."""

    checks: list[Check] = field(default_factory=list)
    source: str = ""

    @property
    def ok(self) -> bool:
        return all(c.passed for c in self.checks)

    def failed(self) -> list[str]:
        """Names of the failed checks."""
        return [c.name for c in self.checks if not c.passed]

    def __getitem__(self, name: str) -> Check:
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(name)

    def names(self) -> list[str]:
        return [c.name for c in self.checks]

    def table(self) -> str:
        """Printable table: check, worst value, tolerance, unit, PASS/FAIL, where."""
        w = max([len(c.name) for c in self.checks] + [5])
        lines = [f"{'check':<{w}}  {'worst':>12}  {'tol':>10}  {'unit':<9} {'':4}  where",
                 "-" * (w + 50)]
        for c in self.checks:
            flag = "n/a" if not c.applicable else ("PASS" if c.passed else "FAIL")
            value = f"{'-':>12}" if not c.applicable else f"{c.value:>12.4g}"
            lines.append(f"{c.name:<{w}}  {value}  {c.tol:>10.3g}  {c.unit:<9} {flag:4}  {c.where}")
        n_fail = len(self.failed())
        lines.append(f"{len(self.checks) - n_fail}/{len(self.checks)} checks passed"
                     + (f"; FAILED: {', '.join(self.failed())}" if n_fail else ""))
        return "\n".join(lines)


# ------------------------------------------------------------------- helpers
def mirror_state(spec: RobotSpec, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mirror a full state about the x-z plane.

    Base y, yaw and roll (and their rates) change sign; joints by ``spec.mirror``.
    q, v: (nq,), (nv,) -> mirrored copies.
    """
    sign = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
    qm, vm = np.array(q, dtype=float), np.array(v, dtype=float)
    qm[:NB] *= sign
    vm[:NB] *= sign
    qm[NB:] = spec.mirror(q[NB:])
    vm[NB:] = spec.mirror(v[NB:])
    return qm, vm


def _sole_jacobian(model, data, q, fid) -> np.ndarray:
    return pinocchio.computeFrameJacobian(model, data, q, fid, pinocchio.ReferenceFrame.LOCAL)


def _dyn_residual(model, data, B, q, v, a, u, w, fid) -> np.ndarray:
    """(nv,) rnea(q, v, a) - B u - J^T w."""
    tau = pinocchio.rnea(model, data, q, v, a)
    J = _sole_jacobian(model, data, q, fid)
    return tau - B @ u - J.T @ w


def check_impact(model, data, q, v_minus, v_plus, impulse, fid) -> tuple[float, float]:
    """Residuals of the plastic impact map at the new stance sole ``fid``.

    Returns:
        (max |M (v+ - v-) - J^T impulse| [N s], max |J v+| [m/s, rad/s]), J the
        LOCAL (6, nv) Jacobian, M = crba (symmetrised, with armature).
    """
    M = pinocchio.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    J = _sole_jacobian(model, data, q, fid)
    r1 = M @ (np.asarray(v_plus) - np.asarray(v_minus)) - J.T @ np.asarray(impulse)
    r2 = J @ np.asarray(v_plus)
    return float(np.max(np.abs(r1))), float(np.max(np.abs(r2)))


def _hermite_mid(t, q, v):
    """Cubic Hermite value of (q, v) at interval mid-points: (N-1, nq) each."""
    h = np.diff(t)[:, None]
    qm = 0.5 * (q[:-1] + q[1:]) + h / 8.0 * (v[:-1] - v[1:])
    vm = 1.5 * (q[1:] - q[:-1]) / h - 0.25 * (v[:-1] + v[1:])
    return qm, vm


def _worst(values: np.ndarray, label: str) -> tuple[float, str]:
    """Max of a (N, ...) array and 'label node k' of where it occurs."""
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return -np.inf, ""
    flat = values.reshape(values.shape[0], -1).max(axis=1)
    k = int(np.argmax(flat))
    return float(flat[k]), f"{label} node {k}"


def _merge(parts: Sequence[tuple[float, str]]) -> tuple[float, str]:
    best = max(parts, key=lambda p: p[0])
    return best


def _as_array(dom: Mapping, key: str, shape: tuple, where: str) -> np.ndarray:
    # Non-finite values are not bad input here: the checks report them as failures.
    return check_array(dom, key, shape, where, error=VerifyError, finite=False)


def _load_domains(gait: Mapping, nq: int, n: int) -> list[dict]:
    doms = []
    for name in DOMAINS:
        dom = gait.get(name)
        if not isinstance(dom, Mapping):
            raise VerifyError(f"gait: missing domain '{name}'")
        t = np.asarray(dom.get("t", []), dtype=float).reshape(-1)
        N = t.shape[0]
        if N < 2 or np.any(np.diff(t) <= 0):
            raise VerifyError(f"{name}.t: need >= 2 strictly increasing times")
        d = {"t": t, "name": name}
        for k, wdt in (("q", nq), ("v", nq), ("a", nq), ("u", n), ("wrench", 6)):
            d[k] = _as_array(dom, k, (N, wdt), name)
        d["has_mid"] = all(k in dom and dom[k] is not None
                           for k in ("t_mid", "q_mid", "v_mid", "a_mid", "u_mid", "wrench_mid"))
        if d["has_mid"]:
            d["t_mid"] = _as_array(dom, "t_mid", (N - 1,), name)
            for k, wdt in (("q", nq), ("v", nq), ("a", nq), ("u", n), ("wrench", 6)):
                d[k + "_mid"] = _as_array(dom, k + "_mid", (N - 1, wdt), name)
        imp = dom.get("impact")
        if not isinstance(imp, Mapping):
            raise VerifyError(f"{name}: missing 'impact'")
        d["impact"] = {k: _as_array(imp, k, s, f"{name}.impact")
                       for k, s in (("v_minus", (nq,)), ("v_plus", (nq,)), ("impulse", (6,)))}
        d["stance"] = str(dom.get("stance", "right" if name == "domain0" else "left"))
        if d["stance"] not in ("left", "right"):
            raise VerifyError(f"{name}.stance: expected 'left' or 'right'")
        doms.append(d)
    if doms[0]["stance"] == doms[1]["stance"]:
        raise VerifyError("domain0 and domain1 have the same stance foot")
    return doms


def _truthy(x: Any) -> bool:
    if isinstance(x, (bytes, str)):
        x = x.decode() if isinstance(x, bytes) else x
        return x.strip().lower() in ("1", "true", "yes", "on")
    return bool(x)


# -------------------------------------------------------------------- verify
def verify_gait(gait: str | os.PathLike | Mapping, spec: RobotSpec | None = None,
                tol: Tolerances | None = None, **overrides: float) -> Report:
    """Re-check a gait independently of the optimizer (see the module docstring).

    Args:
        gait: a gait file path or a gait dict (:mod:`gaitopt.gaitfile` layout;
            ``options`` inside the dict, may be absent).
        spec: the robot; default: the bundled robot.  A gait file made for
            another robot model (``robot_hash``) is refused.
        tol: tolerances; keyword ``overrides`` replace single fields.
    Returns:
        :class:`Report`.
    Raises:
        VerifyError: unreadable / malformed input (one line).
    """
    tol = replace(tol or Tolerances(), **overrides)
    source = ""
    if spec is None:
        try:
            spec = load_robot()
        except RobotError as exc:
            raise VerifyError(str(exc)) from None
    if not isinstance(gait, Mapping):
        source = os.fspath(gait)
        try:
            gait = read_gait(source, spec=spec)
        except GaitFileError as exc:
            raise VerifyError(str(exc)) from None
    file_hash = (gait.get("attrs") or {}).get("robot_hash")
    if file_hash and file_hash != spec.model_hash:
        raise VerifyError(f"gait was made for robot model hash {file_hash[:16]}..., the robot in "
                          f"use has {spec.model_hash[:16]}...")
    names = gait.get("joint_names")
    if names is not None and tuple(names) != tuple(spec.joint_names):
        raise VerifyError("gait joint_names differ from the robot's joint order")
    model, data = build_model(spec)
    nq, n = model.nq, spec.nu
    doms = _load_domains(gait, nq, n)
    opts = dict(gait.get("options") or {})
    try:
        vx, vy = float(gait["vx"]), float(gait["vy"])
    except (KeyError, TypeError, ValueError):
        raise VerifyError("gait: missing numeric command 'vx'/'vy'") from None

    B = actuation_matrix(model)
    mg = spec.total_mass * 9.81
    sole = {"left": frame_id(model, spec.sole_frames[0]), "right": frame_id(model, spec.sole_frames[1])}
    hl = float(opts.get("sole_half_length", spec.sole_half_extents[0]))
    hw = float(opts.get("sole_half_width", spec.sole_half_extents[1]))
    mu = float(opts.get("mu", spec.friction))
    fmin = float(opts.get("min_normal_force", 0.0))
    checks: list[Check] = []

    # (a), (b) inverse dynamics ------------------------------------------------
    node_parts, mid_parts, mid_kind = [], [], set()
    for d in doms:
        fid = sole[d["stance"]]
        r = np.array([_dyn_residual(model, data, B, d["q"][k], d["v"][k], d["a"][k], d["u"][k],
                                    d["wrench"][k], fid) for k in range(len(d["t"]))])
        node_parts.append(_worst(np.abs(r), d["name"]))
        if d["has_mid"]:
            qm, vm, am, um, wm = (d[k + "_mid"] for k in ("q", "v", "a", "u", "wrench"))
            mid_kind.add("stored")
        else:
            qm, vm = _hermite_mid(d["t"], d["q"], d["v"])
            am, um, wm = (0.5 * (d[k][:-1] + d[k][1:]) for k in ("a", "u", "wrench"))
            mid_kind.add("interpolated")
        r = np.array([_dyn_residual(model, data, B, qm[k], vm[k], am[k], um[k], wm[k], fid)
                      for k in range(qm.shape[0])])
        mid_parts.append(_worst(np.abs(r), d["name"] + " mid"))
    checks.append(Check("dynamics (nodes)", *_merge(node_parts)[:1], tol.dyn_rtol * mg, "N, N m",
                        _merge(node_parts)[1]))
    v_, w_ = _merge(mid_parts)
    checks.append(Check("dynamics (mid-points)", v_, tol.mid_rtol * mg, "N, N m",
                        f"{w_} ({'/'.join(sorted(mid_kind))})"))

    # (c) stance sole fixed -----------------------------------------------------
    pos_p, ang_p, vel_p, gnd_p = [], [], [], []
    for d in doms:
        fid = sole[d["stance"]]
        P, R, JV = [], [], []
        for k in range(len(d["t"])):
            pinocchio.framesForwardKinematics(model, data, d["q"][k])
            P.append(data.oMf[fid].translation.copy())
            R.append(data.oMf[fid].rotation.copy())
            JV.append(_sole_jacobian(model, data, d["q"][k], fid) @ d["v"][k])
        P, JV = np.array(P), np.array(JV)
        pos_p.append(_worst(np.linalg.norm(P - P[0], axis=1), d["name"]))
        ang_p.append(_worst(np.array([np.linalg.norm(pinocchio.log3(R[0].T @ Rk)) for Rk in R]),
                            d["name"]))
        vel_p.append(_worst(np.abs(JV), d["name"]))
        tilt = np.arccos(np.clip(R[0][2, 2], -1.0, 1.0))
        gnd_p.append((max(abs(P[0][2]), tilt), f"{d['name']} node 0"))
    checks.append(Check("stance position drift", *_merge(pos_p)[:1], tol.position, "m", _merge(pos_p)[1]))
    checks.append(Check("stance orientation drift", *_merge(ang_p)[:1], tol.angle, "rad", _merge(ang_p)[1]))
    checks.append(Check("stance velocity J v", *_merge(vel_p)[:1], tol.velocity, "m/s,rad/s", _merge(vel_p)[1]))
    checks.append(Check("stance sole on ground", *_merge(gnd_p)[:1], max(tol.position, tol.angle),
                        "m, rad", _merge(gnd_p)[1]))

    # (d) impacts ----------------------------------------------------------------
    mom_p, jv_p, cont_p, cone_p = [], [], [], []
    for i, d in enumerate(doms):
        nxt = doms[(i + 1) % 2]
        imp = d["impact"]
        q_imp = d["q"][-1]
        r1, r2 = check_impact(model, data, q_imp, imp["v_minus"], imp["v_plus"], imp["impulse"],
                              sole[nxt["stance"]])
        where = f"impact ending {d['name']}"
        mom_p.append((r1, where))
        jv_p.append((r2, where))
        c = [np.max(np.abs(imp["v_minus"] - d["v"][-1]))]
        if i == 0:  # the next domain's start follows the first impact
            c.append(np.max(np.abs(imp["v_plus"] - nxt["v"][0])))
            qcont = (float(np.max(np.abs(q_imp - nxt["q"][0]))), where)
        cont_p.append((float(max(c)), where))
        lam = imp["impulse"]
        cone_p.append((float(max(abs(lam[0]) - mu * lam[2], abs(lam[1]) - mu * lam[2], -lam[2])), where))
    checks.append(Check("impact momentum M dv = J^T L", *_merge(mom_p)[:1], tol.impulse_rtol * spec.total_mass,
                        "N s", _merge(mom_p)[1]))
    checks.append(Check("impact post velocity J v+", *_merge(jv_p)[:1], tol.velocity, "m/s,rad/s",
                        _merge(jv_p)[1]))
    checks.append(Check("impact continuity v-, v+", *_merge(cont_p)[:1], tol.velocity, "m/s,rad/s",
                        _merge(cont_p)[1]))
    checks.append(Check("impact continuity q", qcont[0], tol.position, "m, rad", qcont[1]))
    checks.append(Check("impact impulse friction cone", *_merge(cone_p)[:1], tol.force * 1e-2, "N s",
                        _merge(cone_p)[1]))

    # (e) periodicity ------------------------------------------------------------
    q0, v0 = doms[0]["q"][0], doms[0]["v"][0]
    q_end, v_end = doms[1]["q"][-1], doms[1]["impact"]["v_plus"]
    disp = q_end[:2] - q0[:2]
    dq = q_end - q0
    dq[:2] -= disp
    checks.append(Check("periodicity q", float(np.max(np.abs(dq))), tol.position, "m, rad",
                        f"coordinate {int(np.argmax(np.abs(dq)))}"))
    dv = v_end - v0
    checks.append(Check("periodicity v", float(np.max(np.abs(dv))), tol.velocity, "m/s,rad/s",
                        f"coordinate {int(np.argmax(np.abs(dv)))}"))
    if _truthy(opts.get("symmetric", False)) or ("two_domain" in gait and not _truthy(gait["two_domain"])):
        qm, vm = mirror_state(spec, q0, v0)
        q_h, v_h = doms[0]["q"][-1], doms[0]["impact"]["v_plus"]
        eq = q_h - qm
        eq[:2] = 0.0
        checks.append(Check("half-cycle mirror q", float(np.max(np.abs(eq))), tol.position, "m, rad",
                            f"coordinate {int(np.argmax(np.abs(eq)))}"))
        ev = v_h - vm
        checks.append(Check("half-cycle mirror v", float(np.max(np.abs(ev))), tol.velocity, "m/s,rad/s",
                            f"coordinate {int(np.argmax(np.abs(ev)))}"))

    # (f) limits -------------------------------------------------------------------
    lim = {k: [] for k in ("q", "v", "u", "fric", "fz", "cop", "yaw", "sep", "swing", "clear", "touch")}
    q_lo, q_hi = np.asarray(spec.q_min), np.asarray(spec.q_max)
    vmax, tmax = np.asarray(spec.v_max), np.asarray(spec.torque_limit)
    yaw_coef = opts.get("yaw_friction")
    separation = opts.get("foot_separation")
    clearance = opts.get("clearance")
    for d in doms:
        sets = [("", d["q"], d["v"], d["u"], d["wrench"])]
        if d["has_mid"]:
            sets.append((" mid", d["q_mid"], d["v_mid"], d["u_mid"], d["wrench_mid"]))
        for tag, Q, V, U, W in sets:
            lab = d["name"] + tag
            lim["q"].append(_worst(np.maximum(Q[:, NB:] - q_hi, q_lo - Q[:, NB:]), lab))
            lim["v"].append(_worst(np.abs(V[:, NB:]) - vmax, lab))
            lim["u"].append(_worst((np.abs(U) - tmax) / tmax, lab))
            fx, fy, fz, mx, my, mz = W.T
            lim["fric"].append(_worst(np.maximum(np.abs(fx), np.abs(fy)) - mu * fz, lab))
            lim["fz"].append(_worst(fmin - fz, lab))
            lim["cop"].append(_worst(np.maximum(np.abs(mx) - hw * fz, np.abs(my) - hl * fz), lab))
            if yaw_coef is not None:
                lim["yaw"].append(_worst(np.abs(mz) - float(yaw_coef) * fz, lab))
        # swing sole
        swing = "left" if d["stance"] == "right" else "right"
        fid, fst = sole[swing], sole[d["stance"]]
        side = 1.0 if swing == "left" else -1.0
        N = len(d["t"])
        z, sep = np.empty(N), np.empty(N)
        for k in range(N):
            pinocchio.framesForwardKinematics(model, data, d["q"][k])
            z[k] = data.oMf[fid].translation[2]
            sep[k] = side * (data.oMf[fid].translation - data.oMf[fst].translation) @ data.oMf[fst].rotation[:, 1]
        lim["swing"].append(_worst(-z[:-1], d["name"]))
        if separation is not None:
            lim["sep"].append(_worst(float(separation) - sep, d["name"]))
        if clearance is not None:
            k = (N - 1) // 2
            lim["clear"].append((float(clearance) - z[k], f"{d['name']} node {k}"))
        pinocchio.framesForwardKinematics(model, data, d["q"][-1])
        M = data.oMf[fid]
        tilt = np.arccos(np.clip(M.rotation[2, 2], -1.0, 1.0))
        lim["touch"].append((max(abs(M.translation[2]), tilt), f"{d['name']} last node"))

    def add(key, name, tolv, unit):
        if lim[key]:
            v_, w_ = _merge(lim[key])
            checks.append(Check(name, v_, tolv, unit, w_))
        else:
            checks.append(Check(name, float("nan"), tolv, unit, "option absent", applicable=False))

    add("q", "joint position limits", tol.limit, "rad")
    add("v", "joint velocity limits", tol.limit, "rad/s")
    add("u", "torque limits", tol.limit, "x limit")
    add("fric", f"friction pyramid (mu={mu:g})", tol.force, "N")
    add("fz", f"normal force >= {fmin:g}", tol.force, "N")
    add("cop", "CoP inside the sole", tol.force, "N m")
    add("yaw", "yaw friction torque", tol.force, "N m")
    add("sep", "foot separation", tol.height, "m")
    add("swing", "swing sole height >= 0", tol.height, "m")
    add("clear", "swing clearance at mid-step", tol.height, "m")
    add("touch", "touchdown flat at z=0", max(tol.position, tol.angle), "m, rad")

    # (g) average velocity --------------------------------------------------------------
    period = sum(float(d["t"][-1] - d["t"][0]) for d in doms)
    vel = disp / period
    err = np.abs(vel - np.array([vx, vy]))
    checks.append(Check("average base velocity", float(err.max()), tol.command, "m/s",
                        f"({vel[0]:.4g}, {vel[1]:.4g}) vs command ({vx:.4g}, {vy:.4g})"))
    return Report(checks=checks, source=source)


# ------------------------------------------------------------------------- CLI
class _Parser(argparse.ArgumentParser):
    def error(self, message: str):
        raise VerifyError(message)


def main_verify(argv: Sequence[str] | None = None) -> int:
    """``gaitopt verify GAIT.h5 [--robot DIR] [--TOL VALUE ...]``.

    Prints the check table.  Returns 0 if every check passes, 1 on a
    violation, 2 on bad input (missing / corrupt file, wrong robot, bad
    arguments), with a one-line ``gaitopt verify: error: ...`` on stderr.
    """
    p = _Parser(prog="gaitopt verify", description="Re-check a solved gait with numeric Pinocchio.")
    p.add_argument("gait", help="gait file (.h5) written by gaitopt")
    p.add_argument("--robot", default=None, help="robot directory (default: bundled humanoid23)")
    for f in fields(Tolerances):
        p.add_argument(f"--{f.name.replace('_', '-')}", dest=f.name, type=float, default=None,
                       help=f"tolerance {f.name} (default {f.default})")
    try:
        args = p.parse_args(list(sys.argv[1:] if argv is None else argv))
        spec = load_robot(args.robot)
        over = {f.name: getattr(args, f.name) for f in fields(Tolerances) if getattr(args, f.name) is not None}
        report = verify_gait(args.gait, spec, **over)
    except (VerifyError, RobotError, GaitFileError) as exc:
        print(f"gaitopt verify: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SystemExit as exc:  # --help
        return int(exc.code or 0)
    print(f"gait {args.gait}")
    print(report.table())
    return EXIT_OK if report.ok else EXIT_VIOLATION


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main_verify())
