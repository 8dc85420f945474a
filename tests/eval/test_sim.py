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


def test_reset_after_a_fall_reads_the_new_contacts(sim, robot):
    """Contacts after a reset are those of the reset state, not of the fallen robot before it
    (PyBullet keeps the last step's contact points until the next step)."""
    s = np.sqrt(0.5)
    sim.reset(base_pos=[0.0, 0.0, 0.15], base_quat=[s, 0.0, s, 0.0])  # lying on the floor
    for _ in range(20):
        sim.step(np.zeros(robot.nu))
    assert sim.contacts()[2]  # the body touches the floor
    sim.reset()
    assert not sim.contacts()[2]  # standing (2 mm above the floor): no body contact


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


def test_sole_positions_match_the_model(sim, robot):
    """The harness's sole positions are the model's sole frames (Pinocchio FK of the same state)."""
    import pinocchio

    from gaitopt.robot.pinmodel import build_model, frame_id
    from gaitopt.robot.rotations import matrix_to_euler_zyx, quat_to_matrix

    rng = np.random.default_rng(5)
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    pos = np.array([0.4, 0.1, 1.2])
    q = rng.uniform(robot.q_min, robot.q_max)
    sim.set_state(pos, quat, q, np.zeros(robot.nu), np.zeros(3), np.zeros(3))
    soles = sim.state().soles
    model, data = build_model(robot)
    ypr = matrix_to_euler_zyx(quat_to_matrix(quat))
    pinocchio.framesForwardKinematics(model, data, np.concatenate([pos, ypr, q]))
    for s, name in enumerate(robot.sole_frames):
        assert np.allclose(soles[s], data.oMf[frame_id(model, name)].translation, atol=1e-6), name


def test_walk_window_is_scored_against_human_walking(robot):
    """A walk of the shipped gait3 policy in PyBullet, scored by gaitopt.gaits.naturalness through
    the eval wrapper: finite figures, and a step length that matches speed x step time."""
    import os

    from eval.experiments.common import get_controller as make
    from eval.experiments.common import get_sim
    from eval.experiments.naturalness import human_figures

    policy = os.path.join(os.path.dirname(robot.params_path), "policies", "gait3")
    sim = get_sim(None)
    ctrl = make(f"policy:{policy}", None, None, "weights")
    log = run_episode(sim, ctrl, lambda t: np.array([0.5, 0.0, 0.0]), 6.0, stop_on_fall=True)
    sim.close()
    assert not np.isfinite(log["fall_time"])
    w = log["t"] >= 2.0
    h = human_figures(
        robot, {k: v[w] for k, v in log.items() if isinstance(v, np.ndarray) and len(v) == len(w)}, ctrl.rate_hz, 0.5
    )
    assert h["targets_judged"] == 11 and 0 <= h["targets_met"] <= 11
    for k in ("pelvis_roll_p2p", "step_width", "cadence", "hip_rms"):
        assert h[k] is not None and h[k] > 0, k
    step_time = 60.0 / h["cadence"]
    assert h["step_length"] == pytest.approx(0.5 * step_time, rel=0.3)


def test_feet_and_torso_are_found_from_the_robot_not_its_names():
    """The feet are the links the soles hang from and the torso the parent of the left shoulder:
    humanoid23's left_foot / right_foot / chest, found by the kinematic tree."""
    from eval.experiments.common import get_sim

    sim = get_sim(None)
    name = {i: n for n, i in sim.link_index.items()}
    assert [name[f] for f in sim.feet] == ["left_foot", "right_foot"]
    assert name[sim.torso] == "chest"
