"""GaitOptions.bezier_bound_margin widens the Bezier coefficient bounds beyond the joint limits
(by a fraction of each joint's range) while the nodes keep the limits: the option reaches the
NLP (coefficients use the room) and the gait still passes verify (joint limits included)."""

from __future__ import annotations

import numpy as np
import pytest

from gaitopt import _core as C
from gaitopt import solve as S
from gaitopt.robot import load_robot
from gaitopt.verify import verify_gait

NODES = 10


def _solve(spec, model, margin):
    opts = S.make_options(C, spec, {"nodes": NODES, "phase": "time", "style": "torque", "bezier_bound_margin": margin})
    r = C.GaitProblem(model, opts).solve(
        0.6, 0.0, guess=S.guess_for(C, spec, 0.6, 0.0, NODES, 0.45), standing_q=spec.standing_q
    )
    assert r.success, (r.status, r.worst_constraint)
    gait = S.result_to_gait(r, spec)
    gait["options"] = S.options_dict(opts)
    assert gait["options"]["bezier_bound_margin"] == margin
    assert verify_gait(gait, spec).ok
    return r


def _excess(model, r):
    """Largest distance of a Bezier coefficient beyond its joint's limits, in units of the range."""
    lo, hi = np.asarray(model.position_lower), np.asarray(model.position_upper)
    worst = -np.inf
    for d in r.domains:
        idx = list(d.output_joints)
        B = np.asarray(d.bezier)
        rng = (hi[idx] - lo[idx])[:, None]
        worst = max(worst, float(np.max(np.maximum(B - hi[idx][:, None], lo[idx][:, None] - B) / rng)))
    return worst


def test_margin_widens_the_coefficient_bounds_only():
    spec = load_robot()
    model = C.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
    tight = _solve(spec, model, 0.0)
    wide = _solve(spec, model, 0.2)
    assert _excess(model, tight) <= 1e-6  # convex hull: the curve stays within the limits
    assert 0.01 < _excess(model, wide) <= 0.2 + 1e-6  # uses the room, within the margin
    for r in (tight, wide):  # nodes within the joint limits
        for d in r.domains:
            q = np.asarray(d.q)[:, 6:]
            assert np.all(q >= np.asarray(model.position_lower) - 1e-6)
            assert np.all(q <= np.asarray(model.position_upper) + 1e-6)


def test_margin_validation():
    o = C.GaitOptions()
    for bad in (-0.1, 1.5):
        o.bezier_bound_margin = bad
        with pytest.raises(ValueError, match="bezier_bound_margin"):
            o.validate()
