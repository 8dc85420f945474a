"""Cold starts (GaitProblem::solve from the heuristic guess): Ipopt runs its inertia-free
curvature test, and the result is polished by a re-solve with the inertia test before it is
returned (docs/hzd.md "Solving"). The returned point is therefore one that a re-solve at its own
command accepts at once, and a warm start to a nearby command from it is short: on the test
biped the unpolished point took 42 iterations to re-converge at its own command and 48-68 to
reach (0.35, 0), against 7.

On the planar test biped robots/rabbit (time phase, N = 10: a few seconds), with the derivatives
in CasADi's VM: cold solves are chaotic, and with the compiled kernels this one ends elsewhere
in a flat valley of the same objective (to 1e-4), from which re-solves take 12-16 iterations
with or without the polish (docs/benchmarks.md "HZD gait solve").
"""

from __future__ import annotations

from pathlib import Path

import pytest

from gaitopt import _core as C
from gaitopt import solve as S
from gaitopt.robot import load_robot
from gaitopt.verify import verify_gait

RABBIT = Path(__file__).resolve().parents[2] / "robots" / "rabbit"
OPTIONS = {"nodes": 10, "phase": "time", "foot_separation": 0.02, "derivatives": "vm"}


@pytest.fixture(scope="module")
def cold():
    spec = load_robot(str(RABBIT))
    model = C.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
    opts = S.make_options(C, spec, OPTIONS)
    problem = C.GaitProblem(model, opts)
    r = problem.solve(0.3, 0.0, guess=S.guess_for(C, spec, 0.3, 0.0, 10, 0.45), standing_q=spec.standing_q)
    assert r.success, (r.status, r.worst_constraint)
    return spec, opts, problem, r


def test_cold_result_is_reported_cold_and_verifies(cold):
    spec, opts, _, r = cold
    assert r.start == C.StartKind.cold
    gait = S.result_to_gait(r, spec)
    gait["options"] = S.options_dict(opts)
    assert verify_gait(gait, spec).ok


def test_cold_result_is_converged_under_the_inertia_test(cold):
    spec, _, problem, r = cold
    again = problem.solve(0.3, 0.0, warm=r, standing_q=spec.standing_q)
    assert again.success and again.start == C.StartKind.resolve
    assert again.iterations <= 5  # 1 measured (the unpolished point: 42)
    assert again.objective == pytest.approx(r.objective, rel=1e-6)


def test_warm_start_from_a_cold_result_is_short(cold):
    spec, _, problem, r = cold
    nxt = problem.solve(0.35, 0.0, warm=r, standing_q=spec.standing_q)
    assert nxt.success and nxt.start == C.StartKind.new_command
    assert nxt.iterations <= 15  # 7 measured (the unpolished point: 48-68)
