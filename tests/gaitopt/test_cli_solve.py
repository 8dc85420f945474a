"""`gaitopt solve` end to end: a small gait is solved, verified, written and re-used."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from gaitopt.cli import main
from gaitopt.gaits.reader import read_gait
from gaitopt.robot import load_robot

SMALL = ["--nodes", "12", "--phase", "time"]


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    out = tmp_path_factory.mktemp("solve") / "gait.h5"
    rc = main(["solve", "--vx", "0.25", "-o", str(out), *SMALL])
    return rc, out


def test_solve_writes_a_verified_gait(solved, capsys):
    rc, out = solved
    assert rc == 0
    assert out.exists()
    assert main(["verify", str(out)]) == 0
    gait = read_gait(out)
    spec = load_robot()
    assert gait["attrs"]["robot_hash"] == spec.model_hash
    assert gait["status"] == "ok"
    # The commanded average velocity: base displacement over the cycle / period.
    d0, d1 = gait["domain0"], gait["domain1"]
    disp = d1["q"][-1, 0] - d0["q"][0, 0]
    assert disp / gait["period"] == pytest.approx(0.25, abs=1e-6)
    # The second step is the mirror image of the first (vy = 0): left/right swapped.
    assert np.allclose(spec.mirror(d0["q"][:, 6:]), d1["q"][:, 6:], atol=1e-9)
    # Torques within Table I, friction within the pyramid.
    u = np.vstack([d0["u"], d1["u"]])
    assert np.all(np.abs(u) <= spec.torque_limit + 1e-6)
    w = np.vstack([d0["wrench"], d1["wrench"]])
    assert np.all(np.abs(w[:, :2]) <= 0.6 * w[:, 2:3] + 1e-6)
    with h5py.File(out) as f:  # warm-start data stored with the gait
        assert f["cells/0_0/solver/x"].shape[0] > 1000


def _iterations(text: str) -> int:
    return int(next(line.split()[1] for line in text.splitlines() if line.startswith("iterations")))


def test_warm_start_from_file_uses_the_primal_dual_point(solved, tmp_path, capsys):
    rc, out = solved
    capsys.readouterr()
    # same command: the stored point is already optimal, Ipopt only confirms it
    same = tmp_path / "same.h5"
    assert main(["solve", "--vx", "0.25", "-o", str(same), "--warm-start", str(out), *SMALL]) == 0
    text = capsys.readouterr().out
    assert _iterations(text) <= 3
    # default derivatives "auto", this test run's kernel cache empty: the kernels the package
    # build compiled (the node functions do not depend on the node count)
    assert "derivatives from compiled node kernels)" in text
    assert read_gait(same)["objective"] == pytest.approx(read_gait(out)["objective"], rel=1e-5)
    # a neighbouring command converges from it (the library's continuation step)
    out2 = tmp_path / "warm.h5"
    assert main(["solve", "--vx", "0.3", "-o", str(out2), "--warm-start", str(out), *SMALL]) == 0
    assert _iterations(capsys.readouterr().out) < 200
    assert out2.exists() and main(["verify", str(out2)]) == 0


def test_failed_solve_writes_nothing(tmp_path, capfd):
    out = tmp_path / "none.h5"
    rc = main(["solve", "--vx", "0.4", "-o", str(out), "--max-iter", "3", *SMALL])
    err = capfd.readouterr().err
    assert rc == 1
    assert not out.exists()
    assert "Maximum_Iterations_Exceeded" in err and "worst constraint" in err
    assert list(tmp_path.iterdir()) == []  # no temp file left behind either


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--nodes", "2"], "nodes must be in"),
        (["--degree", "9"], "degree must be in [5, 7]"),
        (["--collocation", "euler"], "--collocation: invalid choice"),
        (["--phase", "clock"], "--phase: invalid choice"),
        (["--vx", "nan"], "out of range"),
        (["--vx", "9"], "out of range"),
        (["--mu", "-1"], "mu must be"),
        (["--min-step-time", "0.9", "--max-step-time", "0.5"], "step time bounds"),
        (["--warm-mu-strategy", "fast"], "--warm-mu-strategy: invalid choice"),
        (["--warm-mu-init", "0"], "warm_mu_init must be"),
        (["--warm-retry-mu-init", "1.5"], "warm_retry_mu_init must be"),
        (["--warm-mu-init-slower", "-1"], "warm_mu_init_slower must be"),
        (["--warm-stall-change", "-1"], "warm_stall_change must be"),
        (["--warm-watchdog-trigger", "-1"], "warm_watchdog_trigger must be"),
        (["--bezier-bound-margin", "-0.1"], "bezier_bound_margin must be"),
        (["--derivatives", "fast"], "--derivatives: invalid choice"),
        (["--warm-watchdog-trials", "2000"], "warm_watchdog_trials must be"),
        (["--bogus"], "unrecognized arguments"),
        (["--warm-start", "/no/such.h5"], "does not exist"),
    ],
)
def test_bad_input_is_one_line_exit_2(args, needle, tmp_path, capfd):
    rc = main(["solve", "-o", str(tmp_path / "g.h5"), *args])
    err = capfd.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and err[0].startswith("gaitopt solve: error:") and needle in err[0]
    assert not (tmp_path / "g.h5").exists()


@pytest.mark.parametrize(
    "used,hint,expected",
    [
        ("compiled", False, "(function evaluation 12%, derivatives from compiled node kernels)"),
        ("vm", False, "(function evaluation 12%, derivatives in CasADi's VM)"),
        ("vm", True, "derivatives in CasADi's VM; --derivatives compiled builds faster kernels once)"),
    ],
)
def test_summary_names_the_derivative_path(used, hint, expected):
    from types import SimpleNamespace

    from gaitopt.solve import summary_lines

    res = SimpleNamespace(
        vx=0.3,
        vy=0.0,
        variant="1d-state+",
        status="Solve_Succeeded",
        success=True,
        iterations=9,
        retried=False,
        solve_time=2.0,
        eval_time=0.24,
        objective=1e-3,
        max_violation=1e-9,
        worst_constraint="none",
        derivatives=used,
        build_time=1.25,
    )
    lines = summary_lines(res, None, kernel_hint=hint)
    assert next(x for x in lines if x.startswith("wall time")).endswith(expected)
    assert next(x for x in lines if x.startswith("build")).startswith("build        1.25 s")


def test_single_solve_starts_from_the_bundled_library(tmp_path, capsys):
    """Without --warm-start / --cold, `gaitopt solve` starts from the nearest cell of the
    robot's bundled library (same robot and formulation). The library keeps its cells'
    primal-dual points: at a cell's own command the solve is a re-solve of a converged point
    (a few iterations), to a verified gait."""
    out = tmp_path / "lib_start.h5"
    assert main(["solve", "--vx", "0.5", "--vy", "0.1", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "start        library cell (+0.50, +0.10), its primal-dual point" in text
    assert _iterations(text) <= 5  # from the cell's trajectories only: 23; cold: 76 (docs/benchmarks.md)
    assert main(["verify", str(out)]) == 0
    gait = read_gait(out)
    assert gait["vx"] == pytest.approx(0.5) and gait["vy"] == pytest.approx(0.1)


def test_negative_vy_is_the_mirror_of_the_positive_solve(tmp_path, capsys):
    """vy < 0: the gait of (vx, -vy) mirrored (the library's vy < 0 cells are made so); it
    walks the command (the verifier's average-velocity check), and its steps are the mirror
    images of the (vx, -vy) gait's, left and right swapped."""
    from gaitopt.gaits.mirror import mirror_gait

    pos, neg = tmp_path / "pos.h5", tmp_path / "neg.h5"
    assert main(["solve", "--vx", "0.5", "--vy", "0.1", "-o", str(pos)]) == 0
    capsys.readouterr()
    assert main(["solve", "--vx", "0.5", "--vy", "-0.1", "-o", str(neg)]) == 0
    text = capsys.readouterr().out
    assert "command      vx = +0.500 m/s, vy = -0.100 m/s" in text
    assert "mirror       the gait of (vx, vy) = (+0.500, +0.100) mirrored" in text
    assert main(["verify", str(neg)]) == 0
    spec = load_robot()
    g_pos, g_neg = read_gait(pos), read_gait(neg)
    assert g_neg["vy"] == pytest.approx(-0.1)
    # joints: the (vx, -vy) gait's right-stance domain is the mirror of the left-stance one
    assert np.allclose(g_neg["domain0"]["q"][:, 6:], spec.mirror(g_pos["domain1"]["q"][:, 6:]), atol=1e-9)
    m = mirror_gait(g_pos, spec)
    for d in ("domain0", "domain1"):
        for k in ("q", "v", "u", "wrench"):
            assert np.allclose(g_neg[d][k], m[d][k], atol=1e-9), (d, k)


def test_library_start_prefers_the_commands_variant():
    """Between a one-step cell (vy = 0) and a two-domain cell at the same distance, a
    two-domain command starts from the two-domain cell, with its primal-dual point."""
    from gaitopt import _core as C
    from gaitopt import solve as S
    from gaitopt.kernels import robot_model

    spec = load_robot()
    opts = S.make_options(C, spec, {})
    problem = S.make_problem(C, robot_model(C, spec), spec, opts)
    start = S.library_start(C, spec, opts, problem, 0.45, 0.05)
    assert start.guess is not None and start.direct
    assert start.warm is not None and str(start.warm.variant) == str(problem.variant_for(0.45, 0.05))
    assert "(+0.40, +0.10)" in start.label or "(+0.50, +0.10)" in start.label
    # a vy < 0 cell is stored by reference to its mirror: trajectories only
    neg = S.library_start(C, spec, opts, problem, 0.5, -0.1)
    assert neg.warm is None and neg.direct and "its trajectories" in neg.label


def test_library_start_needs_the_same_formulation():
    from gaitopt import _core as C
    from gaitopt import solve as S

    spec = load_robot()
    opts = S.make_options(C, spec, {"nodes": 12})
    start = S.library_start(C, spec, opts, None, 0.5, 0.0)
    assert start.guess is None and start.warm is None and not start.direct
    assert "other options (nodes)" in start.label
    opts = S.make_options(C, spec, {"style": "torque"})
    assert "other options" in S.library_start(C, spec, opts, None, 0.5, 0.0).label


@pytest.mark.skipif((__import__("os").cpu_count() or 1) < 2, reason="one CPU: the BLAS default is one thread too")
def test_first_solve_of_a_process_runs_the_blas_on_one_thread(solved, tmp_path):
    """GaitOptions.linear_solver_threads = 1 (the default) holds from the first solve of a
    process on: the OpenBLAS under MUMPS is loaded with the Ipopt plugin, when the first
    solver instance is made, so the thread count must be set after that (set before it, the
    first solve ran on the BLAS default of all cores)."""
    import os
    import subprocess
    import sys

    _, out = solved
    code = (
        "import ctypes, os, casadi, sys\n"
        "from gaitopt.cli import main\n"
        f"rc = main(['solve', '--vx', '0.25', '-o', {str(tmp_path / 'g.h5')!r}, '--warm-start', {str(out)!r}, "
        f"{', '.join(repr(a) for a in SMALL)}])\n"
        "blas = ctypes.CDLL(os.path.join(os.path.dirname(casadi.__file__), 'libcasadi-tp-openblas.so.0'))\n"
        "print('threads', blas.openblas_get_num_threads(), 'rc', rc)\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    assert p.stdout.strip().splitlines()[-1] == "threads 1 rc 0"
