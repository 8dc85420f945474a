"""Reward terms against hand-computed values (paper Table II, Eq. 1-2)."""

import math

import numpy as np
import pytest

from rl import rewards as R


def test_imitation_joints_eq1():
    q = np.array([[0.1, 0.2, -0.3], [0.0, 0.0, 0.0]])
    q_ref = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    # sum of squares 0.01 + 0.04 + 0.09 = 0.14 ; exp(-0.14 / 0.2)
    np.testing.assert_allclose(R.imitation_joints(q, q_ref, np.array([0.7, -2.0])), [math.exp(-0.7), 1.0])


def test_imitation_fades_with_the_commanded_yaw_rate():
    q = np.array([[0.1, 0.2, -0.3]] * 3)
    yaw = np.array([0.0, 1.0, -2.0])  # 1 / (1 + (w / 1)^2) = 1, 1/2, 1/5
    np.testing.assert_allclose(
        R.imitation_joints(q, np.zeros_like(q), yaw, turn_rate=1.0), math.exp(-0.7) * np.array([1.0, 0.5, 0.2])
    )
    feet, ref = np.zeros((3, 2, 3)), np.full((3, 2, 3), 0.01)
    np.testing.assert_allclose(
        R.imitation_feet(feet, ref, yaw, turn_rate=2.0),
        math.exp(-2 * math.sqrt(3e-4) / 0.1) * np.array([1.0, 0.8, 0.5]),
    )


def test_imitation_feet_eq2_uses_euclidean_distance_per_foot():
    feet = np.zeros((1, 2, 3))
    ref = np.array([[[0.03, 0.04, 0.0], [0.0, 0.0, 0.01]]])  # distances 0.05 and 0.01
    np.testing.assert_allclose(R.imitation_feet(feet, ref, np.zeros(1)), [math.exp(-0.06 / 0.1)])


def test_tracking_terms():
    cmd = np.array([[1.0, 0.0], [0.5, 0.5]])
    vel = np.array([[0.7, 0.4], [0.5, 0.5]])  # error norm 0.5, 0
    np.testing.assert_allclose(R.tracking_lin_vel(cmd, vel, sigma=0.25), [math.exp(-2.0), 1.0])
    np.testing.assert_allclose(R.tracking_ang_vel(np.array([1.0]), np.array([0.5]), sigma=0.25), [math.exp(-2.0)])


def test_no_fly_is_single_support_indicator():
    f = np.array([[0.0, 0.0], [50.0, 0.0], [0.0, 300.0], [20.0, 30.0], [0.05, 10.0]])
    np.testing.assert_array_equal(R.no_fly(f, threshold=0.1), [0, 1, 1, 0, 1])


def test_feet_air_time_paid_at_touchdown_when_commanded():
    air = np.array([[0.7, 0.2], [0.7, 0.2]])
    first = np.array([[True, False], [True, False]])
    cmd = np.array([[0.5, 0.0], [0.05, 0.0]])  # second: |command| < 0.1 -> 0
    np.testing.assert_allclose(R.feet_air_time(air, first, cmd, target=0.5), [0.2, 0.0])
    both = R.feet_air_time(np.array([[0.3, 0.6]]), np.array([[True, True]]), cmd[:1], target=0.5)
    np.testing.assert_allclose(both, [-0.2 + 0.1])


def test_action_rate_and_torques():
    np.testing.assert_allclose(R.action_rate(np.array([[1.0, 2.0]]), np.array([[0.5, 0.0]])), [0.25 + 4.0])
    np.testing.assert_allclose(R.torques(np.array([[3.0, -4.0]])), [25.0])


def test_action_smoothness_charges_chatter_not_steady_motion():
    a = np.array([[1.0, 2.0]])
    np.testing.assert_allclose(R.action_smoothness(a, np.array([[0.5, 0.0]]), np.array([[0.0, 1.0]])), [0.0 + 9.0])
    t = np.arange(50) / 50.0
    stride, chatter = np.sin(2 * np.pi * t)[:, None], 0.05 * (-1.0) ** np.arange(50)[:, None]
    cost = [R.action_smoothness(x[2:], x[1:-1], x[:-2]).mean() for x in (stride, chatter)]
    assert cost[1] > 100 * cost[0]  # 5 % of the stride's amplitude as chatter costs 100 x the stride


def test_motor_velocity_limit():
    dq = np.array([[9.5, -12.0, 1.0]])
    vmax = np.array([10.0, 10.0, 10.0])  # soft 0.9 -> 9: excess 0.5, 3, 0
    np.testing.assert_allclose(R.motor_velocity_limit(dq, vmax, soft=0.9), [3.5])


def test_motor_position_limit_soft_range():
    qmin, qmax = np.array([-1.0, 0.0]), np.array([1.0, 2.0])
    # soft 0.9: ranges [-0.9, 0.9] and [0.1, 1.9]
    q = np.array([[0.95, 0.0], [0.0, 1.0], [-1.0, 2.0]])
    np.testing.assert_allclose(R.motor_position_limit(q, qmin, qmax, soft=0.9), [0.05 + 0.1, 0.0, 0.1 + 0.1])


def test_orientation_and_lin_vel_z_and_termination():
    g = np.array([[0.0, 0.0, -1.0], [0.6, 0.0, -0.8]])
    np.testing.assert_allclose(R.orientation(g), [0.0, 0.36])
    np.testing.assert_allclose(R.lin_vel_z(np.array([-0.5])), [0.25])
    np.testing.assert_array_equal(R.termination(np.array([True, False])), [1.0, 0.0])


def test_combine_weights_dt_and_positive_clip():
    terms = {
        "tracking_lin_vel": np.array([1.0, 0.1]),
        "torques": np.array([100.0, 100.0]),
        "termination": np.array([0.0, 1.0]),
    }
    w = {"tracking_lin_vel": 2.0, "torques": -0.01, "termination": -30.0}
    total, weighted = R.combine(terms, w, dt=0.02, only_positive=True)
    # env0: 0.02*(2 - 1) = 0.02 ; env1: 0.02*(0.2 - 1) < 0 -> 0, then -30*0.02
    np.testing.assert_allclose(total, [0.02, -0.6])
    np.testing.assert_allclose(weighted["torques"], [-0.02, -0.02])
    total2, _ = R.combine(terms, w, dt=0.02, only_positive=False)
    np.testing.assert_allclose(total2, [0.02, 0.02 * (0.2 - 1.0) - 0.6])


def test_every_table_ii_row_has_a_term():
    expected = {
        "imitation_joints",
        "imitation_feet",
        "tracking_lin_vel",
        "tracking_ang_vel",
        "no_fly",
        "feet_air_time",
        "action_rate",
        "motor_velocity_limit",
        "termination",
        "motor_position_limit",
        "orientation",
        "lin_vel_z",
        "torques",
    }
    shaping = {
        "alive",
        "ang_vel_xy",
        "base_height",
        "feet_contact_phase",
        "feet_swing_height",
        "feet_slip",
        "feet_distance",
        "joint_deviation",
        "imitation_com_vel",
        "action_smoothness",
    }
    assert set(R.TERMS) == expected | shaping


def test_com_velocity_imitation_kernel():
    ref = np.array([[0.5, 0.1, 0.02], [0.5, 0.0, 0.0]])
    vel = np.array([[0.5, 0.1], [0.2, 0.4]])
    got = R.imitation_com_vel(vel, ref, sigma=0.25, kernel="square")
    np.testing.assert_allclose(got, [1.0, math.exp(-(0.3**2 + 0.4**2) / 0.25)], rtol=1e-12)
    assert "imitation_com_vel" in R.IMITATION_TERMS  # reads the library: needs_library


def test_tracking_square_kernel():
    cmd, vel = np.array([[1.0, 0.0]]), np.array([[0.7, 0.4]])  # error norm 0.5
    np.testing.assert_allclose(R.tracking_lin_vel(cmd, vel, sigma=0.25, kernel="square"), [math.exp(-1.0)])
    np.testing.assert_allclose(R.tracking_ang_vel(np.array([1.0]), np.array([0.0]), 0.25, "square"), [math.exp(-4.0)])
    with pytest.raises(ValueError, match="kernel"):
        R.tracking_lin_vel(cmd, vel, kernel="cubic")


def test_stance_mask_follows_the_library_phase_convention():
    # phase 0 starts the right stance (docs/gait-format.md): right foot in [0, 0.5), left in [0.5, 1)
    ph = np.array([0.25, 0.75, 0.01, 0.52, 0.25])
    standing = np.array([False, False, False, False, True])
    m = R.stance_mask(ph, standing, double_support=0.05)
    np.testing.assert_array_equal(m, [[False, True], [True, False], [True, True], [True, True], [True, True]])


def test_feet_contact_phase_scores_matches():
    contact = np.array([[False, True], [True, True], [True, False]])
    stance = np.array([[False, True], [False, True], [False, True]])
    np.testing.assert_allclose(R.feet_contact_phase(contact, stance), [1.0, 0.35, -0.3])


def test_feet_terms():
    z = np.array([[0.08, 0.0], [0.03, 0.1]])
    stance = np.array([[False, True], [False, False]])  # the clock's schedule, not the measured contact
    np.testing.assert_allclose(R.feet_swing_height(z, stance, target=0.08), [0.0, 0.05**2 + 0.02**2])
    v = np.array([[[0.1, 0.2], [1.0, 0.0]]])
    np.testing.assert_allclose(R.feet_slip(v, np.array([[True, False]])), [0.05])
    np.testing.assert_allclose(R.feet_distance(np.array([0.1, 0.2, 0.5]), 0.14, 0.35), [0.04, 0.0, 0.15])


def test_posture_and_base_terms():
    np.testing.assert_allclose(
        R.joint_deviation(np.array([[0.1, -0.2]]), np.array([0.0, 0.1]), np.array([0, 1])), [0.4]
    )
    np.testing.assert_allclose(R.base_height(np.array([0.9, 1.0]), 1.0, fraction=0.95), [0.0025, 0.0025])
    np.testing.assert_allclose(R.ang_vel_xy(np.array([[1.0, 2.0, 5.0]])), [5.0])
    np.testing.assert_array_equal(R.alive(np.zeros(3)), [1.0, 1.0, 1.0])
