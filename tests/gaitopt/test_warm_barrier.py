"""Warm starts at a new command: the barrier strategy (GaitOptions.warm_mu_strategy /
warm_mu_init) and the watchdog (warm_watchdog_trigger / warm_watchdog_trials) change
Ipopt's path, not the problem: both strategies reach a verified gait
at the new command, in the same neighbourhood of torque cost (the gait NLP has nearby local
minima: here the monotone run ends 2 % cheaper, at N = 10 both end within 0.1 %)."""

from __future__ import annotations

import pytest

from gaitopt import _core as C
from gaitopt import solve as S
from gaitopt.robot import load_robot
from gaitopt.verify import verify_gait

NODES = 12
# A re-solve at the same command takes the monotone strategy from min(warm_mu_init, 1e-9):
# tests/gaitopt/test_cli_solve.py.


def _problem(spec, **over):
    # the earlier formulation (style torque, steps <= 0.8 s): the Ipopt paths measured in docs/hzd.md
    opts = S.make_options(C, spec, {"nodes": NODES, "phase": "time", "style": "torque", "max_step_time": 0.8, **over})
    return C.GaitProblem(C.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature), opts), opts


def _assert_verified(spec, opts, *results):
    """Each result converged, was not restarted by the stall guard, and passes verify."""
    for r in results:
        assert r.success and not r.retried, (r.status, r.worst_constraint)
        gait = S.result_to_gait(r, spec)
        gait["options"] = S.options_dict(opts)
        assert verify_gait(gait, spec).ok


@pytest.fixture(scope="module")
def setup():
    spec = load_robot()
    problem, opts = _problem(spec)
    src = problem.solve(0.3, 0.0, guess=S.guess_for(C, spec, 0.3, 0.0, NODES, 0.45), standing_q=spec.standing_q)
    assert src.success, (src.status, src.worst_constraint)
    return spec, problem, opts, src


def test_defaults_and_validation():
    o = C.GaitOptions()
    assert (o.warm_mu_strategy, o.warm_mu_init, o.warm_mu_init_slower, o.warm_retry_mu_init) == (
        "monotone",
        1e-7,
        0.0,
        1e-6,
    )
    assert (o.warm_watchdog_trigger, o.warm_watchdog_trials) == (2, 6)
    for name in ("warm_watchdog_trigger", "warm_watchdog_trials"):
        bad = C.GaitOptions()
        setattr(bad, name, -1)
        with pytest.raises(ValueError, match=name):
            bad.validate()
    o.warm_mu_strategy = "fast"
    with pytest.raises(ValueError, match="warm_mu_strategy"):
        o.validate()
    o.warm_mu_strategy, o.warm_mu_init = "adaptive", 1.0
    with pytest.raises(ValueError, match="warm_mu_init"):
        o.validate()
    o.warm_mu_init, o.warm_retry_mu_init = 1e-6, -1e-6
    with pytest.raises(ValueError, match="warm_retry_mu_init"):
        o.validate()
    o.warm_retry_mu_init, o.warm_mu_init_slower = 0.0, 1.0  # 0: no stall guard
    with pytest.raises(ValueError, match="warm_mu_init_slower"):
        o.validate()
    o.warm_mu_init_slower = 0.0  # 0: as warm_mu_init
    o.validate()


def test_both_strategies_reach_the_same_verified_gait(setup):
    spec, problem, opts, src = setup
    mono = problem.solve(0.4, 0.0, warm=src)
    other, _ = _problem(
        spec, warm_mu_strategy="adaptive", warm_mu_init=1e-4, warm_watchdog_trigger=0, warm_watchdog_trials=0
    )
    adap = other.solve(0.4, 0.0, warm=src)
    for r in (mono, adap):
        assert r.success, (r.status, r.worst_constraint)
        gait = S.result_to_gait(r, spec)
        gait["options"] = S.options_dict(opts)
        assert verify_gait(gait, spec).ok
        # the commanded speed, not the source's: displacement over the period
        d0, d1 = r.domains
        assert (d1.q[-1, 0] - d0.q[0, 0]) / r.period == pytest.approx(0.4, abs=1e-6)
    assert mono.objective == pytest.approx(adap.objective, rel=0.05)


def test_stall_guard_retries_from_the_same_warm_point(setup):
    """A guarded warm start (initial mu 1e-7 < warm_retry_mu_init) that the guard stops is
    restarted from the same warm point with warm_retry_mu_init: the retry is the unguarded
    mu = 1e-6 solve, iteration for iteration, plus the stopped attempt. (Whether a start
    stalls depends on round-off; warm_stall_change = 1e9 counts any change as none, so the
    guard stops it after three iterations for certain.)"""
    spec, problem, opts, src = setup
    small, _ = _problem(spec, warm_stall_change=1e9)
    guarded = small.solve(0.4, 0.0, warm=src)
    plain_problem, _ = _problem(spec, warm_mu_init=1e-6, warm_retry_mu_init=0.0)
    plain = plain_problem.solve(0.4, 0.0, warm=src)
    assert guarded.retried and not plain.retried
    assert guarded.success and plain.success
    assert guarded.iterations == plain.iterations + 3
    assert guarded.objective == pytest.approx(plain.objective, rel=1e-9)
    assert guarded.x == pytest.approx(plain.x, rel=1e-6, abs=1e-9)


def test_slower_command_mu(setup):
    """warm_mu_init_slower > 0 gives warm starts at a slower command their own initial mu
    (the earlier setting: 1e-6 for faster commands, 1e-7 for slower ones): the same verified
    gait as the default single mu (within the nearby-minima spread), and no stall."""
    spec, problem, opts, src = setup
    ref = problem.solve(0.2, 0.0, warm=src)
    split, _ = _problem(spec, warm_mu_init=1e-6, warm_mu_init_slower=1e-7)
    slow = split.solve(0.2, 0.0, warm=src)
    _assert_verified(spec, opts, slow, ref)
    assert slow.objective == pytest.approx(ref.objective, rel=0.01)


def test_eager_watchdog_shortens_a_backtracking_start(setup):
    """The watchdog options reach Ipopt. From mu = 1e-7 the filter line search backtracks
    the first steps of this start to ~1e-3; with Ipopt's default watchdog (after 10 shortened
    steps) and no guard it took 42 iterations when measured, with the default eager one (after
    2, for up to 6 iterations) 10. Both end at the same verified gait."""
    spec, problem, opts, src = setup
    eager = problem.solve(0.4, 0.0, warm=src)
    late_problem, _ = _problem(spec, warm_watchdog_trigger=0, warm_watchdog_trials=0, warm_retry_mu_init=0.0)
    late = late_problem.solve(0.4, 0.0, warm=src)
    _assert_verified(spec, opts, eager, late)
    assert eager.iterations < late.iterations
    assert eager.objective == pytest.approx(late.objective, rel=0.02)
