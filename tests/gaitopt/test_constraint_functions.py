"""GaitProblem.constraint_functions exposes the SX pieces of the gait NLP (used by
benchmarks/codegen.py): they deserialize as casadi Functions, and the node function's
dynamics residual is RNEA - B u - J^T lambda (checked against numeric Pinocchio)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from gaitopt import _core as C
from gaitopt import solve as S
from gaitopt.robot import load_robot


def test_node_dynamics_residual_is_inverse_dynamics_minus_actuation():
    spec = load_robot()
    model = C.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
    problem = C.GaitProblem(model, S.make_options(C, spec, {"nodes": 8}))
    funs = problem.constraint_functions(0.3, 0.0, 0)
    assert set(funs) == {"node", "first", "phase", "guard", "impact", "anchor", "stance_hold"}
    node = ca.Function.deserialize(funs["node"].decode("latin-1"))
    assert node.name_in()[:5] == ["q", "v", "a", "u", "lam"] and node.name_out()[0] == "dyn"
    rng = np.random.default_rng(1)
    q = model.configuration(np.asarray(spec.standing_q)) + 0.05 * rng.normal(size=model.nq)
    v, a, u = rng.normal(size=model.nv), rng.normal(size=model.nv), rng.normal(size=model.nu)
    args = {"q": q, "v": v, "a": a, "u": u, "lam": np.zeros(6)}
    args.update({n: np.zeros(node.size_in(n)) for n in node.name_in()[5:]})
    dyn = np.asarray(node(**args)["dyn"]).ravel()
    expect = C.inverse_dynamics(model, q, v, a) - np.concatenate([np.zeros(6), u])
    assert dyn == pytest.approx(expect, rel=1e-9, abs=1e-9)
    with pytest.raises(Exception, match="domain"):
        problem.constraint_functions(0.3, 0.0, 1)  # a one-step variant has one domain
