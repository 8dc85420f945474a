"""The gait mirror: the gait for (vx, -vy) from the gait for (vx, vy).

Built on THE mirror map of the robot layer (:mod:`gaitopt.robot.mirror`): states by
:func:`~gaitopt.robot.mirror.mirror_states`, torques by the joint mirror, sole-LOCAL wrenches
and impulses by :func:`~gaitopt.robot.mirror.mirror_wrench`.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np
import pinocchio

from gaitopt.robot.mirror import mirror_states, mirror_wrench
from gaitopt.robot.pinmodel import build_model, frame_id
from gaitopt.robot.spec import RobotSpec

__all__ = ["mirror_gait"]


def _shift_phase(dom: dict, dx: float) -> None:
    """A state-phase domain's phase range is the pelvis x at its ends: it moves with x."""
    if dom.get("phase_type") == "state":
        dom["phase_min"] += float(dx)
        dom["phase_max"] += float(dx)


def _mirror_domain(spec: RobotSpec, dom: Mapping, shift_xy: np.ndarray, stance: str) -> dict:
    t0 = float(np.asarray(dom["t"])[0])
    out: dict[str, Any] = {
        "t": np.asarray(dom["t"], float) - t0,
        "stance": stance,
        "phase_type": dom.get("phase_type", "time"),
        "phase_min": float(dom.get("phase_min", 0.0)),
        "phase_max": float(dom.get("phase_max", 1.0)),
    }
    has_mid = dom.get("t_mid") is not None
    if has_mid:
        out["t_mid"] = np.asarray(dom["t_mid"], float) - t0
    for sfx in ("", "_mid") if has_mid else ("",):  # the nodes, then the interval mid-points
        for k in ("q", "v", "a"):
            out[k + sfx] = mirror_states(spec, dom[k + sfx])
        out["q" + sfx][:, :2] += shift_xy
        out["u" + sfx] = spec.mirror(np.asarray(dom["u" + sfx], float))
        out["wrench" + sfx] = mirror_wrench(dom["wrench" + sfx])
    _shift_phase(out, shift_xy[0])
    if dom.get("bezier") is not None:
        b = np.asarray(dom["bezier"], float)
        oj = np.asarray(dom.get("output_joints", np.arange(b.shape[0])), dtype=np.int64)
        row = {int(j): r for r, j in enumerate(oj)}
        perm, sign = np.asarray(spec.mirror_perm), np.asarray(spec.mirror_sign)
        new_j = [i for i in range(spec.nu) if int(perm[i]) in row]
        out["output_joints"] = np.array(new_j, dtype=np.int64)
        out["bezier"] = np.array([sign[i] * b[row[int(perm[i])]] for i in new_j]).reshape(len(new_j), -1)
    imp = dom["impact"]
    out["impact"] = {
        "v_minus": mirror_states(spec, imp["v_minus"]),
        "v_plus": mirror_states(spec, imp["v_plus"]),
        "impulse": mirror_wrench(imp["impulse"]),
    }
    return out


def mirror_gait(gait: Mapping, spec: RobotSpec) -> dict:
    """The gait for (vx, -vy) from the gait for (vx, vy), by the sagittal mirror map.

    The mirrored cycle starts with the right-stance domain again: its domain0 is the mirror
    of the original domain1 (left stance) and its domain1 the mirror of the original domain0,
    translated by the mirrored cycle displacement so that the cycle is continuous; the whole
    cycle is then translated so that the domain0 stance sole starts at x = y = 0.  Positions,
    velocities and accelerations: base y, yaw, roll negated, joints by ``spec.mirror``;
    torques by ``spec.mirror``; sole-LOCAL wrenches and impulses ``(fx, -fy, fz, -mx, my,
    -mz)``; times start at 0 in each domain; a state-phase domain's phase range (the pelvis x
    at its ends) translated with x.  The solver's primal-dual point is not mirrored
    (it is not needed: mirrored cells are never warm-start sources).  Deterministic: the
    library stores a mirrored cell by reference and :func:`gaitopt.gaits.reader.read_gait`
    rebuilds it with this function.
    """
    d0, d1 = gait["domain0"], gait["domain1"]
    disp = np.asarray(d1["q"])[-1, :2] - np.asarray(d0["q"])[0, :2]
    disp_m = disp * np.array([1.0, -1.0])
    new0 = _mirror_domain(spec, d1, np.zeros(2), "right")
    new1 = _mirror_domain(spec, d0, disp_m, "left")
    model, data = build_model(spec)
    pinocchio.framesForwardKinematics(model, data, new0["q"][0])
    anchor = data.oMf[frame_id(model, spec.sole_frames[1])].translation[:2].copy()
    for dom in (new0, new1):
        dom["q"][:, :2] -= anchor
        if "q_mid" in dom:
            dom["q_mid"][:, :2] -= anchor
        _shift_phase(dom, -anchor[0])
    out = {
        k: gait[k]
        for k in ("period", "objective", "max_violation", "two_domain", "variant", "worst_constraint")
        if k in gait
    }
    out.update(
        {
            "vx": float(gait["vx"]),
            "vy": -float(gait["vy"]) + 0.0,
            "status": "ok",
            "valid": True,
            "reason": "",
            "iterations": 0,
            "solve_time": 0.0,
            "eval_time": 0.0,
            "domain0": new0,
            "domain1": new1,
        }
    )
    out["period"] = float(sum(d["t"][-1] - d["t"][0] for d in (new0, new1)))
    if "options" in gait:
        out["options"] = dict(gait["options"])
    return out
