"""The human style of the formulation (GaitOptions.style = "human", the default;
docs/hzd.md "Human-like gaits"): the walk-ratio window of the step time, the posture
windows, the swing-knee and step-width constraints, and a solved gait that meets the
naturalness targets of gaitopt.gaits.naturalness; "torque" drops every human term."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitopt import _core as C
from gaitopt import solve as S
from gaitopt.gaits.naturalness import check_targets, gait_naturalness
from gaitopt.robot import load_robot

VX = 0.5
NODES = 10


@pytest.fixture(scope="module")
def spec_model():
    spec = load_robot()
    return spec, C.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)


def test_human_is_the_default_style():
    o = C.GaitOptions()
    assert o.style == "human"
    assert {d.name for d in C.option_descriptors()} >= {
        "style",
        "pelvis_roll_max",
        "hip_yaw_max",
        "swing_knee_min",
        "walk_ratio_min",
        "arm_swing_weight",
    }


@pytest.mark.parametrize("vx", [0.3, 0.5, 1.0, 1.5, -0.5])
def test_step_time_window_is_the_walk_ratio_window(vx):
    """At |vx| >= walk_ratio_speed, step length / cadence = |vx| T^2 / 60 spans exactly
    [walk_ratio_min, walk_ratio_max] over the window (within [min, max]_step_time)."""
    o = C.GaitOptions()
    lo, hi = o.step_time_bounds(vx)
    ratio = lambda T: abs(vx) * T * T / 60.0  # noqa: E731 - (vx T) / (60 / T)
    assert ratio(lo) == pytest.approx(o.walk_ratio_min, rel=1e-9) or lo == pytest.approx(o.min_step_time)
    assert ratio(hi) == pytest.approx(o.walk_ratio_max, rel=1e-9) or hi == pytest.approx(o.max_step_time)
    assert o.min_step_time <= lo < hi <= o.max_step_time


def test_step_time_window_fades_below_the_walk_ratio_speed():
    o = C.GaitOptions()
    lo0, hi0 = o.step_time_bounds(0.0)
    lo_s, hi_s = o.step_time_bounds(o.walk_ratio_speed)
    assert lo0 == pytest.approx(o.min_step_time)  # stepping in place: no lower walk-ratio bound
    assert hi0 == pytest.approx(hi_s)  # the window's top at walk_ratio_speed
    los = [o.step_time_bounds(v)[0] for v in np.linspace(0.0, o.walk_ratio_speed, 7)]
    assert np.all(np.diff(los) > 0)  # the lower bound rises continuously
    # side steps: the lower bound fades out as |vy| grows to walk_ratio_lateral
    lo_y = [o.step_time_bounds(0.5, vy)[0] for vy in (0.0, 0.1, o.walk_ratio_lateral, 0.4)]
    assert lo_y[0] > lo_y[1] > lo_y[2] == pytest.approx(o.min_step_time) == lo_y[3]
    t = C.GaitOptions()
    t.style = "torque"
    assert t.step_time_bounds(0.5) == pytest.approx((t.min_step_time, t.max_step_time))


@pytest.mark.parametrize(
    "key,value",
    [
        ("style", "robot"),
        ("walk_ratio_min", 0.01),
        ("pelvis_roll_max", 0.0),
        ("swing_knee_min", -1.0),
        ("arm_swing_weight", -0.1),
    ],
)
def test_bad_human_options_are_refused(key, value):
    o = C.GaitOptions()
    setattr(o, key, value)
    with pytest.raises(C.ModelError, match="invalid option"):
        o.validate()


def test_torque_style_has_no_human_constraints(spec_model):
    """The one-step NLP of the human style has two rows more (swing knee, step width) and
    the same variables; the torque style is the pure torque formulation."""
    spec, model = spec_model
    sizes = {}
    for style in ("human", "torque"):
        opts = S.make_options(C, spec, {"nodes": 6, "phase": "time", "style": style})
        sizes[style] = C.GaitProblem(model, opts).size(VX, 0.0)
    assert sizes["human"][0] == sizes["torque"][0]
    assert sizes["human"][1] == sizes["torque"][1] + 2


@pytest.fixture(scope="module")
def human_gait(spec_model):
    spec, model = spec_model
    opts = S.make_options(C, spec, {"nodes": NODES})
    guess = S.guess_for(C, spec, VX, 0.0, NODES, S.guess_step_time(opts, VX))
    r = S.make_problem(C, model, spec, opts).solve(VX, 0.0, guess=guess, standing_q=spec.standing_q)
    assert r.success, (r.status, r.worst_constraint, r.max_violation)
    return opts, S.result_to_gait(r, spec), spec


def test_human_gait_respects_its_windows(human_gait):
    opts, gait, spec = human_gait
    names = list(spec.joint_names)
    deg = math.radians
    q = np.vstack([gait["domain0"]["q"], gait["domain1"]["q"]])
    tol = 1e-5
    assert np.all(np.abs(q[:, 3]) <= deg(opts.pelvis_yaw_max) + tol)
    assert np.all(np.abs(q[:, 4]) <= deg(opts.pelvis_pitch_max) + tol)
    assert np.all(np.abs(q[:, 5]) <= deg(opts.pelvis_roll_max) + tol)
    j = lambda n: q[:, 6 + names.index(n)]  # noqa: E731
    assert np.all(np.abs(j("left_hip_yaw")) <= deg(opts.hip_yaw_max) + tol)
    assert np.all(np.abs(j("torso_roll")) <= deg(opts.torso_roll_max) + tol)
    assert np.all(
        (j("left_shoulder_roll") >= -tol) & (j("left_shoulder_roll") <= deg(opts.shoulder_abduction_max) + tol)
    )
    assert np.all(
        (j("right_shoulder_roll") <= tol) & (j("right_shoulder_roll") >= -deg(opts.shoulder_abduction_max) - tol)
    )
    T = float(gait["domain0"]["t"][-1] - gait["domain0"]["t"][0])
    lo, hi = opts.step_time_bounds(VX)
    assert lo - 1e-6 <= T <= hi + 1e-6
    # the swing (left) knee of domain 0 at the node nearest 40 % of the step
    s = np.asarray(opts.mesh_fractions())
    k = int(np.argmin(np.abs(s - 0.4)))
    assert gait["domain0"]["q"][k, 6 + names.index("left_knee_pitch")] >= deg(opts.swing_knee_min) - tol


def test_human_gait_meets_the_naturalness_targets(human_gait):
    _, gait, spec = human_gait
    m = gait_naturalness(gait, spec=spec)
    failed = [(r.metric, r.value) for r in check_targets(m, VX, 0.0) if not r.passed]
    assert not failed, failed
    assert m.shoulder_hip_correlation < -0.5  # the arm-swing term: arms against the legs
