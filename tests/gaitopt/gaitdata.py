"""Physically consistent synthetic gaits for the gaitfile / verify tests (not a test module)."""

from __future__ import annotations

import numpy as np
import pinocchio

from gaitopt.guess import contact_wrench_and_torque, solve_ik
from gaitopt.robot.pinmodel import NB, build_model, frame_id

FEET_Y = 0.04  # sole centres at y = +-FEET_Y: the CoM (y = 0) is inside both soles (half width 0.05)


def static_pose(spec):
    """Standing pose with the soles flat at y = +-FEET_Y and the CoM above x = sole centre, y = 0.

    Returns (q (nq,), sole x).
    """
    model, data = build_model(spec)
    fl, fr = frame_id(model, spec.sole_frames[0]), frame_id(model, spec.sole_frames[1])
    fp = frame_id(model, spec.base_link)
    q = np.concatenate([[0, 0, spec.standing_base_height - 0.02, 0, 0, 0], spec.standing_q])
    eye = np.eye(3)
    xs = 0.0
    base = np.array([0.0, 0.0, q[2]])
    for _ in range(6):  # move the pelvis until the CoM is above (xs, 0)
        targets = {
            fl: (np.array([xs, FEET_Y, 0.0]), eye),
            fr: (np.array([xs, -FEET_Y, 0.0]), eye),
            fp: (base.copy(), eye),
        }
        r = solve_ik(
            model, data, q, targets, np.asarray(spec.standing_q), np.asarray(spec.q_min), np.asarray(spec.q_max)
        )
        q = r.q
        com = pinocchio.centerOfMass(model, data, q)
        base[:2] -= com[:2] - np.array([xs, 0.0])
    assert r.residual < 1e-9
    return q, xs


def static_gait(spec, nodes=5, step_time=0.4):
    """A standing 'cycle': the robot stands still, domain0 held by the right sole alone,
    domain1 by the left sole alone (the other sole touches the ground with zero force).
    Every residual of verify_gait is ~0 with options clearance = 0."""
    model, data = build_model(spec)
    q, _ = static_pose(spec)
    nv = model.nv
    z = np.zeros(nv)
    gait = {
        "vx": 0.0,
        "vy": 0.0,
        "status": "solved",
        "reason": "synthetic static",
        "period": 2 * step_time,
        "iterations": 0,
        "solve_time": 0.0,
        "objective": 0.0,
        "max_violation": 0.0,
        "options": {
            "mu": 0.8,
            "min_normal_force": 10.0,
            "clearance": 0.0,
            "collocation": "trapezoidal",
            "nodes": nodes,
            "yaw_friction": 0.02,
            "foot_separation": 0.07,
        },
    }
    for d, stance in enumerate(("right", "left")):
        fid = frame_id(model, spec.sole_frames[0 if stance == "left" else 1])
        u, w = contact_wrench_and_torque(model, data, q, z, z, fid)
        gait[f"domain{d}"] = {
            "t": np.linspace(0.0, step_time, nodes),  # from the domain start, as the optimizer
            "q": np.tile(q, (nodes, 1)),
            "v": np.zeros((nodes, nv)),
            "a": np.zeros((nodes, nv)),
            "u": np.tile(u, (nodes, 1)),
            "wrench": np.tile(w, (nodes, 1)),
            "stance": stance,
            "phase_type": "time",
            "phase_min": 0.0,
            "phase_max": 1.0,
            "impact": {"v_minus": z.copy(), "v_plus": z.copy(), "impulse": np.zeros(6)},
        }
    return gait


def arm_swing_gait(spec, nodes=11, step_time=0.4, amplitude=0.3, with_mid=False):
    """static_gait with the shoulder pitches swinging sinusoidally (period = step time,
    zero velocity at the domain ends), u and wrench from exact inverse dynamics at the
    nodes (and at the mid-points if with_mid)."""
    model, data = build_model(spec)
    q_st, _ = static_pose(spec)
    names = list(spec.joint_names)
    idx = [NB + names.index("left_shoulder_pitch"), NB + names.index("right_shoulder_pitch")]
    w_ = 2 * np.pi / step_time
    gait = static_gait(spec, nodes, step_time)
    gait["options"]["yaw_friction"] = 0.1  # the counter-swinging arms twist the stance foot (~30 N m)
    # exact samples of a smooth motion, not a collocation solution: the trapezoidal defects
    # are O(h^3) (~1e-3 rad at 11 nodes), so the gait names no collocation scheme
    del gait["options"]["collocation"]

    def state(t):
        q, v, a = q_st.copy(), np.zeros(model.nv), np.zeros(model.nv)
        for s, j in zip((1.0, -1.0), idx):
            q[j] += s * amplitude * (1 - np.cos(w_ * t))  # t from the domain start: same in both
            v[j] = s * amplitude * w_ * np.sin(w_ * t)
            a[j] = s * amplitude * w_**2 * np.cos(w_ * t)
        return q, v, a

    for d in (0, 1):
        dom = gait[f"domain{d}"]
        fid = frame_id(model, spec.sole_frames[1 if dom["stance"] == "right" else 0])

        def fill(ts, suffix="", fid=fid, dom=dom):
            Q, V, A, U, W = [], [], [], [], []
            for t in ts:
                q, v, a = state(t)
                u, w = contact_wrench_and_torque(model, data, q, v, a, fid)
                Q.append(q), V.append(v), A.append(a), U.append(u), W.append(w)
            for k, arr in zip(("q", "v", "a", "u", "wrench"), (Q, V, A, U, W)):
                dom[k + suffix] = np.array(arr)

        fill(dom["t"])
        if with_mid:
            dom["t_mid"] = 0.5 * (dom["t"][:-1] + dom["t"][1:])
            fill(dom["t_mid"], "_mid")
        dom["impact"]["v_minus"] = dom["v"][-1].copy()
        dom["impact"]["v_plus"] = dom["v"][-1].copy()
    return gait
