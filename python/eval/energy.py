"""Energy and cost of transport (paper Eq. 3-5).

    E_m   = int_0^T sum_i |tau_i(t) omega_i(t)| dt                (Eq. 3)
    E_m+  = int_0^T sum_i max(tau_i(t) omega_i(t), 0) dt          (Eq. 4)
    C_et  = E_m / (m g D),   C_mt = E_m+ / (m g D)                 (Eq. 5)

The paper normalises by D = 1 m walked in time T; we integrate over the whole
measurement window and divide by the distance D actually travelled by the CoM
in it (same quantity for a steady gait).  Eq. 5 divides by m g D, so the values are dimensionless; Table IV labels them
J/(kg m) (its human references 0.2 / 0.05 are the usual dimensionless ones), so we
compare the numbers directly.  Integrals: trapezoidal rule over the sample times.

:func:`energy` and :func:`cost_of_transport` follow the signature agreed for
``gaitopt.metrics`` (``energy / cost_of_transport(tau, omega, t, distance,
mass)``); when that module exists we use it, else the reference
implementation here (:func:`energy_ref`, :func:`cost_of_transport_ref`).
"""

from __future__ import annotations

import numpy as np

G = 9.81


def _trapz(y: np.ndarray, t: np.ndarray) -> float:
    """Trapezoidal integral of (T,) samples y over (T,) times t (0 for T < 2)."""
    if t.shape[0] < 2:
        return 0.0
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def energy_ref(tau, omega, t) -> tuple[float, float]:
    """(E_m, E_m+) [J] of a record, trapezoidal rule (as gaitopt.metrics).

    Args:
        tau: (T, n) joint torques [N m]; omega: (T, n) joint velocities [rad/s];
        t: (T,) sample times [s].
    Returns:
        (E_m, E_m+): total absolute and total positive mechanical work.
    """
    tau = np.asarray(tau, dtype=float)
    omega = np.asarray(omega, dtype=float)
    t = np.asarray(t, dtype=float).reshape(-1)
    if tau.shape != omega.shape or tau.ndim != 2 or t.shape[0] != tau.shape[0]:
        raise ValueError(f"tau {tau.shape}, omega {omega.shape} must be equal (T, n) and t (T,), got t {t.shape}")
    power = tau * omega
    return _trapz(np.abs(power).sum(1), t), _trapz(np.clip(power, 0.0, None).sum(1), t)


def cost_of_transport_ref(tau, omega, t, distance: float, mass: float) -> tuple[float, float]:
    """(C_et, C_mt) [J / (kg m)] of a record over ``distance`` [m] for a robot of ``mass`` [kg].

    NaN for a distance below 1 mm (the cost of transport of standing still is undefined).
    """
    e_abs, e_pos = energy_ref(tau, omega, t)
    if not np.isfinite(distance) or abs(distance) < 1e-3:
        return float("nan"), float("nan")
    den = mass * G * abs(distance)
    return e_abs / den, e_pos / den


def _pick():
    try:  # the shared implementation, when another engineer's module is there
        from gaitopt import metrics as m  # type: ignore

        return m.energy, m.cost_of_transport, "gaitopt.metrics"
    except Exception:  # noqa: BLE001 - absent or broken: fall back to the reference
        return energy_ref, cost_of_transport_ref, "eval.energy (reference)"


def cost_of_transport(tau, omega, t, distance: float, mass: float) -> tuple[float, float]:
    """(C_et, C_mt): ``gaitopt.metrics.cost_of_transport`` if present, else :func:`cost_of_transport_ref`.

    The result of gaitopt.metrics may be a tuple or a mapping with keys C_et / C_mt.
    """
    if not np.isfinite(distance) or abs(distance) < 1e-3:
        return float("nan"), float("nan")  # standing still: undefined
    _, cot, _ = _pick()
    out = cot(tau, omega, t, abs(float(distance)), float(mass))
    if isinstance(out, dict):
        return float(out["C_et"]), float(out["C_mt"])
    if hasattr(out, "C_et"):
        return float(out.C_et), float(out.C_mt)
    return float(out[0]), float(out[1])


def implementation() -> str:
    """Which implementation :func:`cost_of_transport` uses."""
    return _pick()[2]
