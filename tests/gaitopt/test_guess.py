"""gaitopt.guess: the IK walking initial guess hits its targets and is a consistent cycle."""

import numpy as np
import pinocchio
import pytest

from gaitopt.guess import walking_guess
from gaitopt.robot import load_robot
from gaitopt.robot.mirror import mirror_state
from gaitopt.robot.pinmodel import NB, build_model, frame_id

VX, VY, T, N = 0.4, 0.1, 0.4, 21


@pytest.fixture(scope="module")
def spec():
    return load_robot()


@pytest.fixture(scope="module")
def guess(spec):
    return walking_guess(spec, VX, VY, T, N)


@pytest.fixture(scope="module")
def md(spec):
    return build_model(spec)


def _sole(md, spec, q, side):
    model, data = md
    pinocchio.framesForwardKinematics(model, data, q)
    M = data.oMf[frame_id(model, spec.sole_frames[0 if side == "left" else 1])]
    return M.translation.copy(), M.rotation.copy()


def test_fast_and_converged(guess):
    assert guess["time"] < 5.0
    assert guess["ik_converged"]
    assert guess["ik_residual"] < 1e-8


def test_shapes_and_times(spec, guess):
    nq = NB + spec.nu
    for d in (0, 1):
        D = guess[f"domain{d}"]
        assert D["t"].shape == (N,)
        for k in ("q", "v", "a"):
            assert D[k].shape == (N, nq)
        assert D["u"].shape == (N, spec.nu) and D["wrench"].shape == (N, 6)
        np.testing.assert_allclose(D["t"][[0, -1]], [0.0, T])  # from the domain start
    assert guess["domain0"]["stance"] == "right" and guess["domain1"]["stance"] == "left"


def test_soles_hit_targets_and_stay_flat(spec, guess, md):
    for d in (0, 1):
        D = guess[f"domain{d}"]
        for side in ("left", "right"):
            for k in range(N):
                p, R = _sole(md, spec, D["q"][k], side)
                np.testing.assert_allclose(p, D["sole_targets"][side][k], atol=1e-4)
                np.testing.assert_allclose(R, np.eye(3), atol=1e-6)
        stance = D["sole_targets"][D["stance"]]
        np.testing.assert_allclose(stance, np.tile(stance[0], (N, 1)), atol=1e-12)  # fixed
        assert np.all(stance[:, 2] == 0.0)
        swing = D["sole_targets"]["left" if D["stance"] == "right" else "right"]
        assert swing[N // 2, 2] == pytest.approx(0.05)  # clearance at mid-step (odd N)
        assert swing[0, 2] == 0.0 and swing[-1, 2] == 0.0 and np.all(swing[:, 2] >= 0)


def test_joint_limits(spec, guess):
    for d in (0, 1):
        qj = guess[f"domain{d}"]["q"][:, NB:]
        assert np.all(qj >= np.asarray(spec.q_min) - 1e-12)
        assert np.all(qj <= np.asarray(spec.q_max) + 1e-12)


def test_domains_connect_and_cycle(spec, guess, md):
    D0, D1 = guess["domain0"], guess["domain1"]
    for side in ("left", "right"):  # domain0 ends where domain1 starts
        np.testing.assert_allclose(
            _sole(md, spec, D0["q"][-1], side)[0], _sole(md, spec, D1["q"][0], side)[0], atol=1e-9
        )
    np.testing.assert_allclose(D0["q"][-1], D1["q"][0], atol=1e-8)
    # step lengths: the swing foot lands (vx T, vy T) + stance width from the stance foot
    pl = _sole(md, spec, D0["q"][-1], "left")[0]
    pr = _sole(md, spec, D0["q"][-1], "right")[0]
    assert pl[0] - pr[0] == pytest.approx(VX * T, abs=1e-6)
    width = 2 * 0.09  # hip spacing of humanoid23 = nominal stance width of the standing pose
    assert pl[1] - pr[1] == pytest.approx(width + VY * T, abs=1e-6)
    # after the cycle the state repeats, translated by the stride
    dq = D1["q"][-1] - D0["q"][0]
    np.testing.assert_allclose(dq[:2], [2 * VX * T, 2 * VY * T], atol=1e-9)
    np.testing.assert_allclose(dq[2:], 0.0, atol=1e-8)


def test_average_velocity(guess):
    D0, D1 = guess["domain0"], guess["domain1"]
    period = (D0["t"][-1] - D0["t"][0]) + (D1["t"][-1] - D1["t"][0])
    vel = (D1["q"][-1, :2] - D0["q"][0, :2]) / period
    np.testing.assert_allclose(vel, [VX, VY], atol=1e-9)
    # the base x velocity is the command throughout (no sway in x)
    np.testing.assert_allclose(D0["v"][:, 0], VX, atol=1e-9)


def test_finite_differences_consistent(guess):
    for d in (0, 1):
        D = guess[f"domain{d}"]
        h = np.diff(D["t"])[:, None]
        # central differences at interior nodes
        np.testing.assert_allclose(D["v"][1:-1], (D["q"][2:] - D["q"][:-2]) / (2 * h[1:]), atol=1e-10)
        np.testing.assert_allclose(D["a"][1:-1], (D["v"][2:] - D["v"][:-2]) / (2 * h[1:]), atol=1e-8)


def test_inverse_dynamics_exact(spec, guess, md):
    model, data = md
    B = np.zeros((model.nv, spec.nu))
    B[NB:] = np.eye(spec.nu)
    for d in (0, 1):
        D = guess[f"domain{d}"]
        f = frame_id(model, spec.sole_frames[1 if D["stance"] == "right" else 0])
        for k in (0, N // 2, N - 1):
            J = pinocchio.computeFrameJacobian(model, data, D["q"][k], f, pinocchio.ReferenceFrame.LOCAL)
            tau = pinocchio.rnea(model, data, D["q"][k], D["v"][k], D["a"][k])
            np.testing.assert_allclose(tau, B @ D["u"][k] + J.T @ D["wrench"][k], atol=1e-8)
        assert np.all(D["wrench"][:, 2] > 0)  # the stance foot pushes on the ground


def test_mirror_symmetric_for_vy0(spec):
    g = walking_guess(spec, 0.3, 0.0, 0.35, 11)
    D0, D1 = g["domain0"], g["domain1"]
    for k in range(11):
        qm, vm = mirror_state(spec, D0["q"][k], D0["v"][k])
        qm[0] += 0.3 * 0.35
        np.testing.assert_allclose(D1["q"][k], qm, atol=1e-8)
        np.testing.assert_allclose(D1["v"][k], vm, atol=1e-6)


def test_bad_arguments(spec):
    with pytest.raises(ValueError, match="nodes"):
        walking_guess(spec, 0.3, 0.0, 0.4, 2)
    with pytest.raises(ValueError, match="step_time"):
        walking_guess(spec, 0.3, 0.0, -1.0, 10)
