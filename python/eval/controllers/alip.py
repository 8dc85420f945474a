"""Step-to-step foot placement of a linear inverted pendulum (LIP / ALIP), numpy only.

The CoM of a walker in single support is modelled as a linear inverted pendulum of constant
height ``H`` over the stance contact point, ``omega = sqrt(g / H)``::

    x'' = omega^2 x          (x: CoM minus stance point, one horizontal axis)

With the ALIP of Gong & Grizzle (Y. Gong, J. W. Grizzle (2022), "Zero dynamics, pendulum
models, and angular momentum in feedback control of bipedal locomotion", ASME J. Dyn. Syst.
Meas. Control 144(12):121006) the velocity is replaced by the angular momentum ``L`` about the
contact point divided by ``m H``: the same linear model, but ``L`` is not changed by the
impact and is hardly moved by fast limb motion, so it predicts the end of the step better
than the CoM velocity.  :func:`alip_velocity` computes that "effective velocity".

Every step lasts ``T`` (fixed timing, the gait library's step time), so the state at the end
of the step is predicted in closed form (:func:`predict`), and the next foot position is
chosen so that the *next* step ends with the velocity of the desired periodic orbit
(:func:`placement`, a one-step deadbeat law).  Desired orbits (linearity lets them add up):

* walking at ``v`` along an axis: a period-one orbit, every step ends at ``+L/2`` with
  velocity ``v_end(v)`` (:func:`orbit_end_velocity`), L = v T;
* the lateral sway of step width ``w``: a period-two orbit whose step ends at ``+w/2`` with
  velocity ``+-v_sway`` toward the side of the swing foot (:func:`sway_end_velocity`).

With c = cosh(omega T), s = sinh(omega T): a step that starts at ``x0 = -u`` (the foot placed
``u`` ahead of the CoM) with velocity ``v_T`` (velocity is continuous at the switch) ends with
``v' = -u omega s + v_T c``, so ``u = (v_T c - v'_target) / (omega s)``.  On the nominal orbit
this gives u = L/2 (sagittal) and w/2 (lateral), the textbook footholds, which the tests check.
"""

from __future__ import annotations

import math

import numpy as np

G = 9.81

__all__ = [
    "G",
    "omega",
    "predict",
    "orbit_end_velocity",
    "sway_end_velocity",
    "placement",
    "alip_velocity",
    "sway_start_offset",
]


def omega(H: float, g: float = G) -> float:
    """Natural frequency sqrt(g / H) [1/s] of a LIP of height H [m]."""
    return math.sqrt(g / H)


def predict(x, v, tau: float, w: float):
    """LIP state after ``tau`` [s] from (x, v) (arrays of any shape, per axis)."""
    ch, sh = math.cosh(w * tau), math.sinh(w * tau)
    x, v = np.asarray(x, float), np.asarray(v, float)
    return x * ch + v / w * sh, x * w * sh + v * ch


def orbit_end_velocity(v: float, T: float, w: float) -> float:
    """End-of-step velocity of the period-one orbit of mean velocity v (step length v T):
    the step runs from -vT/2 to +vT/2, so v_end = (v T / 2) omega (1 + c) / s."""
    c, s = math.cosh(w * T), math.sinh(w * T)
    return 0.5 * v * T * w * (1.0 + c) / s


def sway_end_velocity(width: float, T: float, w: float) -> float:
    """Magnitude of the end-of-step lateral velocity of the period-two sway of step width
    ``width`` (the step runs from +w/2 back to +w/2 about the stance foot): d (c - 1) omega / s,
    d = w / 2."""
    c, s = math.cosh(w * T), math.sinh(w * T)
    return 0.5 * width * (c - 1.0) * w / s


def sway_start_offset(width: float, T: float, w: float) -> float:
    """Distance [m] of the CoM from the stance foot at mid-stance of the sway orbit (its
    velocity is 0 there): sqrt(d^2 - (v_sway / omega)^2), by the conserved orbital energy
    v^2 - omega^2 x^2.  A walker at rest that starts a step from this offset is on the orbit."""
    d = 0.5 * width
    vs = sway_end_velocity(width, T, w)
    return math.sqrt(max(d * d - (vs / w) ** 2, 0.0))


def placement(v_T, v_target, T: float, w: float):
    """Foot position relative to the CoM at touchdown [m] so that the next step (duration T)
    ends with ``v_target``, given the velocity ``v_T`` at touchdown (per axis)."""
    c, s = math.cosh(w * T), math.sinh(w * T)
    return (np.asarray(v_T, float) * c - np.asarray(v_target, float)) / (w * s)


def alip_velocity(com, com_vel, L_com, p_contact, mass: float, H: float) -> np.ndarray:
    """(2,) effective horizontal velocity L_contact / (m H) of the ALIP, world axes.

    L_contact = L_com + (com - p) x m v is the angular momentum about the contact point
    ``p``; its y component over (m H) is the x velocity and minus its x component the y
    velocity (for a point mass at height H these are exactly vx, vy).
    """
    r = np.asarray(com, float) - np.asarray(p_contact, float)
    L = np.asarray(L_com, float) + mass * np.cross(r, np.asarray(com_vel, float))
    return np.array([L[1], -L[0]]) / (mass * H)
