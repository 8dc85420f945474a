"""`gaitopt library`: a tiny grid is built in parallel, resumed after an interruption, mirrored,
verified, and read back through GaitLibrary; bad input is refused (exit 2, one line)."""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import os
import shutil
import socket
import subprocess
import sys

import h5py
import numpy as np
import pytest

from gaitopt import libbuild as L
from gaitopt.cli import main
from gaitopt.gaits.library import GaitLibrary
from gaitopt.gaits.mirror import mirror_gait
from gaitopt.gaits.reader import read_gait
from gaitopt.gaits.schema import GaitFileError
from gaitopt.gaits.writer import COMPRESS_MIN_BYTES
from gaitopt.libbuild.plan import liftable, neighbours
from gaitopt.libbuild.store import locked
from gaitopt.locks import output_lock
from gaitopt.robot import load_robot
from gaitopt.verify import VerifyError, verify_gait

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
        assert int(f.attrs["version"]) == 2 and f.attrs["solver_points"]
        assert f["reference/q"].compression == "gzip" and f["reference/q"].dtype == np.float32
        for ix, vx in enumerate(GX):
            for iy, vy in enumerate(GY):
                g = f[f"cells/{ix}_{iy}"]
                assert g.attrs["status"] == "ok" and g.attrs["valid"]
                assert g.attrs["vx"] == pytest.approx(vx) and g.attrs["vy"] == pytest.approx(vy)
                assert g.attrs["source"] == ("mirror" if vy < 0 else "solved")
                if vy >= 0:  # solved cells: trajectories and the solver record (warm starts)
                    assert {"domain0", "domain1", "options", "solver"} <= set(g)
                    assert "mirror_of_cell" not in g.attrs
                    assert {"x", "lam_g", "lam_x"} <= set(g["solver"])
                else:  # mirrored cells: by reference to their source cell, attributes only
                    assert len(g) == 0
                    assert g.attrs["mirror_of_cell"] == _cell(GX, GY, vx, -vy)
                    assert g.attrs["mirror_of"] == L.cell_name(vx, -vy)
                    assert g.attrs["period"] == f[f"cells/{_cell(GX, GY, vx, -vy)}"].attrs["period"]
    # every stored cell passes the independent verification
    for ix in range(2):
        for iy in range(3):
            gait = read_gait(out, cell=f"{ix}_{iy}")
            assert verify_gait(gait, spec).ok, (ix, iy, verify_gait(gait, spec).failed())
    # continuation: only the first cell started cold, the others from a neighbour
    starts = {(vx, vy): read_gait(store / f"{L.cell_name(vx, vy)}.h5")["start"] for vx in GX for vy in GY if vy >= 0}
    assert sum(s == "cold" for s in starts.values()) == 1, starts
    assert "warm:vx+0.00_vy+0.00" in starts.values() and "warm:vx+0.00_vy+0.10" in starts.values()
    # the first two-domain cell warm-starts from the lift of its one-step neighbour
    assert starts[(0.0, 0.1)] == "warm:vx+0.00_vy+0.00", starts


def _assert_same_gait(a, b, atol=1e-12):
    for d in ("domain0", "domain1"):
        assert set(a[d]) == set(b[d]), d
        for k in ("t", "q", "v", "a", "u", "wrench", "bezier", "output_joints"):
            assert np.allclose(a[d][k], b[d][k], rtol=0, atol=atol), (d, k)
        for k in ("v_minus", "v_plus", "impulse"):
            assert np.allclose(a[d]["impact"][k], b[d]["impact"][k], rtol=0, atol=atol), (d, k)
        for k in ("stance", "phase_type", "phase_min", "phase_max"):
            assert a[d][k] == b[d][k], (d, k)


def test_mirror_half_is_the_mirrored_cell(built, spec):
    rc, out = built
    store = L.store_dir(out)
    for vx in GX:
        src = read_gait(out, cell=_cell(GX, GY, vx, 0.1))
        mir = read_gait(out, cell=_cell(GX, GY, vx, -0.1))  # rebuilt from its source cell
        assert mir["mirror_of"] == L.cell_name(vx, 0.1)
        assert mir["mirror_of_cell"] == _cell(GX, GY, vx, 0.1)
        assert mir["source"] == "mirror" and mir["start"] == "mirror:" + L.cell_name(vx, 0.1)
        assert mir["vy"] == pytest.approx(-0.1) and mir["status"] == "ok" and mir["valid"] is True
        assert mir["options"] == src["options"] and "solver" not in mir
        assert mir["joint_names"] == spec.joint_names and mir["attrs"]["robot_hash"] == spec.model_hash
        _assert_same_gait(mir, mirror_gait(src, spec))
        # ... equal to the mirrored cell as stored (in full) in the cell store
        stored = read_gait(store / f"{L.cell_name(vx, -0.1)}.h5")
        _assert_same_gait(mir, stored)
        for k in ("period", "objective", "step_length", "step_width", "C_et", "peak_torque_ratio"):
            assert mir[k] == stored[k], k
        # its reference row is its own (the mirrored cell's), not the source's
        assert np.array_equal(mir["reference"]["q"], stored["reference"]["q"])
        assert not np.allclose(mir["reference"]["q"], src["reference"]["q"])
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
    for vx in GX:
        for vy in GY:
            ref = lib.reference(lib.phase, np.full(n_s, vx), np.full(n_s, vy))
            assert not ref.clamped.any() and ref.valid.all()
            with h5py.File(store / f"{L.cell_name(vx, vy)}.h5") as f:
                r = f["reference"]
                assert np.allclose(ref.q, r["q"][0, 0], atol=1e-5)
                assert np.allclose(ref.dq, r["dq"][0, 0], atol=1e-4)
                assert np.allclose(ref.feet_rel_com, r["feet_rel_com"][0, 0], atol=1e-5)
                assert np.allclose(ref.base_height, r["base_height"][0, 0], atol=1e-5)
                assert np.allclose(ref.frequency, r["frequency"][0, 0], rtol=1e-6)


def _store_copy(built, tmp_path):
    rc, src = built
    out = tmp_path / "lib.h5"
    store = L.store_dir(out)
    shutil.copytree(L.store_dir(src), store)
    (store / L.LOCK).unlink(missing_ok=True)
    return out, store


def test_slim_library_drops_only_the_solver_points(built, spec, tmp_path, capfd):
    """--slim: no primal-dual points in the library (the store keeps them), the same reference,
    mirrored cells still readable and verified; a slim cell warm-starts from its trajectories."""
    from gaitopt import _core as core
    from gaitopt.solve import warm_from_gait

    rc, src = built
    out, store = _store_copy(built, tmp_path)
    # a complete store: the CLI only re-assembles it (no solves)
    assert main(["library", "-o", str(out), *GRID, *SMALL, "--jobs", "1", "--no-progress", "--slim"]) == 0
    assert "solved 0 cells, mirrored 0" in capfd.readouterr().out
    full = tmp_path / "full.h5"
    L.assemble_library(full, store, GX, GY, spec)
    with h5py.File(out) as fs, h5py.File(full) as ff, h5py.File(src) as fb:
        assert not fs.attrs["solver_points"] and ff.attrs["solver_points"]
        for k in fb["reference"]:
            assert np.array_equal(fs["reference"][k][()], ff["reference"][k][()], equal_nan=True), k
            assert np.array_equal(fs["reference"][k][()], fb["reference"][k][()], equal_nan=True), k
        for ix in range(len(GX)):
            for iy, vy in enumerate(GY):
                gs, gf = fs[f"cells/{ix}_{iy}"], ff[f"cells/{ix}_{iy}"]
                assert set(gs) == set(gf) and set(gs.attrs) == set(gf.attrs)
                for a, v in gf.attrs.items():
                    assert np.array_equal(gs.attrs[a], v, equal_nan=np.asarray(v).dtype.kind == "f"), a
                if vy >= 0:
                    assert len(gs["solver"]) == 0
                    assert gs["solver"].attrs["variant"] == gf["solver"].attrs["variant"]
                    assert {"x", "lam_g", "lam_x"} <= set(gf["solver"])
                    for d in ("domain0", "domain1"):
                        assert np.array_equal(gs[d]["q"][()], gf[d]["q"][()])
        # small datasets contiguous and uncompressed, large ones gzip
        ds = ff[f"cells/{_cell(GX, GY, 0.0, 0.0)}/domain0/q"]
        assert (ds.compression == "gzip") == (ds.nbytes > COMPRESS_MIN_BYTES)
        imp = ff[f"cells/{_cell(GX, GY, 0.0, 0.0)}/domain0/impact/impulse"]
        assert imp.compression is None and imp.chunks is None
    assert os.path.getsize(out) < os.path.getsize(full)
    with h5py.File(store / f"{L.cell_name(0.0, 0.0)}.h5") as f:  # the store keeps the points
        assert {"x", "lam_g", "lam_x"} <= set(f["cells/0_0/solver"])
    lib = GaitLibrary.open(out, robot_hash=spec.model_hash)
    assert lib.valid_grid.all()
    mir = read_gait(out, cell=_cell(GX, GY, 0.1, -0.1))
    assert verify_gait(mir, spec).ok
    _assert_same_gait(mir, read_gait(src, cell=_cell(GX, GY, 0.1, -0.1)))
    # warm start from a slim cell: no primal-dual point, its trajectories are the guess
    cell = read_gait(out, cell=_cell(GX, GY, 0.1, 0.1))
    assert set(cell["solver"]) == {"variant"}
    warm, guess = warm_from_gait(core, cell)
    assert warm is None and len(guess) == 2
    warm, _ = warm_from_gait(core, read_gait(full, cell=_cell(GX, GY, 0.1, 0.1)))
    assert warm is not None and warm.variant == cell["solver"]["variant"]


def test_mirror_by_reference_needs_its_robot(built, spec):
    rc, out = built
    other = dataclasses.replace(spec, model_hash="0" * 64)
    cell = _cell(GX, GY, 0.1, -0.1)
    with pytest.raises(GaitFileError) as e:
        read_gait(out, cell=cell, spec=other)
    msg = str(e.value)
    assert "\n" not in msg
    assert f"cell {cell} is stored as the mirror of cell {_cell(GX, GY, 0.1, 0.1)}" in msg
    assert "needs the robot it was made for" in msg and "--robot" in msg
    # a cell with its own trajectories does not need the robot
    assert read_gait(out, cell=_cell(GX, GY, 0.1, 0.1), spec=other)["vy"] == pytest.approx(0.1)
    # gaitopt verify / solve --warm-start read cell 0_0: here (vx, vy) = (0, -0.1), a mirror
    assert _cell(GX, GY, 0.0, -0.1) == "0_0"
    with pytest.raises(VerifyError, match="stored as the mirror of cell 0_2"):
        verify_gait(out, other)
    assert verify_gait(out, spec).ok


def test_stale_mirror_is_stored_in_full(built, spec, tmp_path):
    """A store mirror that is not exactly mirror_gait(source) (e.g. the source was re-solved
    after it) keeps its own trajectories in the library instead of a wrong reference."""
    from gaitopt.gaits.writer import write_gait

    out, store = _store_copy(built, tmp_path)
    name = L.cell_name(0.0, -0.1)
    stale = read_gait(store / f"{name}.h5")
    stale["domain0"]["q"] = stale["domain0"]["q"] + 1e-6
    extra = {k: stale[k] for k in ("source", "mirror_of", "start", "step_length")}
    write_gait(store / f"{name}.h5", {**stale, "extra": extra}, spec, stale["options"])
    L.assemble_library(out, store, GX, GY, spec)
    ix, iy = _cell(GX, GY, 0.0, -0.1).split("_")
    with h5py.File(out) as f:
        g = f[f"cells/{ix}_{iy}"]
        assert "mirror_of_cell" not in g.attrs and {"domain0", "domain1", "options"} <= set(g)
        assert "mirror_of_cell" in f[f"cells/{_cell(GX, GY, 0.1, -0.1)}"].attrs
    got = read_gait(out, cell=f"{ix}_{iy}")
    assert np.allclose(got["domain0"]["q"], stale["domain0"]["q"], rtol=0, atol=1e-15)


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
    res = L.build_library(
        L.BuildConfig(output=str(out), grid_vx=GX, grid_vy=GY, options=OPTIONS, jobs=1, progress=False),
        log=lambda *a: None,
    )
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
    res2 = L.build_library(
        L.BuildConfig(output=str(out), grid_vx=GX, grid_vy=GY, options=OPTIONS, jobs=1, progress=False),
        log=lambda *a: None,
    )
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
    res = L.build_library(
        L.BuildConfig(output=str(out), grid_vx=GX, grid_vy=GY, options=OPTIONS, jobs=2, engine="dask", progress=False),
        log=lambda *a: None,
    )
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
    args = [
        "library",
        "-o",
        str(out),
        "--vx",
        "0.1",
        "--vy",
        "0",
        *SMALL,
        "--max-iter",
        "2",
        "--jobs",
        "1",
        "--no-progress",
    ]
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
        if variant[p] == variant[c] or liftable(variant[p], variant[c]):
            assert dist[c] - dist[p] == 1.0  # primal-dual start: same variant, or a lifted 1d gait
        else:  # a cross-phase start only where no primal-dual path is cheaper
            assert dist[c] - dist[p] == L.CROSS_VARIANT_COST
    # with the default (auto) phase some two-domain cells start from a lifted one-step cell
    lifted = [c for c, p in parent.items() if p is not None and liftable(variant[p], variant[c])]
    assert lifted, "expected two-domain cells started from a lifted one-step cell"
    # no cell starts from a trajectory guess where a primal-dual parent is as close: at the
    # phase switch (vx = +-0.2, vy = 0.1) both (+-0.1, 0.1) and the liftable (+-0.2, 0) are
    # 2 + CROSS_VARIANT_COST away; the lifted one must win the tie
    for c, p in parent.items():
        if p is None or variant[p] == variant[c] or liftable(variant[p], variant[c]):
            continue
        for n in neighbours(*c, len(gx), len(gy)):
            if n in dist and (variant[n] == variant[c] or liftable(variant[n], variant[c])):
                assert dist[n] + 1.0 > dist[c] + 1e-9, (c, p, n)
    # and ties between primal-dual parents go to the same variant: few lifted cells
    assert len(lifted) <= 4, lifted
    for vx in (-0.2, 0.2):
        c = (int(np.argmin(abs(gx - vx))), int(np.argmin(abs(gy - 0.1))))
        assert parent[c] == (c[0], int(np.argmin(abs(gy))))  # the one-step cell below it


@pytest.mark.parametrize(
    "text,values",
    [("0:0.2:0.1", [0.0, 0.1, 0.2]), ("-0.4:0.4:0.1", None), ("0.3", [0.3]), ("-0.1,0,0.25", [-0.1, 0.0, 0.25])],
)
def test_parse_grid(text, values):
    g = L.parse_grid(text)
    if values is None:
        assert len(g) == 9 and g[4] == 0.0 and not np.signbit(g[4])
    else:
        assert np.allclose(g, values)


@pytest.mark.parametrize(
    "args,needle",
    [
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
    ],
)
def test_bad_input_is_one_line_exit_2(args, needle, tmp_path, capfd):
    rc = main(["library", "-o", str(tmp_path / "x.h5"), "--vx", "0", "--vy", "0", *args])
    err = capfd.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and err[0].startswith("gaitopt library: error:") and needle in err[0], err
    assert not (tmp_path / "x.h5").exists()


def test_store_with_other_options_or_in_use_is_refused(built, tmp_path, capfd):
    rc, src = built
    # other solver options than the store was made with
    assert main(["library", "-o", str(src), *GRID, "--nodes", "9", "--phase", "time", "--jobs", "1"]) == 2
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "nodes differ" in err[0]
    # a store locked by a running build (gaitopt.locks.output_lock): the refusal names the holder
    store = L.store_dir(src)
    with output_lock(store, "the library cell store"):
        assert main(["library", "-o", str(src), *GRID, *SMALL, "--jobs", "1"]) == 2
        err = capfd.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "the library cell store" in err[0] and "is in use by" in err[0], err
        assert f"pid {os.getpid()} on {socket.gethostname()}" in err[0], err
    if importlib.util.find_spec("ray") is None:
        assert main(["library", "-o", str(tmp_path / "r.h5"), "--vx", "0", "--vy", "0", "--engine", "ray"]) == 2
        assert "not installed" in capfd.readouterr().err
    assert os.path.exists(src)


def test_discretisation_failure_is_refined(tmp_path, spec):
    """At 8 uniform nodes the 0.4 m/s gait converges but fails the mid-point dynamics check (too
    coarse); the build re-solves it at 12 nodes from its own trajectories and stores that gait."""
    out = tmp_path / "lib.h5"
    rc = main(
        [
            "library",
            "-o",
            str(out),
            "--vx",
            "0.4",
            "--vy",
            "0",
            *SMALL,
            "--mesh-grading",
            "0",
            "--style",
            "torque",
            "--jobs",
            "1",
            "--no-progress",
        ]
    )
    assert rc == 0
    gait = read_gait(out, cell="0_0", spec=spec)
    assert gait["start"] == "refine12:cold"
    assert gait["options"]["nodes"] == 12 and np.asarray(gait["domain0"]["t"]).shape == (12,)
    rep = verify_gait(gait, spec)
    assert rep.ok, rep.failed()
    # the coarse solution really failed that check (recorded in the cell's attempts)
    assert gait["attempts"] == 2


def test_store_lock_refuses_a_live_holder_and_takes_over_a_dead_ones(tmp_path, capfd):
    """The cell store's lock is gaitopt.locks.output_lock: a live holder is named in the
    refusal; the lock file of a build that died is taken over with a message naming it."""
    store = tmp_path / "lib.h5.cells"
    store.mkdir()
    with locked(store):
        with pytest.raises(L.BuildError, match=f"is in use by pid {os.getpid()} on "):
            with locked(store):
                pass
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True, check=True
    )
    pid = int(dead.stdout)  # a process that has exited: its flock is gone, its record stays
    (store / L.LOCK).write_text(json.dumps({"pid": pid, "host": "elsewhere", "command": "gaitopt library", "since": 0}))
    capfd.readouterr()
    with locked(store):
        err = capfd.readouterr().err
        assert "taking over the stale lock" in err and f"pid {pid} on elsewhere" in err, err
        assert json.loads((store / L.LOCK).read_text())["pid"] == os.getpid()
