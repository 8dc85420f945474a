"""The derivative paths of the gait NLP (GaitOptions.derivatives, docs/hzd.md "Compiled node
kernels"): the constraint Jacobian and the Lagrangian Hessian assembled from per-node kernels
(in CasADi's VM: "vm-split"; compiled C: "compiled") equal those of the NLP expanded to one SX
graph ("vm"), entry by entry at random points, with the same sparsity patterns; compiled
kernels are cached on disk and found again; a warm solve takes the same Ipopt path whichever
evaluates them; where the kernels do not
apply (Hermite-Simpson mid-points are not affine in the variables) the VM is used.

On the planar test biped robots/rabbit (small kernels: ~10-15 s of compile per node function);
the compiled cases need a C compiler and are skipped without one.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

from gaitopt import _core as C
from gaitopt import solve as S
from gaitopt.robot import load_robot

RABBIT = Path(__file__).resolve().parents[2] / "robots" / "rabbit"
OPTIONS = {"nodes": 6, "phase": "time", "foot_separation": 0.02}
HAVE_CC = shutil.which(os.environ.get("CC") or "cc") is not None


@pytest.fixture(scope="module")
def rabbit():
    spec = load_robot(str(RABBIT))
    model = C.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
    return spec, model


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """A kernel cache of this module only (GAITOPT_KERNEL_CACHE is read at each lookup)."""
    d = tmp_path_factory.mktemp("kernels")
    old = os.environ.get("GAITOPT_KERNEL_CACHE")
    os.environ["GAITOPT_KERNEL_CACHE"] = str(d)
    yield d
    if old is None:
        os.environ.pop("GAITOPT_KERNEL_CACHE", None)
    else:
        os.environ["GAITOPT_KERNEL_CACHE"] = old


def problem(rabbit, **values):
    spec, model = rabbit
    return C.GaitProblem(model, S.make_options(C, spec, {**OPTIONS, **values}))


def dense(t):
    r, c, v, shape = t
    return sp.coo_matrix((v, (r, c)), shape=shape).toarray()


def evaluate(p, vx, vy, seed=0):
    nx, ng = p.size(vx, vy)
    rng = np.random.default_rng(seed)
    x, lam = rng.normal(size=nx) * 0.3, rng.normal(size=ng)
    d = p.derivatives(vx, vy, list(x), 0.7, list(lam))
    patterns = tuple(frozenset(zip(d[k][0], d[k][1])) for k in ("jac", "hess"))
    return d["derivatives"], np.asarray(d["g"]), dense(d["jac"]), dense(d["hess"]), patterns


def assert_same(a, b):
    for name, u, v in zip(("g", "jacobian", "hessian"), a[1:4], b[1:4]):
        scale = max(1.0, float(np.max(np.abs(u))))
        err = float(np.max(np.abs(u - v)))
        assert err <= 1e-11 * scale, f"{name}: max difference {err:.3g} (scale {scale:.3g})"


@pytest.mark.parametrize("vx, vy", [(0.3, 0.0), (0.3, 0.1)], ids=["one-step", "two-domain"])
def test_split_vm_equals_expanded_graph(rabbit, cache, vx, vy):
    ref = evaluate(problem(rabbit, derivatives="vm"), vx, vy)
    split = evaluate(problem(rabbit, derivatives="vm-split"), vx, vy)
    assert ref[0] == "vm" and split[0] == "vm-split"
    assert np.count_nonzero(ref[2]) > 1000 and np.count_nonzero(ref[3]) > 1000  # not trivial
    assert_same(ref, split)
    # The same structural patterns (the kernels' entries that vanish at a constant node
    # input, as Bezier terms at tau = 0, are dropped), hence the same MUMPS ordering.
    assert split[4] == ref[4]


def test_hessian_is_upper_triangle_of_symmetric_lagrangian(rabbit, cache):
    h = evaluate(problem(rabbit, derivatives="vm-split"), 0.3, 0.0, seed=3)[3]
    assert all(r <= c for r, c in zip(*np.nonzero(h)))
    ref = evaluate(problem(rabbit, derivatives="vm"), 0.3, 0.0, seed=3)[3]
    np.testing.assert_allclose(h, ref, rtol=0, atol=1e-11 * np.max(np.abs(ref)))


def test_auto_without_cached_kernels_uses_the_vm(rabbit, cache):
    assert evaluate(problem(rabbit), 0.3, 0.0)[0] == "vm"  # default "auto", empty cache
    assert not list(Path(cache).glob("*.so"))  # and compiles nothing


def test_hermite_simpson_falls_back_to_the_vm(rabbit, cache):
    d = evaluate(problem(rabbit, derivatives="vm-split", collocation="hermite-simpson"), 0.3, 0.0)
    assert d[0] == "vm"  # mid-point inputs depend on T h v: not affine, no kernels
    p = problem(rabbit, derivatives="compiled", collocation="hermite-simpson")
    assert p.compile_kernels(0.3, 0.0) == 0  # nothing to compile where they do not apply
    assert not list(Path(cache).glob("*.so"))


def test_bad_derivatives_option(rabbit):
    with pytest.raises(C.ModelError, match="derivatives must be 'auto', 'compiled', 'vm' or 'vm-split'"):
        S.make_options(C, rabbit[0], {"derivatives": "fast"})


def test_no_compiler_is_a_clear_error(rabbit, cache, monkeypatch):
    monkeypatch.setenv("CC", "/nonexistent/cc")
    p = problem(rabbit, derivatives="compiled")
    with pytest.raises(C.ModelError, match="no C compiler"):
        p.compile_kernels(0.3, 0.0)


def test_cli_no_compiler_is_one_line_exit_2(cache, monkeypatch, tmp_path, capfd):
    from gaitopt.cli import main

    monkeypatch.setenv("CC", "/nonexistent/cc")
    rc = main(
        [
            "solve",
            "--robot",
            str(RABBIT),
            "--vx",
            "0.3",
            "--phase",
            "time",
            "--foot-separation",
            "0.02",
            "--nodes",
            "6",
            "--derivatives",
            "compiled",
            "-o",
            str(tmp_path / "g.h5"),
        ]
    )
    err = capfd.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "no C compiler" in err[0]
    assert not (tmp_path / "g.h5").exists()


@pytest.mark.skipif(not HAVE_CC, reason="no C compiler")
def test_compiled_kernels_cached_equal_and_same_solve(rabbit, cache):
    spec, _ = rabbit
    stale = Path(cache) / "tmp_999999999_node_0123456789abcdef_hess.c"  # a killed compile's
    stale.write_text("/* left behind */")
    p = problem(rabbit, derivatives="compiled")
    lines = []
    # 1d-time: two node functions (the per-node constraints and the stance hold)
    assert p.compile_kernels(0.3, 0.0, lines.append) == 2
    assert not stale.exists()  # its process is gone: removed
    libs = sorted(Path(cache).glob("node_*.so"))
    assert sorted(x.name.rsplit("_", 1)[1] for x in libs) == ["hess.so"] * 2 + ["jac.so"] * 2
    assert len(lines) == 5 and lines[0].startswith("compiling 2 node function(s) into ")
    assert all(line.startswith("compiled the ") for line in lines[1:])
    assert not [x for x in Path(cache).iterdir() if x.name.startswith("tmp_")]  # no leftovers
    assert p.compile_kernels(0.3, 0.0) == 0  # cached now
    mtimes = [x.stat().st_mtime_ns for x in libs]
    keys = p.kernel_keys(0.3, 0.0)
    assert sorted(k for k, _ in keys) == sorted({x.name.split("_")[1] for x in libs})
    assert all(found for _, found in keys)

    # With another, empty cache they are found on the kernel search path (as the package's
    # own are, compiled at build time); GAITOPT_KERNEL_PATH=none turns the path off.
    empty = Path(cache) / "empty"
    empty.mkdir()
    for path, found, used in ((str(cache), True, "compiled"), ("none", False, "vm")):
        os.environ["GAITOPT_KERNEL_CACHE"], os.environ["GAITOPT_KERNEL_PATH"] = str(empty), path
        try:
            assert problem(rabbit).kernel_keys(0.3, 0.0)[0][1] is found
            assert evaluate(problem(rabbit), 0.3, 0.0)[0] == used
        finally:
            os.environ["GAITOPT_KERNEL_CACHE"] = str(cache)
            os.environ.pop("GAITOPT_KERNEL_PATH", None)
    assert not list(empty.iterdir())  # nothing compiled into it

    ref = evaluate(problem(rabbit, derivatives="vm"), 0.3, 0.0, seed=5)
    comp = evaluate(problem(rabbit), 0.3, 0.0, seed=5)  # "auto" finds them
    assert comp[0] == "compiled"
    assert_same(ref, comp)
    assert [x.stat().st_mtime_ns for x in libs] == mtimes  # not rebuilt

    # A warm start from the same gait takes the same Ipopt path with either (a cold start is
    # chaotic: a 1e-14 relative change of its guess changed 79 iterations to 137).
    values = {**OPTIONS, "nodes": 10}
    guess = S.guess_for(C, spec, 0.3, 0.0, 10, 0.45)
    src = problem(rabbit, **{**values, "derivatives": "vm"}).solve(0.3, 0.0, guess=guess, standing_q=spec.standing_q)
    assert src.success
    res = {
        mode: problem(rabbit, **{**values, "derivatives": mode}).solve(0.35, 0.0, warm=src)
        for mode in ("vm", "compiled")
    }
    a, b = res["vm"], res["compiled"]
    assert a.success and b.success and a.derivatives == "vm" and b.derivatives == "compiled"
    assert a.iterations == b.iterations > 2
    assert b.objective == pytest.approx(a.objective, rel=1e-9)
    np.testing.assert_allclose(b.x, a.x, rtol=1e-6, atol=1e-9)

    # A damaged library is a cache miss: "auto" falls back, "compiled" rebuilds it.
    bad = libs[0].with_suffix(".bad")
    bad.write_bytes(b"not a shared library")
    os.replace(bad, libs[0])  # a new file: the loaded one stays mapped intact
    assert evaluate(problem(rabbit), 0.3, 0.0)[0] == "vm"
    assert evaluate(problem(rabbit, derivatives="compiled"), 0.3, 0.0)[0] == "compiled"
