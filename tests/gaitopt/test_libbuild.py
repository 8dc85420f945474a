"""`gaitopt library`: a tiny grid is built in parallel, resumed after an interruption, mirrored,
verified, and read back through GaitLibrary; bad input is refused (exit 2, one line)."""

from __future__ import annotations

import fcntl
import importlib.util
import os
import shutil

import h5py
import numpy as np
import pytest

from gaitopt import libbuild as L
from gaitopt.cli import main
from gaitopt.gaitfile import read_gait
from gaitopt.library import GaitLibrary
from gaitopt.robot import load_robot
from gaitopt.verify import verify_gait

GRID = ["--vx", "0:0.1:0.1", "--vy", "-0.1:0.1:0.1"]
SMALL = ["--nodes", "8", "--phase", "time"]
OPTIONS = {"nodes": 8, "phase": "time"}
GX, GY = np.array([0.0, 0.1]), np.array([-0.1, 0.0, 0.1])


@pytest.fixture(scope="module")
def spec():
    return load_robot()


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The 2 x 3 grid built with two worker processes: 4 solves (1d cold, 1d warm, 2d from the
    1d trajectories, 2d warm) and 2 mirrored cells."""
    out = tmp_path_factory.mktemp("lib") / "lib.h5"
    rc = main(["library", "-o", str(out), *GRID, *SMALL, "--jobs", "2", "--no-progress"])
    return rc, out


def _cell(gx, gy, vx, vy):
    return f"{int(np.argmin(np.abs(gx - vx)))}_{int(np.argmin(np.abs(gy - vy)))}"


def test_build_is_complete_and_verified(built, spec, capsys):
    rc, out = built
    assert rc == 0
    lib = GaitLibrary.open(out, robot_hash=spec.model_hash)
    assert np.allclose(lib.grid_vx, GX) and np.allclose(lib.grid_vy, GY)
    assert lib.valid_grid.all()
    store = L.store_dir(out)
    with h5py.File(out) as f:
        assert f["reference/q"].compression == "gzip" and f["reference/q"].dtype == np.float32
        for ix, vx in enumerate(GX):
            for iy, vy in enumerate(GY):
                g = f[f"cells/{ix}_{iy}"]
                assert g.attrs["status"] == "ok" and g.attrs["valid"]
                assert g.attrs["vx"] == pytest.approx(vx) and g.attrs["vy"] == pytest.approx(vy)
                assert {"domain0", "domain1", "options"} <= set(g)
                # solved cells carry the solver record (warm starts), mirrored ones are marked
                assert ("solver" in g) == (vy >= 0)
                assert g.attrs["source"] == ("mirror" if vy < 0 else "solved")
    # every stored cell passes the independent verification
    for ix in range(2):
        for iy in range(3):
            gait = read_gait(out, cell=f"{ix}_{iy}")
            assert verify_gait(gait, spec).ok, (ix, iy, verify_gait(gait, spec).failed())
    # continuation: only the first cell started cold, the others from a neighbour
    starts = {read_gait(store / f"{L.cell_name(vx, vy)}.h5")["start"]
              for vx in GX for vy in GY if vy >= 0}
    assert sum(s == "cold" for s in starts) == 1
    assert "warm:vx+0.00_vy+0.00" in starts and "warm:vx+0.00_vy+0.10" in starts
    assert "guess:vx+0.00_vy+0.00" in starts  # the 2d cell from the 1d trajectories


def test_mirror_half_is_the_mirrored_cell(built, spec):
    rc, out = built
    for vx in GX:
        src = read_gait(out, cell=_cell(GX, GY, vx, 0.1))
        mir = read_gait(out, cell=_cell(GX, GY, vx, -0.1))
        assert mir["mirror_of"] == L.cell_name(vx, 0.1)
        expect = L.mirror_gait(src, spec)
        for d in ("domain0", "domain1"):
            for k in ("t", "q", "v", "a", "u", "wrench"):
                assert np.allclose(mir[d][k], expect[d][k], atol=1e-12), (d, k)
        # the mirrored domain0 (right stance) is the mirror of the original domain1
        assert np.allclose(mir["domain0"]["q"][:, 6:], spec.mirror(src["domain1"]["q"][:, 6:]))
        assert np.allclose(mir["domain0"]["wrench"][:, 1], -src["domain1"]["wrench"][:, 1])
        assert mir["period"] == pytest.approx(src["period"])
        rep = verify_gait(mir, spec)
        assert rep.ok, rep.failed()
        assert rep["average base velocity"].value < 1e-6  # (vx, -vy) exactly


def test_library_reference_reproduces_the_cells(built, spec):
    rc, out = built
    lib = GaitLibrary.open(out, robot_hash=spec.model_hash)
    store = L.store_dir(out)
    n_s = lib.num_samples
    for ix, vx in enumerate(GX):
        for iy, vy in enumerate(GY):
            ref = lib.reference(lib.phase, np.full(n_s, vx), np.full(n_s, vy))
            assert not ref.clamped.any() and ref.valid.all()
            with h5py.File(store / f"{L.cell_name(vx, vy)}.h5") as f:
                r = f["reference"]
                assert np.allclose(ref.q, r["q"][0, 0], atol=1e-5)
                assert np.allclose(ref.dq, r["dq"][0, 0], atol=1e-4)
                assert np.allclose(ref.feet_rel_com, r["feet_rel_com"][0, 0], atol=1e-5)
                assert np.allclose(ref.base_height, r["base_height"][0, 0], atol=1e-5)
                assert np.allclose(ref.frequency, r["frequency"][0, 0], rtol=1e-6)


def test_resume_after_interruption(built, spec, tmp_path):
    """A killed build: some cells missing, a stray temp file, no library file. The rerun solves
    only the missing cells, leaves the finished ones untouched and assembles a complete file."""
    rc, src = built
    out = tmp_path / "lib.h5"
    store = L.store_dir(out)
    shutil.copytree(L.store_dir(src), store)
    (store / L.LOCK).unlink(missing_ok=True)
    missing = {L.cell_name(0.1, 0.0), L.cell_name(0.1, -0.1)}  # a 1d solve and a mirror
    for m in missing:
        (store / f"{m}.h5").unlink()
    stray = store / f"{L.cell_name(0.1, 0.0)}.h5.x1y2z3.tmp"
    stray.write_bytes(b"half a cell")
    (tmp_path / "lib.h5.abcd.tmp").write_bytes(b"half a library")  # left by an assembly
    before = {p.name: p.stat().st_mtime_ns for p in store.glob("*.h5")}
    res = L.build_library(L.BuildConfig(output=str(out), grid_vx=GX, grid_vy=GY, options=OPTIONS,
                                        jobs=1, progress=False), log=lambda *a: None)
    assert res.solved == [L.cell_name(0.1, 0.0)]
    assert res.mirrored == [L.cell_name(0.1, -0.1)]
    assert res.skipped == 4 and not res.failed
    by_name = {s["name"]: s for s in res.summaries}
    assert by_name[L.cell_name(0.1, 0.0)]["start"] == "warm:vx+0.00_vy+0.00"
    after = {p.name: p.stat().st_mtime_ns for p in store.glob("*.h5")}
    assert {k: after[k] for k in before} == before  # finished cells not rewritten
    assert not stray.exists()
    lib = GaitLibrary.open(out, robot_hash=spec.model_hash)
    assert lib.valid_grid.all()
    # the rerun of a complete store solves nothing and rewrites the same library content
    res2 = L.build_library(L.BuildConfig(output=str(out), grid_vx=GX, grid_vy=GY, options=OPTIONS,
                                         jobs=1, progress=False), log=lambda *a: None)
    assert res2.solved == [] and res2.mirrored == [] and res2.skipped == 6
    ref_a = GaitLibrary.open(out).cell(1, 1)["q"]
    ref_b = GaitLibrary.open(src).cell(1, 1)["q"]
    assert np.allclose(ref_a, ref_b, atol=1e-6)


@pytest.mark.skipif(importlib.util.find_spec("distributed") is None, reason="dask.distributed not installed")
def test_dask_engine_resumes_the_same_store(built, spec, tmp_path):
    rc, src = built
    out = tmp_path / "lib.h5"
    store = L.store_dir(out)
    shutil.copytree(L.store_dir(src), store)
    (store / L.LOCK).unlink(missing_ok=True)
    for vx in GX:
        (store / f"{L.cell_name(vx, -0.1)}.h5").unlink()
    (store / f"{L.cell_name(0.1, 0.0)}.h5").unlink()
    res = L.build_library(L.BuildConfig(output=str(out), grid_vx=GX, grid_vy=GY, options=OPTIONS, jobs=2,
                                        engine="dask", progress=False), log=lambda *a: None)
    assert sorted(res.mirrored) == sorted(L.cell_name(vx, -0.1) for vx in GX)
    assert res.solved == [L.cell_name(0.1, 0.0)] and not res.failed
    assert res.summaries and all(s["pid"] != os.getpid() for s in res.summaries)  # ran in dask workers
    assert GaitLibrary.open(out, robot_hash=spec.model_hash).valid_grid.all()


def test_inspect_reads_the_built_library(built, capsys):
    rc, out = built
    capsys.readouterr()
    assert main(["inspect", str(out)]) == 0
    text = capsys.readouterr().out
    assert "6 cells: 4 solved, 2 mirrored, 0 failed" in text
    assert "warm:vx+0.00_vy+0.10" in text and "mirror:vx+0.10_vy+0.10" in text


def test_failed_cells_are_recorded_and_not_retried(tmp_path, capfd):
    out = tmp_path / "fail.h5"
    args = ["library", "-o", str(out), "--vx", "0.1", "--vy", "0", *SMALL, "--max-iter", "2", "--jobs", "1",
            "--no-progress"]
    assert main(args) == 1
    text = capfd.readouterr().out
    assert "1 failed" in text
    with h5py.File(out) as f:
        g = f["cells/0_0"]
        assert g.attrs["status"] == "failed" and not g.attrs["valid"]
        assert "Maximum_Iterations_Exceeded" in g.attrs["reason"]
        assert not f["reference/valid"][0, 0]
    assert (L.store_dir(out) / "vx+0.10_vy+0.00.failed.json").exists()
    assert main(args) == 1  # resumed: the failed cell is not solved again
    assert "solved 0 cells" in capfd.readouterr().out


def test_plan_tree_continuation_order():
    from gaitopt import _core as C
    from gaitopt import solve as S

    spec = load_robot()
    model = C.RobotModel.from_urdf(str(spec.urdf_path), list(spec.joint_names), spec.armature)
    probe = C.GaitProblem(model, S.make_options(C, spec, {}))
    gx, gy = L.parse_grid(L.DEFAULT_VX), L.parse_grid(L.DEFAULT_VY)
    assert len(gx) * len(gy) == 189
    cells = {(i, j) for i in range(len(gx)) for j in range(len(gy)) if gy[j] >= 0}
    variant = {c: probe.variant_for(gx[c[0]], gy[c[1]]) for c in cells}
    parent, dist = L.plan_tree(gx, gy, cells, variant)
    roots = [c for c, p in parent.items() if p is None]
    assert roots == [(10, 4)]  # (0, 0): in-place stepping first
    for c, p in parent.items():
        if p is None:
            continue
        assert abs(c[0] - p[0]) + abs(c[1] - p[1]) == 1  # a grid neighbour
        assert dist[p] < dist[c]
        if gy[c[1]] == 0.0:  # the in-place / forward row continues along itself (1d variants)
            assert gy[p[1]] == 0.0
        if variant[p] != variant[c]:  # a cross-variant start only where no same-variant path is cheaper
            assert dist[c] - dist[p] == L.CROSS_VARIANT_COST


@pytest.mark.parametrize("text,values", [("0:0.2:0.1", [0.0, 0.1, 0.2]), ("-0.4:0.4:0.1", None),
                                         ("0.3", [0.3]), ("-0.1,0,0.25", [-0.1, 0.0, 0.25])])
def test_parse_grid(text, values):
    g = L.parse_grid(text)
    if values is None:
        assert len(g) == 9 and g[4] == 0.0 and not np.signbit(g[4])
    else:
        assert np.allclose(g, values)


@pytest.mark.parametrize("args,needle", [
    (["--vx", "1:0:0.1"], "STOP < START"),
    (["--vx", "0:1:0"], "STEP must be > 0"),
    (["--vx", "0:0.25:0.1"], "not a multiple"),
    (["--vy", "a:b:c"], "not a number"),
    (["--vx", "0,0.2,0.1"], "strictly ascending"),
    (["--vx", "0:9:1"], "|v| <= 6"),
    (["--jobs", "0"], "--jobs must be >= 1"),
    (["--engine", "mpi"], "invalid choice"),
    (["--nodes", "2"], "nodes must be in"),
    (["-o", "/no/such/dir/lib.h5"], "does not exist"),
])
def test_bad_input_is_one_line_exit_2(args, needle, tmp_path, capfd):
    rc = main(["library", "-o", str(tmp_path / "x.h5"), "--vx", "0", "--vy", "0", *args])
    err = capfd.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and err[0].startswith("gaitopt: error:") and needle in err[0], err
    assert not (tmp_path / "x.h5").exists()


def test_store_with_other_options_or_in_use_is_refused(built, tmp_path, capfd):
    rc, src = built
    # other solver options than the store was made with
    assert main(["library", "-o", str(src), *GRID, "--nodes", "9", "--phase", "time", "--jobs", "1"]) == 2
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "nodes differ" in err[0]
    # a store locked by a running build
    store = L.store_dir(src)
    with open(store / L.LOCK, "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        assert main(["library", "-o", str(src), *GRID, *SMALL, "--jobs", "1"]) == 2
        err = capfd.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "another build" in err[0]
    if importlib.util.find_spec("ray") is None:
        assert main(["library", "-o", str(tmp_path / "r.h5"), "--vx", "0", "--vy", "0", "--engine", "ray"]) == 2
        assert "not installed" in capfd.readouterr().err
    assert os.path.exists(src)
