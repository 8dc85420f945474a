"""The walking controller eval.controllers.step: its LIP / ALIP placement law against the
closed-form pendulum, and in PyBullet a short walk that does not fall and a push it recovers
from (measured with the benchmark's harness)."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from eval.controllers import alip

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LIBRARY = os.path.join(ROOT, "robots", "humanoid23", "library.h5")


def _integrate(x, v, tau, w, n=20000):
    dt = tau / n
    for _ in range(n):  # semi-implicit Euler of x'' = w^2 x
        v += w * w * x * dt
        x += v * dt
    return x, v


def test_predict_is_the_pendulum_solution():
    w = alip.omega(0.9)
    assert w == pytest.approx(math.sqrt(9.81 / 0.9))
    xT, vT = alip.predict(np.array([0.05, -0.1]), np.array([0.3, 0.2]), 0.35, w)
    for i, (x0, v0) in enumerate(((0.05, 0.3), (-0.1, 0.2))):
        xi, vi = _integrate(x0, v0, 0.35, w)
        assert xT[i] == pytest.approx(xi, abs=1e-4) and vT[i] == pytest.approx(vi, abs=1e-4)


@pytest.mark.parametrize("T,v,width", [(0.3, 0.5, 0.18), (0.4, -0.8, 0.2), (0.35, 1.2, 0.15)])
def test_nominal_orbits_give_the_textbook_footholds(T, v, width):
    """On the period-one orbit of speed v the deadbeat foothold is v T / 2 ahead of the CoM and a
    step from -vT/2 ends at +vT/2 with the orbit's velocity; the sway orbit's foothold is w/2
    to the side, and its mid-stance offset has zero velocity on the same orbit."""
    w = alip.omega(0.88)
    vend = alip.orbit_end_velocity(v, T, w)
    xT, vT = alip.predict(-0.5 * v * T, vend, T, w)
    assert xT == pytest.approx(0.5 * v * T) and vT == pytest.approx(vend)
    assert alip.placement(vend, vend, T, w) == pytest.approx(0.5 * v * T)
    vs = alip.sway_end_velocity(width, T, w)
    # the sway step: from +w/2 with velocity -vs back to +w/2 with +vs
    yT, vyT = alip.predict(0.5 * width, -vs, T, w)
    assert yT == pytest.approx(0.5 * width) and vyT == pytest.approx(vs)
    # the next foot (on the side the CoM moves to) at w/2 from the CoM ends the next step at -vs
    assert alip.placement(vs, -vs, T, w) == pytest.approx(0.5 * width)
    y0 = alip.sway_start_offset(width, T, w)
    assert vyT**2 - (w * 0.5 * width) ** 2 == pytest.approx(-((w * y0) ** 2))
    # deadbeat: any touchdown velocity is brought to the target after one step
    for v_T in (vend - 0.3, vend + 0.4):
        u = alip.placement(v_T, vend, T, w)
        assert alip.predict(-u, v_T, T, w)[1] == pytest.approx(vend)


def test_alip_velocity_of_a_point_mass_is_its_velocity():
    com, v = np.array([0.1, -0.05, 0.9]), np.array([0.4, -0.2, 0.0])
    assert np.allclose(alip.alip_velocity(com, v, np.zeros(3), np.zeros(3), 60.0, 0.9), v[:2])
    # a spinning body forward about y adds L_y / (m H)
    assert alip.alip_velocity(com, v, np.array([0.0, 5.4, 0.0]), np.zeros(3), 60.0, 0.9)[0] == pytest.approx(0.5)


pytestmark_sim = pytest.mark.skipif(not os.path.isfile(LIBRARY), reason="bundled library missing")


def _run(cmd, duration, push=None):
    from eval.controllers import make_controller
    from eval.experiments.common import get_sim, run_episode
    from gaitopt.robot import load_robot

    sim = get_sim(None)
    ctrl = make_controller("step", load_robot(), library=LIBRARY)
    done = {}

    def on_control(t, state):
        if push is not None and "t" not in done and t >= push[0]:
            sim.schedule_impulse("chest", push[1], None, 0.1)
            done["t"] = t

    log = run_episode(sim, ctrl, lambda t: np.asarray(cmd, float), duration, on_control=on_control)
    return log, ctrl


@pytestmark_sim
def test_short_walk_does_not_fall_and_moves_forward():
    log, ctrl = _run((0.5, 0.0, 0.0), 5.0)
    assert not np.isfinite(log["fall_time"]), log["fall_reason"]
    assert ctrl.touchdowns >= 8  # stance is switched on measured touchdowns
    late = log["t"] >= 3.5
    v = np.mean(log["v_heading"][late], axis=0)
    assert 0.2 < v[0] < 0.8 and abs(v[1]) < 0.2, v


@pytestmark_sim
def test_recovers_from_a_push_while_stepping_in_place():
    """A 20 N s forward shove on the chest (0.1 s) while stepping in place: no fall, and the
    placement brings the speed back near 0 within 2.5 s."""
    log, ctrl = _run((0.0, 0.0, 0.0), 5.0, push=(2.0, (20.0, 0.0, 0.0)))
    assert not np.isfinite(log["fall_time"]), log["fall_reason"]
    after = (log["t"] > 2.0) & (log["t"] < 2.6)
    assert np.max(log["v_heading"][after, 0]) > 0.2  # the push moved it
    late = log["t"] >= 4.5
    assert abs(np.mean(log["v_heading"][late, 0])) < 0.25
