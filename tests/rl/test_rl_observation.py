"""Observation layout and construction (engine-agnostic numpy module)."""

import math

import numpy as np

from rl.observation import (
    ObservationScales,
    build_observation,
    layout_slices,
    observation_layout,
    observation_size,
    projected_gravity,
    quat_rotate,
    quat_rotate_inverse,
)


def test_layout_is_derived():
    layout = observation_layout(23)
    assert [n for n, _ in layout] == [
        "clock",
        "base_lin_vel",
        "base_ang_vel",
        "projected_gravity",
        "command",
        "joint_pos",
        "joint_vel",
        "prev_action",
    ]
    assert observation_size(layout) == 15 + 3 * 23
    assert observation_size(observation_layout(5)) == 30


def test_rotations():
    yaw90 = np.array([[math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4)]])
    # world x seen from a body yawed +90 deg is body -y
    np.testing.assert_allclose(quat_rotate_inverse(yaw90, np.array([[1.0, 0, 0]])), [[0, -1, 0]], atol=1e-12)
    rng = np.random.default_rng(1)
    q = rng.normal(size=(10, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    v = rng.normal(size=(10, 3))
    np.testing.assert_allclose(quat_rotate(q, quat_rotate_inverse(q, v)), v, atol=1e-12)
    roll90 = np.array([[math.cos(math.pi / 4), math.sin(math.pi / 4), 0, 0]])
    np.testing.assert_allclose(projected_gravity(roll90), [[0, -1, 0]], atol=1e-12)
    np.testing.assert_allclose(projected_gravity(np.array([[1.0, 0, 0, 0]])), [[0, 0, -1]])


def test_build_observation_blocks():
    n = 4
    yaw90 = np.array([[math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4)]] * 2)
    stand = np.array([0.1, 0.2, 0.3, 0.4])
    s = ObservationScales()
    obs = build_observation(
        base_quat=yaw90,
        base_lin_vel_world=np.array([[1.0, 0, 0.5]] * 2),
        base_ang_vel_body=np.array([[0.0, 0, 2.0]] * 2),
        joint_q=np.array([[0.1, 0.2, 0.3, 0.4], [0.2, 0.2, 0.3, 0.4]]),
        joint_dq=np.full((2, n), 10.0),
        command=np.array([[0.5, -0.2, 1.0]] * 2),
        phase=np.array([0.25, 0.0]),
        prev_action=np.array([[1.0, -1.0, 0.0, 0.5]] * 2),
        standing_q=stand,
    )
    assert obs.dtype == np.float32 and obs.shape == (2, 15 + 3 * n)
    sl = layout_slices(observation_layout(n))
    np.testing.assert_allclose(obs[0, sl["clock"]], [0.25, 1.0, 0.0], atol=1e-6)
    np.testing.assert_allclose(obs[1, sl["clock"]], [0.0, 0.0, 1.0], atol=1e-6)
    np.testing.assert_allclose(obs[0, sl["base_lin_vel"]], np.array([0, -1, 0.5]) * s.lin_vel, atol=1e-6)
    np.testing.assert_allclose(obs[0, sl["base_ang_vel"]], [0, 0, 2.0 * s.ang_vel], atol=1e-6)
    np.testing.assert_allclose(obs[0, sl["projected_gravity"]], [0, 0, -1], atol=1e-6)
    np.testing.assert_allclose(obs[0, sl["command"]], [0.5 * s.lin_vel, -0.2 * s.lin_vel, s.ang_vel], atol=1e-6)
    np.testing.assert_allclose(obs[0, sl["joint_pos"]], 0.0, atol=1e-7)
    np.testing.assert_allclose(obs[1, sl["joint_pos"]], [0.1, 0, 0, 0], atol=1e-6)
    np.testing.assert_allclose(obs[0, sl["joint_vel"]], 10.0 * s.joint_vel, atol=1e-6)
    np.testing.assert_allclose(obs[0, sl["prev_action"]], [1.0, -1.0, 0.0, 0.5])


def test_clip():
    obs = build_observation(
        np.array([[1.0, 0, 0, 0]]),
        np.zeros((1, 3)),
        np.zeros((1, 3)),
        np.zeros((1, 2)),
        np.full((1, 2), 1e6),
        np.zeros((1, 3)),
        np.zeros(1),
        np.zeros((1, 2)),
        np.zeros(2),
        ObservationScales(clip=5.0),
    )
    assert obs.max() == 5.0
