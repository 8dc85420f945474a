"""THE mirror map (gaitopt.robot.mirror): the rule, its state / wrench mirrors, and the C++ core agreeing."""

from __future__ import annotations

import numpy as np
import pytest

from gaitopt.robot import load_robot
from gaitopt.robot.errors import RobotError
from gaitopt.robot.mirror import (
    BASE_SIGN,
    JointMirror,
    joint_mirror,
    mirror_state,
    mirror_states,
    mirror_wrench,
    partner,
)

ROBOTS = ["robots/humanoid23", "robots/rabbit"]


def test_partner_is_by_prefix():
    assert partner("left_hip_roll") == "right_hip_roll" and partner("right_knee") == "left_knee"
    assert partner("torso_yaw") == "torso_yaw"
    assert partner("upper_left_thing") == "upper_left_thing"  # "left" inside a name is not a side


def test_sign_is_by_axis():
    m = joint_mirror(["left_a", "right_a", "waist"], ["x", "x", "y"])
    np.testing.assert_array_equal(m.perm, [1, 0, 2])
    np.testing.assert_array_equal(m.sign, [-1, -1, 1])
    with pytest.raises(RobotError, match="no mirror partner"):
        joint_mirror(["left_a"], ["y"])


@pytest.mark.parametrize("robot", ROBOTS)
def test_spec_holds_the_map(robot):
    spec = load_robot(robot)
    m = joint_mirror(spec.joint_names, spec.joint_axes)
    np.testing.assert_array_equal(spec.mirror_perm, m.perm)
    np.testing.assert_array_equal(spec.mirror_sign, m.sign)
    q = np.random.default_rng(0).normal(size=(3, spec.nu))
    np.testing.assert_allclose(spec.mirror(spec.mirror(q)), q)  # an involution
    np.testing.assert_allclose(JointMirror(spec.mirror_perm, spec.mirror_sign).joints(q), spec.mirror(q))


@pytest.mark.parametrize("robot", ROBOTS)
def test_cpp_core_uses_the_same_map(robot):
    core = pytest.importorskip("gaitopt._core")
    spec = load_robot(robot)
    m = core.MirrorMap.from_joint_names(list(spec.joint_names))
    np.testing.assert_array_equal(np.asarray(m.perm), spec.mirror_perm)
    np.testing.assert_array_equal(np.asarray(m.sign), spec.mirror_sign)
    x = np.random.default_rng(1).normal(size=6 + spec.nu)
    np.testing.assert_allclose(np.asarray(m.state(x)), mirror_states(spec, x))
    w = np.arange(6.0)
    np.testing.assert_allclose(np.asarray(core.MirrorMap.wrench(w)), mirror_wrench(w))


def test_state_mirror():
    spec = load_robot()
    q = np.random.default_rng(2).normal(size=6 + spec.nu)
    qm, vm = mirror_state(spec, q, 2 * q)
    np.testing.assert_allclose(qm[:6], q[:6] * BASE_SIGN)
    np.testing.assert_allclose(qm[6:], spec.mirror(q[6:]))
    np.testing.assert_allclose(vm, 2 * qm)
    np.testing.assert_allclose(spec.mirror_states(qm), q)
