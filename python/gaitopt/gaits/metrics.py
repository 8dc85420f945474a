"""Gait metrics: mechanical energy and cost of transport (paper Eq. 3-5), step and torque figures.

For joint torques tau_i(t) and joint velocities omega_i(t), i = 1..n:

* Eq. 3: ``E_m  = int sum_i |tau_i omega_i| dt`` (total absolute mechanical work),
* Eq. 4: ``E_m+ = int sum_i max(tau_i omega_i, 0) dt`` (positive work only),
* Eq. 5: ``C = E / (m g D)`` with m the robot mass, g gravity, D the distance
  travelled; ``C_et`` uses E_m, ``C_mt`` uses E_m+.

Units: Eq. 5 divides by m g D, so C is dimensionless.  The paper's results
table labels the cost of transport J/(kg m); that unit would be E/(m D), i.e.
g times our value.  We follow the equation (dimensionless); multiply by g for
the table's J/(kg m) convention.

Integrals use the trapezoidal rule over the (possibly non-uniform) sample
times.  Arrays are (T, n): T samples, n joints.
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np
import pinocchio

from gaitopt.robot.pinmodel import build_model, frame_id
from gaitopt.robot.spec import RobotSpec

__all__ = ["energy", "cost_of_transport", "gait_metrics", "GROUPS"]

#: Joint groups of the peak torque report, by name prefix.
GROUPS = (
    ("legs", ("left_hip", "left_knee", "left_ankle", "right_hip", "right_knee", "right_ankle")),
    ("torso", ("torso",)),
    ("arms", ("left_shoulder", "left_elbow", "right_shoulder", "right_elbow")),
)


def _check(tau, omega, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    tau = np.asarray(tau, dtype=float)
    omega = np.asarray(omega, dtype=float)
    t = np.asarray(t, dtype=float).reshape(-1)
    if tau.ndim == 1:
        tau = tau[:, None]
    if omega.ndim == 1:
        omega = omega[:, None]
    if tau.shape != omega.shape or tau.ndim != 2:
        raise ValueError(f"tau {tau.shape} and omega {omega.shape} must both be (T, n)")
    if t.shape[0] != tau.shape[0]:
        raise ValueError(f"t has {t.shape[0]} samples, tau has {tau.shape[0]}")
    if t.shape[0] >= 2 and np.any(np.diff(t) < 0):
        raise ValueError("t must be non-decreasing")
    if not (np.all(np.isfinite(tau)) and np.all(np.isfinite(omega)) and np.all(np.isfinite(t))):
        raise ValueError("tau, omega and t must be finite")
    return tau, omega, t


def _trapz(y: np.ndarray, t: np.ndarray) -> float:
    if t.shape[0] < 2:
        return 0.0
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def energy(tau, omega, t) -> tuple[float, float]:
    """Mechanical energies of Eq. 3 and Eq. 4.

    Args:
        tau: (T, n) joint torques [N m] (or (T,) for one joint).
        omega: (T, n) joint velocities [rad/s], same shape.
        t: (T,) sample times [s], non-decreasing.
    Returns:
        ``(E_m, E_m_plus)`` [J]: trapezoidal integrals of ``sum_i |tau_i omega_i|``
        and of ``sum_i max(tau_i omega_i, 0)``.
    Raises:
        ValueError: mismatched shapes, decreasing or non-finite input.
    """
    tau, omega, t = _check(tau, omega, t)
    p = tau * omega
    return _trapz(np.abs(p).sum(axis=1), t), _trapz(np.maximum(p, 0.0).sum(axis=1), t)


def cost_of_transport(tau, omega, t, distance: float, mass: float, g: float = 9.81) -> tuple[float, float]:
    """Cost of transport of Eq. 5 (dimensionless).

    Args:
        tau, omega, t: as in :func:`energy`.
        distance: D, distance travelled over the samples [m], > 0.
        mass: m, robot mass [kg], > 0.
        g: gravity [m/s^2], > 0.
    Returns:
        ``(C_et, C_mt) = (E_m, E_m+) / (m g D)``.
    Raises:
        ValueError: non-positive distance, mass or g (a robot standing still
            has no cost of transport), or bad arrays.
    """
    for name, val in (("distance", distance), ("mass", mass), ("g", g)):
        if not (np.isfinite(val) and val > 0):
            raise ValueError(f"{name} must be > 0, got {val!r}")
    e_m, e_mp = energy(tau, omega, t)
    denom = float(mass) * float(g) * float(distance)
    return e_m / denom, e_mp / denom


def gait_metrics(gait: Mapping, spec: RobotSpec, mu: float) -> dict:
    """Step length / width / period, C_et and C_mt (paper Eq. 3-5), peak torque ratios per
    joint group, peak friction use, from a gait dict."""
    d0, d1 = gait["domain0"], gait["domain1"]
    nb = 6
    t = np.concatenate([d0["t"] - d0["t"][0], d1["t"] - d1["t"][0] + (d0["t"][-1] - d0["t"][0])])
    u = np.vstack([d0["u"], d1["u"]])
    w = np.vstack([d0["v"][:, nb:], d1["v"][:, nb:]])
    q0, q_end = d0["q"][0], d1["q"][-1]
    disp = q_end[:2] - q0[:2]
    distance = float(np.hypot(*disp))
    if distance > 1e-3:
        c_et, c_mt = cost_of_transport(u, w, t, distance, spec.total_mass)
    else:
        c_et = c_mt = math.nan
    # Footprints: stance soles of the two domains, from Pinocchio forward kinematics.
    model, data = build_model(spec)
    feet = []
    for dom, sole in ((d0, spec.sole_frames[1]), (d1, spec.sole_frames[0])):
        pinocchio.framesForwardKinematics(model, data, dom["q"][0])
        feet.append(data.oMf[frame_id(model, sole)].translation.copy())
    step = feet[1] - feet[0]
    limit = np.asarray(spec.torque_limit)
    ratio = np.max(np.abs(u), axis=0) / limit
    groups = {}
    for g, prefixes in GROUPS:
        members = [ratio[i] for i, n in enumerate(spec.joint_names) if n.startswith(prefixes)]
        if members:  # a robot may lack a group (the planar test biped has legs only)
            groups[g] = float(max(members))
    wr = np.vstack([d0["wrench"], d1["wrench"]])
    friction = float(np.max(np.maximum(np.abs(wr[:, 0]), np.abs(wr[:, 1])) / (mu * wr[:, 2])))
    return {
        "step_length": float(step[0]),
        "step_width": float(abs(step[1])),
        "period": float(t[-1]),
        "distance": distance,
        "C_et": c_et,
        "C_mt": c_mt,
        "peak_torque_ratio": groups,
        "peak_friction_use": friction,
        "speed": distance / float(t[-1]),
    }
