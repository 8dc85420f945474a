"""Independent re-check of a solved gait with numeric Pinocchio (no CasADi).

:func:`verify_gait` takes a gait file (:mod:`gaitopt.gaits`) or a gait dict and runs the
check functions of :data:`CHECKS` (each returns its :class:`Check` list), which recompute, from q, v, a, u, wrench
and the impact data alone:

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
    mirror of the start state (:func:`gaitopt.robot.mirror.mirror_state`), again up to the base x, y translation.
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

(h)-(k) the derived data, :mod:`gaitopt.verify_derived`: collocation defects between the
    nodes, the virtual constraints (Bezier coefficients against the trajectories they
    generate), the stored ``/reference`` row rebuilt from the cell, and (a file) the grid
    against the cells' commands and ``/reference/valid`` against the cells' ``valid``.  A
    file also has its content hash checked (:mod:`gaitopt.gaits.content`; n/a for a legacy
    file without one).  A library is checked cell by cell (``gaitopt verify LIB.h5``, or
    ``--cell IX_IY``).

Each check reports its worst value, the tolerance and pass/fail; limit checks
report the worst *violation* (negative = margin).
"""

from __future__ import annotations

import argparse
import os
from dataclasses import dataclass, field, fields, replace
from typing import Any, Mapping

import numpy as np
import pinocchio

from gaitopt.gaits.content import CONTENT_HASH, check_content, seal_file
from gaitopt.gaits.reader import read_gait
from gaitopt.gaits.schema import DOMAINS, GaitFileError, attr_bool, check_array
from gaitopt.integrity import IntegrityError
from gaitopt.robot.errors import RobotError
from gaitopt.robot.mirror import mirror_state
from gaitopt.robot.pinmodel import NB, actuation_matrix, build_model, frame_id
from gaitopt.robot.spec import RobotSpec, load_robot
from gaitopt.verify_derived import DERIVED_CHECKS, cells_of, check_grid, check_valid_flags
from gaitopt.verify_types import Check, Report, Tolerances
from gaitopt.verify_types import make_check as _check
from gaitopt.verify_types import optional_check as _optional
from gaitopt.verify_types import worst as _worst

__all__ = [
    "Tolerances",
    "Check",
    "Report",
    "VerifyError",
    "GaitData",
    "CHECKS",
    "load_gait_data",
    "verify_gait",
    "check_impact",
    "check_dynamics",
    "check_stance",
    "check_impacts",
    "check_periodicity",
    "check_joint_limits",
    "check_contact_wrench",
    "check_swing",
    "check_velocity",
    "add_arguments",
    "run",
]

EXIT_OK, EXIT_VIOLATION = 0, 1


class VerifyError(ValueError):
    """Bad input to the verifier (malformed gait, wrong robot); one-line message."""

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).split()))


# ------------------------------------------------------------------- helpers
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


def _as_array(dom: Mapping, key: str, shape: tuple, where: str) -> np.ndarray:
    # Non-finite values are not bad input here: the checks report them as failures.
    return check_array(dom, key, shape, where, error=VerifyError, finite=False)


def _load_outputs(dom: Mapping, d: dict, name: str, n: int) -> None:
    """The virtual-constraint data of a domain, if stored: ``bezier`` (n_out, M+1),
    ``output_joints``, ``phase_type``, ``phase_min``, ``phase_max`` (else ``bezier`` None)."""
    d["bezier"] = None
    if dom.get("bezier") is None:
        return
    b = np.asarray(dom["bezier"], dtype=float)
    if b.ndim != 2 or b.shape[1] < 2:
        raise VerifyError(f"{name}.bezier: expected an (n_out, M+1) array, got shape {b.shape}")
    oj = np.asarray(dom.get("output_joints", np.arange(b.shape[0])))
    if oj.shape != (b.shape[0],) or not np.issubdtype(oj.dtype, np.integer) or np.any(oj < 0) or np.any(oj >= n):
        raise VerifyError(f"{name}.output_joints: expected {b.shape[0]} joint indices in [0, {n})")
    d["bezier"], d["output_joints"] = b, oj.astype(np.int64)
    d["phase_type"] = str(dom.get("phase_type", "time"))
    try:
        d["phase_min"], d["phase_max"] = float(dom.get("phase_min", 0.0)), float(dom.get("phase_max", 1.0))
    except (TypeError, ValueError):
        raise VerifyError(f"{name}: phase_min / phase_max are not numbers") from None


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
        d["has_mid"] = all(
            k in dom and dom[k] is not None for k in ("t_mid", "q_mid", "v_mid", "a_mid", "u_mid", "wrench_mid")
        )
        if d["has_mid"]:
            d["t_mid"] = _as_array(dom, "t_mid", (N - 1,), name)
            for k, wdt in (("q", nq), ("v", nq), ("a", nq), ("u", n), ("wrench", 6)):
                d[k + "_mid"] = _as_array(dom, k + "_mid", (N - 1, wdt), name)
        imp = dom.get("impact")
        if not isinstance(imp, Mapping):
            raise VerifyError(f"{name}: missing 'impact'")
        d["impact"] = {
            k: _as_array(imp, k, s, f"{name}.impact")
            for k, s in (("v_minus", (nq,)), ("v_plus", (nq,)), ("impulse", (6,)))
        }
        d["stance"] = str(dom.get("stance", "right" if name == "domain0" else "left"))
        if d["stance"] not in ("left", "right"):
            raise VerifyError(f"{name}.stance: expected 'left' or 'right'")
        _load_outputs(dom, d, name, n)
        doms.append(d)
    if doms[0]["stance"] == doms[1]["stance"]:
        raise VerifyError("domain0 and domain1 have the same stance foot")
    return doms


# -------------------------------------------------------------------- checks
@dataclass
class GaitData:
    """What every check reads: the robot, its Pinocchio model, the validated domains, options."""

    spec: RobotSpec
    model: Any
    data: Any
    doms: list[dict]
    opts: dict
    vx: float
    vy: float
    two_domain: Any = None  # the cell attribute, if the gait has one
    reference: dict | None = None  # the cell's stored /reference row (a gait read from a file)
    valid: Any = None  # the cell attribute, if the gait has one
    B: np.ndarray = field(init=False)
    mg: float = field(init=False)
    sole: dict = field(init=False)
    mu: float = field(init=False)
    fmin: float = field(init=False)
    hl: float = field(init=False)
    hw: float = field(init=False)

    def __post_init__(self) -> None:
        self.B = actuation_matrix(self.model)
        self.mg = self.spec.total_mass * 9.81
        self.sole = {
            "left": frame_id(self.model, self.spec.sole_frames[0]),
            "right": frame_id(self.model, self.spec.sole_frames[1]),
        }
        self.hl = float(self.opts.get("sole_half_length", self.spec.sole_half_extents[0]))
        self.hw = float(self.opts.get("sole_half_width", self.spec.sole_half_extents[1]))
        self.mu = float(self.opts.get("mu", self.spec.friction))
        self.fmin = float(self.opts.get("min_normal_force", 0.0))


def check_dynamics(g: GaitData, tol: Tolerances) -> list[Check]:
    """(a), (b): inverse dynamics at the nodes and at the interval mid-points."""
    node_parts, mid_parts, mid_kind = [], [], set()
    for d in g.doms:
        fid = g.sole[d["stance"]]
        r = np.array(
            [
                _dyn_residual(g.model, g.data, g.B, d["q"][k], d["v"][k], d["a"][k], d["u"][k], d["wrench"][k], fid)
                for k in range(len(d["t"]))
            ]
        )
        node_parts.append(_worst(np.abs(r), d["name"]))
        if d["has_mid"]:
            qm, vm, am, um, wm = (d[k + "_mid"] for k in ("q", "v", "a", "u", "wrench"))
            mid_kind.add("stored")
        else:
            qm, vm = _hermite_mid(d["t"], d["q"], d["v"])
            am, um, wm = (0.5 * (d[k][:-1] + d[k][1:]) for k in ("a", "u", "wrench"))
            mid_kind.add("interpolated")
        r = np.array(
            [_dyn_residual(g.model, g.data, g.B, qm[k], vm[k], am[k], um[k], wm[k], fid) for k in range(qm.shape[0])]
        )
        mid_parts.append(_worst(np.abs(r), d["name"] + " mid"))
    return [
        _check("dynamics (nodes)", node_parts, tol.dyn_rtol * g.mg, "N, N m"),
        _check("dynamics (mid-points)", mid_parts, tol.mid_rtol * g.mg, "N, N m", f" ({'/'.join(sorted(mid_kind))})"),
    ]


def check_stance(g: GaitData, tol: Tolerances) -> list[Check]:
    """(c): the stance sole fixed (position, orientation, J v) and on the ground."""
    pos_p, ang_p, vel_p, gnd_p = [], [], [], []
    for d in g.doms:
        fid = g.sole[d["stance"]]
        P, R, JV = [], [], []
        for k in range(len(d["t"])):
            pinocchio.framesForwardKinematics(g.model, g.data, d["q"][k])
            P.append(g.data.oMf[fid].translation.copy())
            R.append(g.data.oMf[fid].rotation.copy())
            JV.append(_sole_jacobian(g.model, g.data, d["q"][k], fid) @ d["v"][k])
        P, JV = np.array(P), np.array(JV)
        pos_p.append(_worst(np.linalg.norm(P - P[0], axis=1), d["name"]))
        ang_p.append(_worst(np.array([np.linalg.norm(pinocchio.log3(R[0].T @ Rk)) for Rk in R]), d["name"]))
        vel_p.append(_worst(np.abs(JV), d["name"]))
        tilt = np.arccos(np.clip(R[0][2, 2], -1.0, 1.0))
        gnd_p.append((max(abs(P[0][2]), tilt), f"{d['name']} node 0"))
    return [
        _check("stance position drift", pos_p, tol.position, "m"),
        _check("stance orientation drift", ang_p, tol.angle, "rad"),
        _check("stance velocity J v", vel_p, tol.velocity, "m/s,rad/s"),
        _check("stance sole on ground", gnd_p, max(tol.position, tol.angle), "m, rad"),
    ]


def check_impacts(g: GaitData, tol: Tolerances) -> list[Check]:
    """(d): the impact map, continuity across it, and the impulse in the friction pyramid."""
    mom_p, jv_p, cont_p, cone_p = [], [], [], []
    qcont = (float("nan"), "")
    for i, d in enumerate(g.doms):
        nxt = g.doms[(i + 1) % 2]
        imp = d["impact"]
        q_imp = d["q"][-1]
        r1, r2 = check_impact(
            g.model, g.data, q_imp, imp["v_minus"], imp["v_plus"], imp["impulse"], g.sole[nxt["stance"]]
        )
        where = f"impact ending {d['name']}"
        mom_p.append((r1, where))
        jv_p.append((r2, where))
        c = [np.max(np.abs(imp["v_minus"] - d["v"][-1]))]
        if i == 0:  # the next domain's start follows the first impact
            c.append(np.max(np.abs(imp["v_plus"] - nxt["v"][0])))
            qcont = (float(np.max(np.abs(q_imp - nxt["q"][0]))), where)
        cont_p.append((float(max(c)), where))
        lam = imp["impulse"]
        cone_p.append((float(max(abs(lam[0]) - g.mu * lam[2], abs(lam[1]) - g.mu * lam[2], -lam[2])), where))
    return [
        _check("impact momentum M dv = J^T L", mom_p, tol.impulse_rtol * g.spec.total_mass, "N s"),
        _check("impact post velocity J v+", jv_p, tol.velocity, "m/s,rad/s"),
        _check("impact continuity v-, v+", cont_p, tol.velocity, "m/s,rad/s"),
        Check("impact continuity q", qcont[0], tol.position, "m, rad", qcont[1]),
        _check("impact impulse friction cone", cone_p, tol.force * 1e-2, "N s"),
    ]


def _coordinate_check(name: str, err: np.ndarray, tol: float, unit: str) -> Check:
    return Check(name, float(np.max(np.abs(err))), tol, unit, f"coordinate {int(np.argmax(np.abs(err)))}")


def check_periodicity(g: GaitData, tol: Tolerances) -> list[Check]:
    """(e): the cycle closes up to the base x, y displacement; a one-domain gait's half cycle
    is the mirror of its start."""
    q0, v0 = g.doms[0]["q"][0], g.doms[0]["v"][0]
    q_end, v_end = g.doms[1]["q"][-1], g.doms[1]["impact"]["v_plus"]
    dq = q_end - q0
    dq[:2] = 0.0
    out = [
        _coordinate_check("periodicity q", dq, tol.position, "m, rad"),
        _coordinate_check("periodicity v", v_end - v0, tol.velocity, "m/s,rad/s"),
    ]
    if attr_bool(g.opts.get("symmetric", False)) or (g.two_domain is not None and not attr_bool(g.two_domain)):
        qm, vm = mirror_state(g.spec, q0, v0)
        eq = g.doms[0]["q"][-1] - qm
        eq[:2] = 0.0
        out += [
            _coordinate_check("half-cycle mirror q", eq, tol.position, "m, rad"),
            _coordinate_check("half-cycle mirror v", g.doms[0]["impact"]["v_plus"] - vm, tol.velocity, "m/s,rad/s"),
        ]
    return out


def _node_sets(d: dict):
    """(label, Q, V, U, W) of the nodes and, if stored, the mid-points of a domain."""
    sets = [(d["name"], d["q"], d["v"], d["u"], d["wrench"])]
    if d["has_mid"]:
        sets.append((d["name"] + " mid", d["q_mid"], d["v_mid"], d["u_mid"], d["wrench_mid"]))
    return sets


def check_joint_limits(g: GaitData, tol: Tolerances) -> list[Check]:
    """(f): joint position, velocity and torque limits at the nodes (and stored mid-points)."""
    q_lo, q_hi = np.asarray(g.spec.q_min), np.asarray(g.spec.q_max)
    vmax, tmax = np.asarray(g.spec.v_max), np.asarray(g.spec.torque_limit)
    qs, vs, us = [], [], []
    for d in g.doms:
        for lab, Q, V, U, _ in _node_sets(d):
            qs.append(_worst(np.maximum(Q[:, NB:] - q_hi, q_lo - Q[:, NB:]), lab))
            vs.append(_worst(np.abs(V[:, NB:]) - vmax, lab))
            us.append(_worst((np.abs(U) - tmax) / tmax, lab))
    return [
        _check("joint position limits", qs, tol.limit, "rad"),
        _check("joint velocity limits", vs, tol.limit, "rad/s"),
        _check("torque limits", us, tol.limit, "x limit"),
    ]


def check_contact_wrench(g: GaitData, tol: Tolerances) -> list[Check]:
    """(f): friction pyramid, normal force, centre of pressure, yaw friction torque."""
    yaw_coef = g.opts.get("yaw_friction")
    fric, fz_, cop, yaw = [], [], [], []
    for d in g.doms:
        for lab, _, _, _, W in _node_sets(d):
            fx, fy, fz, mx, my, mz = W.T
            fric.append(_worst(np.maximum(np.abs(fx), np.abs(fy)) - g.mu * fz, lab))
            fz_.append(_worst(g.fmin - fz, lab))
            cop.append(_worst(np.maximum(np.abs(mx) - g.hw * fz, np.abs(my) - g.hl * fz), lab))
            if yaw_coef is not None:
                yaw.append(_worst(np.abs(mz) - float(yaw_coef) * fz, lab))
    return [
        _check(f"friction pyramid (mu={g.mu:g})", fric, tol.force, "N"),
        _check(f"normal force >= {g.fmin:g}", fz_, tol.force, "N"),
        _check("CoP inside the sole", cop, tol.force, "N m"),
        _optional("yaw friction torque", yaw, tol.force, "N m"),
    ]


def check_swing(g: GaitData, tol: Tolerances) -> list[Check]:
    """(f): foot separation, swing sole height and clearance, flat touchdown at z = 0."""
    separation, clearance = g.opts.get("foot_separation"), g.opts.get("clearance")
    sep_p, swing_p, clear_p, touch_p = [], [], [], []
    for d in g.doms:
        swing = "left" if d["stance"] == "right" else "right"
        fid, fst = g.sole[swing], g.sole[d["stance"]]
        side = 1.0 if swing == "left" else -1.0
        N = len(d["t"])
        z, sep = np.empty(N), np.empty(N)
        for k in range(N):
            pinocchio.framesForwardKinematics(g.model, g.data, d["q"][k])
            z[k] = g.data.oMf[fid].translation[2]
            sep[k] = side * (g.data.oMf[fid].translation - g.data.oMf[fst].translation) @ g.data.oMf[fst].rotation[:, 1]
        swing_p.append(_worst(-z[:-1], d["name"]))
        if separation is not None:
            sep_p.append(_worst(float(separation) - sep, d["name"]))
        if clearance is not None:
            k = (N - 1) // 2
            clear_p.append((float(clearance) - z[k], f"{d['name']} node {k}"))
        pinocchio.framesForwardKinematics(g.model, g.data, d["q"][-1])
        M = g.data.oMf[fid]
        tilt = np.arccos(np.clip(M.rotation[2, 2], -1.0, 1.0))
        touch_p.append((max(abs(M.translation[2]), tilt), f"{d['name']} last node"))
    return [
        _optional("foot separation", sep_p, tol.height, "m"),
        _check("swing sole height >= 0", swing_p, tol.height, "m"),
        _optional("swing clearance at mid-step", clear_p, tol.height, "m"),
        _check("touchdown flat at z=0", touch_p, max(tol.position, tol.angle), "m, rad"),
    ]


def check_velocity(g: GaitData, tol: Tolerances) -> list[Check]:
    """(g): the average base velocity over the cycle equals the command."""
    disp = g.doms[1]["q"][-1][:2] - g.doms[0]["q"][0][:2]
    period = sum(float(d["t"][-1] - d["t"][0]) for d in g.doms)
    vel = disp / period
    err = np.abs(vel - np.array([g.vx, g.vy]))
    return [
        Check(
            "average base velocity",
            float(err.max()),
            tol.command,
            "m/s",
            f"({vel[0]:.4g}, {vel[1]:.4g}) vs command ({g.vx:.4g}, {g.vy:.4g})",
        )
    ]


#: The checks of :func:`verify_gait`, in report order.
CHECKS = (
    check_dynamics,
    check_stance,
    check_impacts,
    check_periodicity,
    check_joint_limits,
    check_contact_wrench,
    check_swing,
    check_velocity,
    *DERIVED_CHECKS,
)


# -------------------------------------------------------------------- verify
def load_gait_data(
    gait: str | os.PathLike | Mapping, spec: RobotSpec | None = None, cell: str = "0_0"
) -> tuple[GaitData, str]:
    """The checks' input from a gait file (its ``cell``) or dict; (data, source path or "")."""
    source = ""
    if spec is None:
        try:
            spec = load_robot()
        except RobotError as exc:
            raise VerifyError(str(exc)) from None
    if not isinstance(gait, Mapping):
        source = os.fspath(gait)
        try:
            gait = read_gait(source, cell=cell, spec=spec)
        except GaitFileError as exc:
            raise VerifyError(str(exc)) from None
    file_hash = (gait.get("attrs") or {}).get("robot_hash")
    if file_hash and file_hash != spec.model_hash:
        raise VerifyError(
            f"gait was made for robot model hash {file_hash[:16]}..., the robot in use has {spec.model_hash[:16]}..."
        )
    names = gait.get("joint_names")
    if names is not None and tuple(names) != tuple(spec.joint_names):
        raise VerifyError("gait joint_names differ from the robot's joint order")
    model, data = build_model(spec)
    doms = _load_domains(gait, model.nq, spec.nu)
    try:
        vx, vy = float(gait["vx"]), float(gait["vy"])
    except (KeyError, TypeError, ValueError):
        raise VerifyError("gait: missing numeric command 'vx'/'vy'") from None
    return GaitData(
        spec,
        model,
        data,
        doms,
        dict(gait.get("options") or {}),
        vx,
        vy,
        gait.get("two_domain"),
        dict(gait.get("reference") or {}) or None,
        gait.get("valid"),
    ), source


def verify_gait(
    gait: str | os.PathLike | Mapping,
    spec: RobotSpec | None = None,
    tol: Tolerances | None = None,
    cell: str = "0_0",
    **overrides: float,
) -> Report:
    """Re-check a gait independently of the optimizer (see the module docstring).

    Args:
        gait: a gait file path or a gait dict (:mod:`gaitopt.gaits` layout;
            ``options`` inside the dict, may be absent).
        spec: the robot; default: the bundled robot.  A gait file made for
            another robot model (``robot_hash``) is refused.
        tol: tolerances; keyword ``overrides`` replace single fields.
        cell: the cell of a gait file / library (``"ix_iy"``).
    Returns:
        :class:`Report` of the :data:`CHECKS`.
    Raises:
        VerifyError: unreadable / malformed input (one line).
    """
    tol = replace(tol or Tolerances(), **overrides)
    g, source = load_gait_data(gait, spec, cell)
    return Report(checks=[c for check in CHECKS for c in check(g, tol)], source=source)


# ------------------------------------------------------------------------- CLI
def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``gaitopt verify`` (:mod:`gaitopt.cli`)."""
    p.add_argument("gait", help="gait file or gait library (.h5) written by gaitopt (a library: every valid cell)")
    p.add_argument("--cell", default=None, metavar="IX_IY", help="check only this cell of a library (full table)")
    p.add_argument(
        "--seal",
        action="store_true",
        help=f"after every check of every cell passes, store the file's content hash ({CONTENT_HASH}; "
        "for a file written before it existed); the file is replaced atomically",
    )
    p.add_argument("--robot", default=None, help="robot directory (default: bundled humanoid23)")
    for f in fields(Tolerances):
        p.add_argument(
            f"--{f.name.replace('_', '-')}",
            dest=f"tol_{f.name}",
            type=float,
            default=None,
            help=f"tolerance {f.name} (default {f.default})",
        )


def _file_cells(path: str) -> tuple[list[tuple[str, bool]], list[Check]]:
    """(cells, file checks: grid, content hash) of a gait file or library; VerifyError if it
    cannot be read."""
    if not os.path.isfile(path):
        raise VerifyError(f"gait file {path!r} does not exist")
    try:
        cells, grid, flags = cells_of(path), check_grid(path), check_valid_flags(path)
    except (OSError, KeyError, ValueError, TypeError) as exc:
        raise VerifyError(f"{path!r} is not a readable gait file or library: {type(exc).__name__}: {exc}") from None
    try:
        sealed = check_content(path)
        content = Check("content hash", 0.0, 0.5, "", f"{CONTENT_HASH} matches", applicable=sealed)
        if not sealed:
            content.where = "legacy file without a content hash (gaitopt verify --seal adds one)"
    except IntegrityError as exc:
        content = Check("content hash", 1.0, 0.5, "", str(exc).split(": ", 1)[-1])
    return cells, [grid, flags, content]


def _seal(path: str, ok: bool) -> None:
    if not ok:
        print(f"not sealed: {path} fails verification")
        return
    print(f"sealed       {path}: {CONTENT_HASH} = {seal_file(path)}")


def run(args: argparse.Namespace) -> int:
    """``gaitopt verify GAIT.h5 [--cell IX_IY] [--robot DIR] [--TOL VALUE ...]``: print the check table.

    A gait file (one cell): the table of every check, the file's grid check included.  A
    library: the grid check, then one line per valid cell (its failed checks, if any), or
    the whole table of ``--cell``.  Returns 0 if every check of every checked cell passes, 1
    on a violation.  Raises VerifyError (bad input: missing / corrupt file, wrong robot, an
    unknown cell), which the CLI prints as one line, exit 2.
    """
    try:
        spec = load_robot(args.robot)
    except RobotError as exc:
        raise VerifyError(str(exc)) from None
    over = {
        f.name: getattr(args, f"tol_{f.name}") for f in fields(Tolerances) if getattr(args, f"tol_{f.name}") is not None
    }
    cells, file_checks = _file_cells(args.gait)
    if args.seal and args.cell is not None and len(cells) > 1:
        raise VerifyError("--seal checks every cell of the library: leave out --cell")
    if args.cell is not None and args.cell not in dict(cells):
        raise VerifyError(f"{args.gait!r} has no cell {args.cell!r} (cells are named IX_IY)")
    if args.cell is not None or len(cells) == 1:
        report = verify_gait(args.gait, spec, cell=args.cell or cells[0][0], **over)
        report.checks += file_checks
        print(f"gait {args.gait}" + (f", cell {args.cell}" if args.cell else ""))
        print(report.table())
        if args.seal:
            _seal(args.gait, report.ok and len(cells) == 1)
        return EXIT_OK if report.ok else EXIT_VIOLATION
    print(f"library {args.gait}: {len(cells)} cells")
    for c in file_checks:
        print(f"{c.name}: {'n/a' if not c.applicable else 'PASS' if c.passed else 'FAIL'} ({c.where})")
    file_failed = [c.name for c in file_checks if not c.passed]
    n_ok, bad = 0, []
    for name, valid in cells:
        if not valid:
            continue
        report = verify_gait(args.gait, spec, cell=name, **over)
        if report.ok:
            n_ok += 1
            continue
        bad.append(name)
        worst = [c for c in report.checks if not c.passed]
        print(f"cell {name}: FAILED " + "; ".join(f"{c.name} {c.value:.4g} > {c.tol:.3g} ({c.where})" for c in worst))
    n_valid = sum(v for _, v in cells)
    failed = bad + file_failed
    print(f"{n_ok}/{n_valid} valid cells pass every check" + (f"; FAILED: {', '.join(failed)}" if failed else ""))
    if args.seal:
        _seal(args.gait, not failed)
    return EXIT_OK if not failed else EXIT_VIOLATION
