"""Energy and cost of transport for the benchmark: paper Eq. 3-5, from gaitopt.gaits.metrics.

    E_m   = int_0^T sum_i |tau_i(t) omega_i(t)| dt                (Eq. 3)
    E_m+  = int_0^T sum_i max(tau_i(t) omega_i(t), 0) dt          (Eq. 4)
    C_et  = E_m / (m g D),   C_mt = E_m+ / (m g D)                 (Eq. 5)

The paper normalises by D = 1 m walked in time T; we integrate over the whole
measurement window and divide by the distance D actually travelled by the CoM in it
(same quantity for a steady gait). Eq. 5 divides by m g D, so the values are
dimensionless; Table IV labels them J/(kg m) (its human references 0.2 / 0.05 are the
usual dimensionless ones), so we compare the numbers directly. The integrals (trapezoidal
rule) are :mod:`gaitopt.gaits.metrics`; this module adds the benchmark's convention that a robot
that hardly moved (D < 1 mm) has an undefined (NaN) cost of transport.
"""

from __future__ import annotations

import numpy as np

from gaitopt.gaits import metrics

#: Gaitopt's Eq. 3-4, re-exported under the names the experiments use.
energy_ref = metrics.energy


def cost_of_transport(tau, omega, t, distance: float, mass: float) -> tuple[float, float]:
    """(C_et, C_mt) of a record over ``distance`` [m] for a robot of ``mass`` [kg];
    NaN for a distance below 1 mm (standing still: undefined)."""
    if not np.isfinite(distance) or abs(distance) < 1e-3:
        return float("nan"), float("nan")
    return metrics.cost_of_transport(tau, omega, t, abs(float(distance)), float(mass))


cost_of_transport_ref = cost_of_transport


def implementation() -> str:
    """Which implementation :func:`cost_of_transport` uses (recorded in results.json)."""
    return "gaitopt.gaits.metrics"
