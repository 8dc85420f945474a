"""The harness: impulses, state conventions, the standing controller under pushes."""

import numpy as np
import pytest

from eval.controllers import StandController
from eval.experiments.common import run_episode


def test_linear_impulse_momentum_change_free_body(sim):
    """A linear impulse spread over 0.1 s changes the free robot's momentum by J (1 %)."""
    p = sim.p
    p.setGravity(0, 0, 0, physicsClientId=sim.cid)
    sim.reset(base_pos=[0, 0, 3.0])
    lin0, ang0 = sim.momentum()
    J = np.array([30.0, -12.0, 8.0])
    sim.schedule_impulse("chest", linear_impulse=J, duration=0.1)
    for _ in range(150):  # joints held by PD (internal torques); 0.15 s > the impulse
        sim.step(sim.robot.standing_q, steps=1)
    lin1, _ = sim.momentum()
    assert np.linalg.norm(lin1 - lin0 - J) <= 0.01 * np.linalg.norm(J)


def test_angular_impulse_momentum_change_free_body(sim):
    """A pure torque impulse changes the angular momentum about the CoM by L (1 %) and not the linear."""
    sim.p.setGravity(0, 0, 0, physicsClientId=sim.cid)
    sim.reset(base_pos=[0, 0, 3.0])
    lin0, ang0 = sim.momentum()
    L = np.array([2.0, -3.0, 1.5])
    sim.schedule_impulse("chest", angular_impulse=L, duration=0.1)
    for _ in range(100):  # joints held by PD: the body rotates almost rigidly
        sim.step(sim.robot.standing_q, steps=1)
    lin1, ang1 = sim.momentum()
    assert np.linalg.norm(ang1 - ang0 - L) <= 0.01 * np.linalg.norm(L)
    assert np.linalg.norm(lin1 - lin0) < 0.05  # N s; 0.1 % of the linear test's impulse


def test_state_roundtrip(sim, robot):
    """set_state / state agree in the rl.observation conventions (wxyz, lin vel world, ang vel body)."""
    rng = np.random.default_rng(3)
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    pos, v, w = np.array([0.3, -0.2, 1.7]), rng.normal(size=3), rng.normal(size=3)
    q = rng.uniform(robot.q_min, robot.q_max)
    dq = rng.normal(size=robot.nu)
    sim.set_state(pos, quat, q, dq, v, w)
    st = sim.state(with_com=False)
    assert np.allclose(st.base_pos, pos, atol=1e-9)
    assert np.allclose(st.base_quat * np.sign(st.base_quat[0] * quat[0]), quat, atol=1e-9)
    assert np.allclose(st.base_lin_vel, v, atol=1e-9)
    assert np.allclose(st.base_ang_vel, w, atol=1e-9)
    assert np.allclose(st.q, q, atol=1e-9) and np.allclose(st.dq, dq, atol=1e-9)


@pytest.mark.parametrize("J,survives", [(8.0, True), (150.0, False)])
def test_stand_controller_pushes(sim, robot, J, survives):
    """PD standing survives a small push on the torso and falls under a huge one."""
    ctrl = StandController(robot)
    done = {}

    def on_control(t, state):
        if t >= 0.5 and not done:
            sim.schedule_impulse("chest", linear_impulse=[J, 0, 0], duration=0.1)
            done["t"] = t

    log = run_episode(sim, ctrl, lambda t: np.zeros(3), 2.5, on_control=on_control)
    assert done
    assert np.isfinite(log["fall_time"]) != survives
