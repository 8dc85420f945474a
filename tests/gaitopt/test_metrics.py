"""gaitopt.gaits.metrics: Eq. 3-5 energies and cost of transport, against hand-computed values."""

import numpy as np
import pytest

from gaitopt.gaits.metrics import cost_of_transport, energy


def test_energy_hand_computed():
    t = np.array([0.0, 1.0, 3.0])
    tau = np.array([[2.0, -1.0], [2.0, 1.0], [-4.0, 0.0]])
    omega = np.array([[1.0, 1.0], [-3.0, 2.0], [1.0, 5.0]])
    # powers: [2, -1], [-6, 2], [-4, 0]; sum|p| = 3, 8, 4; sum max(p, 0) = 2, 2, 0
    e_m, e_mp = energy(tau, omega, t)
    assert e_m == pytest.approx(0.5 * (3 + 8) * 1 + 0.5 * (8 + 4) * 2)  # 17.5
    assert e_mp == pytest.approx(0.5 * (2 + 2) * 1 + 0.5 * (2 + 0) * 2)  # 4
    c_et, c_mt = cost_of_transport(tau, omega, t, distance=2.0, mass=10.0, g=10.0)
    assert c_et == pytest.approx(17.5 / 200.0)
    assert c_mt == pytest.approx(4.0 / 200.0)


def test_constant_power_and_default_g():
    t = np.linspace(0, 2, 201)
    tau = np.full((201, 3), 5.0)
    omega = np.full((201, 3), -2.0)  # every joint absorbs 10 W
    e_m, e_mp = energy(tau, omega, t)
    assert e_m == pytest.approx(60.0)
    assert e_mp == 0.0
    c_et, c_mt = cost_of_transport(tau, omega, t, 1.0, 65.0)
    assert c_et == pytest.approx(60.0 / (65.0 * 9.81 * 1.0))
    assert c_mt == 0.0


def test_sinusoid_converges():
    t = np.linspace(0, 1, 2001)
    w = 2 * np.pi
    tau = np.sin(w * t)[:, None]
    omega = np.cos(w * t)[:, None]  # p = sin(2wt)/2: int |p| = 1/pi over one period, int p+ = 1/(2 pi)
    e_m, e_mp = energy(tau, omega, t)
    assert e_m == pytest.approx(1 / np.pi, rel=1e-5)
    assert e_mp == pytest.approx(1 / (2 * np.pi), rel=1e-5)


@pytest.mark.parametrize("kw", [dict(distance=0.0, mass=1.0), dict(distance=1.0, mass=-1.0)])
def test_bad_scalars(kw):
    with pytest.raises(ValueError, match="must be > 0"):
        cost_of_transport(np.ones((2, 1)), np.ones((2, 1)), [0, 1], **kw)


def test_bad_shapes():
    with pytest.raises(ValueError, match="must both be"):
        energy(np.ones((3, 2)), np.ones((3, 1)), [0, 1, 2])
    with pytest.raises(ValueError, match="samples"):
        energy(np.ones((3, 2)), np.ones((3, 2)), [0, 1])
    with pytest.raises(ValueError, match="non-decreasing"):
        energy(np.ones((3, 2)), np.ones((3, 2)), [0, 2, 1])
