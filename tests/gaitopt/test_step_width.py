"""The step-width cost (GaitOptions.step_width_weight / step_width): off by default, the
torque-optimal straight gait steps wider than the hips; with the cost on, its touchdown
sole distance moves to the target, at a small torque cost."""

from __future__ import annotations

import pytest

from gaitopt import _core as C
from gaitopt import solve as S
from gaitopt.gaits.metrics import gait_metrics
from gaitopt.robot import load_robot

VX = 0.3
BASE = {"nodes": 8, "phase": "time", "style": "torque"}  # the torque-optimal gait's width


@pytest.fixture(scope="module")
def spec_model():
    spec = load_robot()
    return spec, C.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)


def _solve(spec, model, **extra):
    opts = S.make_options(C, spec, {**BASE, **extra})
    r = C.GaitProblem(model, opts).solve(
        VX, 0.0, guess=S.guess_for(C, spec, VX, 0.0, BASE["nodes"], 0.45), standing_q=spec.standing_q
    )
    assert r.success, (r.status, r.worst_constraint)
    return r, gait_metrics(S.result_to_gait(r, spec), spec, opts.mu)


def test_step_width_cost_moves_the_step_width_to_its_target(spec_model):
    spec, model = spec_model
    assert C.GaitOptions().step_width_weight == 0.0  # off by default
    free, m_free = _solve(spec, model)
    target = 0.18
    cost, m_cost = _solve(spec, model, step_width_weight=0.01, step_width=target)
    assert m_free["step_width"] > target + 0.03  # torque-optimal: wider than the hips
    assert abs(m_cost["step_width"] - target) < 0.01
    assert cost.objective >= free.objective * 0.98  # the torque term can only get (about) worse
    assert cost.objective < free.objective * 1.2


@pytest.mark.parametrize("key,value", [("step_width_weight", -1.0), ("step_width", 0.7)])
def test_out_of_range_step_width_options_are_refused(spec_model, key, value):
    spec, _ = spec_model
    with pytest.raises(ValueError, match=key):
        S.make_options(C, spec, {key: value})
