"""The dense ``/reference`` of one gait cycle, uniformly sampled in normalised phase."""

from __future__ import annotations

from typing import Mapping

import numpy as np
import pinocchio

from gaitopt.gaits.schema import DOMAINS
from gaitopt.robot.pinmodel import NB, build_model, frame_id
from gaitopt.robot.rotations import euler_zyx_to_quat_wxyz
from gaitopt.robot.spec import RobotSpec

__all__ = ["gait_reference", "in_domain1"]


def _hermite(t: np.ndarray, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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


def in_domain1(phase: np.ndarray, durations) -> np.ndarray:
    """Which samples of normalised ``phase (n,)`` lie in domain1 of a cycle whose domains last
    ``durations`` = (domain0, domain1) s: bool (n,). A sample at the impact belongs to domain1."""
    return np.asarray(phase, float) * sum(durations) >= durations[0]


def gait_reference(gait: Mapping, spec: RobotSpec, num_samples: int = 100, model_data=None) -> dict[str, np.ndarray]:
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
    in0 = ~in_domain1(phase, durations)
    for d, mask, offset in ((0, in0, 0.0), (1, ~in0, durations[0])):
        if mask.any():
            dom = doms[d]
            t = np.asarray(dom["t"], dtype=float)
            Q[mask], V[mask] = _hermite(
                t, np.asarray(dom["q"], float), np.asarray(dom["v"], float), t[0] + tc[mask] - offset
            )
    fl, fr = frame_id(model, spec.sole_frames[0]), frame_id(model, spec.sole_frames[1])
    feet = np.empty((n_s, 2, 3))
    for k in range(n_s):
        pinocchio.framesForwardKinematics(model, data, Q[k])
        com = pinocchio.centerOfMass(model, data, Q[k], False)
        feet[k, 0] = data.oMf[fl].translation - com
        feet[k, 1] = data.oMf[fr].translation - com
    return {
        "phase": phase,
        "q": Q[:, NB:],
        "dq": V[:, NB:],
        "feet_rel_com": feet,
        "base_height": Q[:, 2].copy(),
        "base_quat": euler_zyx_to_quat_wxyz(Q[:, 3:6]),
        "frequency": 1.0 / period,
    }
