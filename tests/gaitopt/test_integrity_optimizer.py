"""Issue 44, the optimizer side: outputs are checked before any work (gaitopt solve / library),
an explicit --library must be readable, and gaitopt verify catches edits of derived data
(the dense reference, the grid, Bezier coefficients, a single node value)."""

from __future__ import annotations

import os
import shutil
import time

import h5py
import numpy as np
import pytest

from gaitopt import atomic
from gaitopt import libbuild as L
from gaitopt import solve as S
from gaitopt.atomic import OutputPathError, check_output_dir, check_output_path
from gaitopt.cli import main
from gaitopt.gaits.library import GaitLibrary, bundled_library
from gaitopt.gaits.reader import read_gait
from gaitopt.gaits.schema import LibraryError
from gaitopt.gaits.writer import write_gait
from gaitopt.libbuild.assembly import assemble_library
from gaitopt.robot import load_robot
from gaitopt.robot.pinmodel import NB
from gaitopt.verify import verify_gait

BUNDLED = bundled_library(load_robot().robot_dir)
#: Two solved two-domain (state phase) cells of the bundled library, vy = 0.1, and their mirrors.
VX, VY = (0.2, 0.3), (-0.1, 0.1)


@pytest.fixture(scope="module")
def spec():
    return load_robot()


def _bundled_cell(vx, vy):
    with h5py.File(BUNDLED) as f:
        gx, gy = f["grid/vx"][()], f["grid/vy"][()]
    return f"{int(np.argmin(abs(gx - vx)))}_{int(np.argmin(abs(gy - vy)))}"


@pytest.fixture(scope="module")
def gait_file(tmp_path_factory, spec):
    """A bundled cell as a 1x1 gait file (THE writer)."""
    g = read_gait(BUNDLED, cell=_bundled_cell(0.3, 0.1), spec=spec)
    out = tmp_path_factory.mktemp("gait") / "gait.h5"
    write_gait(out, g, spec, g.pop("options"), created_by="test")
    return out


@pytest.fixture(scope="module")
def small_library(tmp_path_factory, spec):
    """A 2 x 2 library assembled from a cell store of bundled cells (vy < 0 mirrored by reference)."""
    root = tmp_path_factory.mktemp("lib")
    out = root / "lib.h5"
    store = L.store_dir(out)
    store.mkdir()
    for vx in VX:
        for vy in VY:
            g = read_gait(BUNDLED, cell=_bundled_cell(vx, vy), spec=spec)
            extra = {"source": g.get("source", "solved")}
            if extra["source"] == "mirror":
                extra["mirror_of"] = L.cell_name(vx, -vy)
            g["extra"] = extra
            write_gait(store / f"{L.cell_name(vx, vy)}.h5", g, spec, g.pop("options"), created_by="test")
    with h5py.File(BUNDLED) as f:
        built_with = {"build_options": f.attrs["build_options"]}  # the bundled formulation
    assemble_library(out, store, np.array(VX), np.array(VY), spec, extra_attrs=built_with)
    with h5py.File(out) as f:
        assert "mirror_of_cell" in f["cells/1_0"].attrs  # the mirrored cell is stored by reference
    return out


def _edit(path, edit, cell):
    with h5py.File(path, "r+") as f:
        c = f[f"cells/{cell}"]
        ix, iy = (int(x) for x in cell.split("_"))
        if edit == "reference/q":
            f["reference/q"][ix, iy, 10, 3] += 0.5
        elif edit == "reference/frequency":
            f["reference/frequency"][ix, iy] += 0.3
        elif edit == "grid/vx":
            f["grid/vx"][ix] += 0.05
        elif edit == "bezier":
            b = c["domain0/bezier"][()]
            b[4, 2] += 0.05
            c["domain0/bezier"][...] = b
        elif edit == "reference/phase":
            f["reference/phase"][7] += 0.003
        elif edit == "reference/valid":
            f["reference/valid"][ix, iy] = False
        elif edit == "q":  # one joint (the swing ankle: its node dynamics hardly change) at one node
            q = c["domain0/q"][()]
            q[6, NB + load_robot().joint_names.index("left_ankle_pitch")] += 0.01
            c["domain0/q"][...] = q


EDITS = [
    ("reference/q", "reference/q"),
    ("reference/frequency", "reference/frequency"),
    ("grid/vx", "grid = the cells' commands"),
    ("bezier", "virtual constraints (Bezier outputs)"),
    ("q", "collocation defects q"),
    ("reference/phase", "reference/phase"),
    ("reference/valid", "reference/valid"),
]


def test_unedited_copies_pass(gait_file, small_library, spec, capsys):
    rep = verify_gait(gait_file, spec)
    assert rep.ok, rep.table()
    for name in (
        "collocation defects q",
        "virtual constraints (Bezier outputs)",
        "reference/q",
        "phase range = pelvis x",
    ):
        assert rep[name].applicable and rep[name].value < 1e-2 * rep[name].tol, rep.table()
    assert main(["verify", str(gait_file)]) == 0
    assert "grid = the cells' commands" in capsys.readouterr().out
    assert main(["verify", str(small_library)]) == 0
    assert "4/4 valid cells pass every check" in capsys.readouterr().out
    GaitLibrary.open(small_library, robot_hash=spec.model_hash)


@pytest.mark.parametrize("edit, check", EDITS)
def test_an_edited_gait_file_fails_naming_the_check(gait_file, tmp_path, edit, check, capsys):
    p = tmp_path / "edited.h5"
    shutil.copy(gait_file, p)
    _edit(p, edit, "0_0")
    assert main(["verify", str(p)]) == 1
    out = capsys.readouterr().out
    last = out.strip().splitlines()[-1]
    assert "FAILED:" in last and check in last.split("FAILED:")[1], out


@pytest.mark.parametrize("edit, check", EDITS)
def test_an_edited_library_cell_fails_naming_the_check(small_library, tmp_path, edit, check, capsys):
    """The edit is in cell 1_1 (not the first cell): verify checks every cell of a library."""
    p = tmp_path / "edited.h5"
    shutil.copy(small_library, p)
    _edit(p, edit, "1_1")
    assert main(["verify", str(p)]) == 1
    out = capsys.readouterr().out
    if edit == "grid/vx":
        assert "grid = the cells' commands: FAIL (cell 1_" in out, out
    elif edit == "reference/valid":  # the file-level flag check sees it too
        assert "reference/valid = the cells' valid: FAIL (cell 1_1: stored False, cell True)" in out, out
    else:
        line = next(x for x in out.splitlines() if x.startswith("cell 1_1: FAILED"))
        assert check in line, out
    if edit == "q":  # the node dynamics alone do not see it: the collocation defect does
        rep = verify_gait(p, cell="1_1")
        assert "dynamics (nodes)" not in rep.failed() and "collocation defects q" in rep.failed(), rep.table()
        assert rep["collocation defects q"].value == pytest.approx(0.01, rel=0.05)


def test_verify_refuses_an_unknown_cell(small_library, capsys):
    assert main(["verify", str(small_library), "--cell", "7_7"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gaitopt verify: error:") and "no cell '7_7'" in err and err.count("\n") == 1


# ------------------------------------------------------------------ output paths
class _Started(Exception):
    """Raised by the stubbed work functions: the command got past its input checks."""


@pytest.fixture
def no_work(monkeypatch):
    """The solve / build must never start: their first steps raise."""

    def started(*a, **k):
        raise _Started()

    monkeypatch.setattr(S, "make_problem", started)
    monkeypatch.setattr(L, "build_library", started)
    return started


def _unwritable_dir(tmp_path, monkeypatch):
    d = tmp_path / "ro"
    d.mkdir()
    if os.geteuid() == 0:  # root writes through file modes: inject the kernel's refusal
        real = atomic.tempfile.mkstemp

        def mkstemp(*a, dir=None, **k):
            if dir is not None and os.path.abspath(dir) == str(d):
                raise PermissionError(13, "Permission denied")
            return real(*a, dir=dir, **k)

        monkeypatch.setattr(atomic.tempfile, "mkstemp", mkstemp)
    else:
        d.chmod(0o555)
    return d


@pytest.mark.parametrize("cmd", ["solve", "library"])
@pytest.mark.parametrize(
    "case, needle",
    [
        ("proc", "is not writable"),
        ("dir", "is a directory"),
        ("readonly", "is not writable"),
        ("missing", "does not exist"),
    ],
)
def test_bad_output_is_refused_before_the_work(cmd, case, needle, tmp_path, monkeypatch, no_work, capfd):
    out = {"proc": "/proc/x.h5", "dir": str(tmp_path), "missing": str(tmp_path / "no" / "x.h5"), "readonly": None}[case]
    if case == "readonly":
        out = str(_unwritable_dir(tmp_path, monkeypatch) / "x.h5")
    t0 = time.perf_counter()
    rc = main([cmd, "-o", out, "--vx", "0.3", "--vy", "0"])
    elapsed = time.perf_counter() - t0
    cap = capfd.readouterr()
    err = cap.err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and err[0].startswith(f"gaitopt {cmd}: error:") and needle in err[0], err
    assert out in err[0]
    assert elapsed < 5.0 and "Ipopt" not in cap.out + cap.err
    assert not os.path.exists(out) or os.path.isdir(out)
    leftovers = [p for p in tmp_path.rglob("*") if p.name.endswith(".tmp")]
    assert leftovers == []


def test_check_output_path_rules(tmp_path):
    check_output_path(tmp_path / "fine.h5")
    (tmp_path / "exists.h5").write_bytes(b"x")
    check_output_path(tmp_path / "exists.h5")  # overwriting is allowed by default
    with pytest.raises(OutputPathError, match="exists; choose another name"):
        check_output_path(tmp_path / "exists.h5", overwrite=False)
    with pytest.raises(OutputPathError, match="not a regular file"):
        check_output_path("/dev/null")
    with pytest.raises(OutputPathError, match="is a directory"):
        check_output_path(str(tmp_path / "sub") + os.sep)
    with pytest.raises(OutputPathError, match="not a directory"):
        check_output_path(tmp_path / "exists.h5" / "x.h5")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["exists.h5"]  # the probe is gone


# ------------------------------------------------------------------ --library
def test_library_missing_or_corrupt_is_an_error_unless_cold(small_library, tmp_path, no_work, capfd):
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(small_library.read_bytes()[:200_000])
    not_lib = tmp_path / "not_lib.h5"
    with h5py.File(not_lib, "w") as f:
        f.attrs["format"] = "something else"
    for bad, needle in (
        (tmp_path / "missing.h5", "does not exist"),
        (truncated, "is not an HDF5 file"),
        (not_lib, "is not a gait library"),
    ):
        rc = main(["solve", "--vx", "0.3", "-o", str(tmp_path / "g.h5"), "--library", str(bad)])
        err = capfd.readouterr().err.strip().splitlines()
        assert rc == 2
        assert len(err) == 1 and err[0].startswith("gaitopt solve: error: --library:") and needle in err[0], err
    # --cold ignores the library: the solve starts (the stub raises)
    for bad in (tmp_path / "missing.h5", truncated, not_lib):
        with pytest.raises(_Started):
            main(["solve", "--vx", "0.3", "-o", str(tmp_path / "g.h5"), "--library", str(bad), "--cold"])
    # a good library passes the check
    with pytest.raises(_Started):
        main(["solve", "--vx", "0.3", "-o", str(tmp_path / "g.h5"), "--library", str(small_library)])
    assert not (tmp_path / "g.h5").exists()


def test_library_start_strict_refuses_a_bad_cell(small_library, tmp_path, spec):
    """A library whose reference opens but whose cells are broken: an explicit --library is an
    error (strict), the default (bundled) one would fall back to the cold start."""
    from gaitopt import _core as C

    p = tmp_path / "broken.h5"
    shutil.copy(small_library, p)
    with h5py.File(p, "r+") as f:
        del f.attrs["content_sha256"]  # a legacy file: the reader itself must see the damage
        for c in f["cells"].values():
            if "domain0" in c:
                del c["domain0/q"]
    opts = S.make_options(C, spec, {})  # the bundled library's formulation
    with pytest.raises(LibraryError, match="lacks dataset"):
        S.library_start(C, spec, opts, None, 0.3, 0.1, path=str(p), strict=True)
    start = S.library_start(C, spec, opts, None, 0.3, 0.1, path=str(p))
    assert start.guess is None and "lacks dataset" in start.label


# ------------------------------------------------------------------ content hash
def test_the_writer_seals_and_verify_catches_what_the_derived_checks_cannot(small_library, tmp_path, no_work, capsys):
    from gaitopt.gaits.content import CONTENT_HASH, check_content

    assert check_content(small_library) is True  # assemble_library stores the hash
    p = tmp_path / "edited.h5"
    shutil.copy(small_library, p)
    with h5py.File(p, "r+") as f:  # an option no check ties to the trajectories
        f["cells/1_1/options"].attrs["mu"] = 0.9
    assert main(["verify", str(p)]) == 1
    out = capsys.readouterr().out
    assert "content hash: FAIL" in out and "4/4 valid cells pass every check; FAILED: content hash" in out, out
    rc = main(["solve", "--vx", "0.3", "-o", str(tmp_path / "g.h5"), "--library", str(p)])
    err = capsys.readouterr().err
    assert rc == 2 and "--library:" in err and f"does not match its {CONTENT_HASH}" in err, err


def test_a_legacy_file_passes_and_seal_adds_the_hash_only_after_verify(gait_file, tmp_path, capsys):
    from gaitopt.gaits.content import CONTENT_HASH, check_content

    legacy = tmp_path / "legacy.h5"
    shutil.copy(gait_file, legacy)
    with h5py.File(legacy, "r+") as f:
        del f.attrs[CONTENT_HASH]
    assert check_content(legacy) is False
    assert main(["verify", str(legacy)]) == 0
    assert "legacy file without a content hash" in capsys.readouterr().out
    # an edited legacy file is not sealed (and not touched)
    bad = tmp_path / "bad.h5"
    shutil.copy(legacy, bad)
    _edit(bad, "bezier", "0_0")
    before = bad.read_bytes()
    assert main(["verify", "--seal", str(bad)]) == 1
    assert "not sealed" in capsys.readouterr().out and bad.read_bytes() == before
    # the unedited one is sealed in place (atomically), and then an edit is caught by the hash too
    assert main(["verify", "--seal", str(legacy)]) == 0
    assert f"sealed       {legacy}: {CONTENT_HASH} = " in capsys.readouterr().out
    assert check_content(legacy) is True and [p.name for p in tmp_path.iterdir() if ".tmp" in p.name] == []
    with h5py.File(legacy, "r+") as f:
        f["cells/0_0"].attrs["nat_knee_rms"] = 1.0
    assert main(["verify", str(legacy)]) == 1
    assert "FAILED: content hash" in capsys.readouterr().out


def test_an_edited_warm_start_file_is_refused_before_the_solve(gait_file, tmp_path, no_work, capfd):
    p = tmp_path / "warm.h5"
    shutil.copy(gait_file, p)
    with h5py.File(p, "r+") as f:
        f["cells/0_0/solver/x"][0] += 1.0  # the primal-dual point: only the hash sees it
    rc = main(["solve", "--vx", "0.3", "--vy", "0.1", "-o", str(tmp_path / "g.h5"), "--warm-start", str(p)])
    err = capfd.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and err[0].startswith("gaitopt solve: error: --warm-start:"), err
    assert "does not match its content_sha256" in err[0]


def _flip_low_byte(path, dataset):
    """Flip the lowest mantissa byte of the first value of an uncompressed dataset, in the
    raw file: a change of ~1e-16 relative that no physics or derived check can see."""
    with h5py.File(path, "r") as f:
        ds = f[dataset]
        assert ds.compression is None and ds.chunks is None
        offset = ds.id.get_offset()
    with open(path, "r+b") as fh:
        fh.seek(offset)
        b = fh.read(1)
        fh.seek(offset)
        fh.write(bytes([b[0] ^ 0x01]))


def test_a_flipped_byte_is_refused_naming_the_file(gait_file, small_library, tmp_path, no_work, capfd):
    g = tmp_path / "flipped.h5"
    shutil.copy(gait_file, g)
    _flip_low_byte(g, "cells/0_0/domain0/q")
    rep = verify_gait(g)
    assert rep.ok, rep.table()  # the trajectories' checks pass: only the hash sees it
    assert main(["verify", str(g)]) == 1
    out = capfd.readouterr().out
    assert "content does not match its content_sha256" in out and out.strip().endswith("FAILED: content hash"), out
    rc = main(["solve", "--vx", "0.3", "--vy", "0.1", "-o", str(tmp_path / "g.h5"), "--warm-start", str(g)])
    err = capfd.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1, err
    assert (
        err[0] == f"gaitopt solve: error: --warm-start: {g}: content does not match its content_sha256 "
        "(edited or corrupted)"
    ), err
    lib = tmp_path / "flipped_lib.h5"
    shutil.copy(small_library, lib)
    _flip_low_byte(lib, "cells/1_1/domain1/v")
    for argv in (["solve", "--vx", "0.3", "-o", str(tmp_path / "g.h5"), "--library", str(lib)], ["inspect", str(lib)]):
        assert main(argv) == 2
        err = capfd.readouterr().err.strip().splitlines()
        assert len(err) == 1 and f"{lib}: content does not match its content_sha256" in err[0], err
    assert not (tmp_path / "g.h5").exists()
    # the RL side and the benchmark read libraries through GaitLibrary.open: refused too
    from gaitopt.gaits.library import GaitLibrary
    from gaitopt.gaits.schema import LibraryError

    GaitLibrary.open(small_library)  # the intact one opens
    with pytest.raises(LibraryError, match=r"content does not match its content_sha256"):
        GaitLibrary.open(lib)


def test_an_edited_store_cell_is_not_taken_as_solved(gait_file, tmp_path):
    from gaitopt.libbuild.store import valid_cell_file

    good = tmp_path / "good.h5"
    shutil.copy(gait_file, good)
    assert valid_cell_file(good)
    _flip_low_byte(good, "cells/0_0/domain0/q")
    assert not valid_cell_file(good)  # the build solves it again instead of assembling it


def test_output_that_is_an_input_or_a_taken_store_name_is_refused(small_library, tmp_path, no_work, capfd):
    lib = tmp_path / "lib.h5"
    shutil.copy(small_library, lib)
    rc = main(["solve", "--vx", "0.3", "-o", str(lib), "--library", str(lib)])
    err = capfd.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and f"gait file {lib} is also an input" in err[0], err
    taken = tmp_path / "new.h5"
    L.store_dir(taken).write_text("not a folder")
    rc = main(["library", "-o", str(taken), "--vx", "0.3", "--vy", "0"])
    err = capfd.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1, err
    assert (
        err[0] == f"gaitopt library: error: the cell store {L.store_dir(taken)}: "
        f"{L.store_dir(taken)} exists and is not a directory"
    ), err


@pytest.fixture
def no_inspect(monkeypatch):
    from gaitopt import inspect_lib

    def started(*a, **k):
        raise _Started()

    monkeypatch.setattr(inspect_lib, "run", started)


@pytest.mark.parametrize(
    "flag, value, needle",
    [
        ("--video", "/proc/x.gif", "is not writable"),
        ("--video", "DIR", "is a directory"),
        ("--strip", "/proc/x.png", "is not writable"),
        ("--strip", "DIR/no/x.png", "does not exist"),
        ("--plot", "/proc/plots", "is not writable"),
        ("--html", "FILE/sub", "exists and is not a directory"),
        ("--video", "LIB", "is also an input"),
    ],
)
def test_inspect_outputs_are_checked_before_the_work(small_library, tmp_path, no_inspect, flag, value, needle, capfd):
    (tmp_path / "f.txt").write_text("x")
    value = value.replace("DIR", str(tmp_path)).replace("FILE", str(tmp_path / "f.txt"))
    value = value.replace("LIB", str(small_library))
    rc = main(["inspect", str(small_library), flag, value])
    err = capfd.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and err[0].startswith("gaitopt inspect: error:") and needle in err[0], err
    with pytest.raises(_Started):  # good outputs pass the checks
        main(["inspect", str(small_library), "--video", str(tmp_path / "v.gif"), "--plot", str(tmp_path / "a/b")])
    assert not (tmp_path / "a").exists()


def test_seal_of_an_unwritable_file_is_refused_before_the_checks(gait_file, tmp_path, monkeypatch, capfd):
    from gaitopt import verify as V

    d = _unwritable_dir(tmp_path, monkeypatch)
    p = d / "g.h5"
    shutil.copyfile(gait_file, p)
    monkeypatch.setattr(V, "verify_gait", lambda *a, **k: (_ for _ in ()).throw(_Started()))
    rc = main(["verify", "--seal", str(p)])
    err = capfd.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and f"--seal: gait file {p}" in err[0] and "is not writable" in err[0], err


def test_check_output_dir_rules(tmp_path, monkeypatch):
    check_output_dir(tmp_path)  # existing, writable
    check_output_dir(tmp_path / "new" / "deeper")  # created later with its parents
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # nothing created, the probe is gone
    (tmp_path / "f").write_text("x")
    with pytest.raises(OutputPathError, match="exists and is not a directory"):
        check_output_dir(tmp_path / "f" / "sub")
    with pytest.raises(OutputPathError, match="is not writable"):
        check_output_dir(_unwritable_dir(tmp_path, monkeypatch) / "sub")


def test_kernels_into_an_unwritable_cache_is_refused_before_compiling(tmp_path, monkeypatch, capfd):
    from gaitopt import kernels as K

    monkeypatch.setattr(S, "make_problem", lambda *a, **k: object())
    monkeypatch.setattr(K, "kernel_keys", lambda problem: {"a": True, "b": False})  # b is to be compiled
    monkeypatch.setattr(K, "compile_covering", lambda *a, **k: (_ for _ in ()).throw(_Started()))
    monkeypatch.setenv("GAITOPT_KERNEL_CACHE", "/proc/gaitopt-kernels")
    assert main(["kernels"]) == 2
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("gaitopt kernels: error: kernel cache /proc/gaitopt-kernels:"), err
    assert "is not writable" in err[0], err
    monkeypatch.setenv("GAITOPT_KERNEL_CACHE", str(tmp_path / "cache"))
    with pytest.raises(_Started):  # a writable cache: the compile starts
        main(["kernels"])
    monkeypatch.setattr(K, "kernel_keys", lambda problem: {"a": True})  # nothing to write: no check
    monkeypatch.setattr(K, "compile_covering", lambda *a, **k: ({"a": True}, 0))
    monkeypatch.setenv("GAITOPT_KERNEL_CACHE", "/proc/gaitopt-kernels")
    assert main(["kernels"]) == 0


def test_the_default_library_start_skips_a_library_that_fails_its_hash(small_library, tmp_path, spec):
    """The bundled library's start (not strict) falls back to the cold start, saying why."""
    from gaitopt import _core as C

    opts = S.make_options(C, spec, {})
    p = tmp_path / "lib.h5"
    shutil.copy(small_library, p)
    assert S.library_start(C, spec, opts, None, 0.3, 0.1, path=str(p)).guess is not None
    _flip_low_byte(p, "cells/1_1/domain1/v")
    start = S.library_start(C, spec, opts, None, 0.3, 0.1, path=str(p))
    assert (
        start.guess is None and start.label == f"{p}: content does not match its content_sha256 (edited or corrupted)"
    ), start.label


def test_hermite_simpson_mid_points_are_checked_against_the_nodes(spec):
    """A Hermite-Simpson gait stores mid-points the optimizer derives from the nodes: an edit
    of one of them (q_mid, v_mid, t_mid) fails the check; a trapezoidal gait has none (n/a)."""
    from types import SimpleNamespace

    from gaitopt.verify import load_gait_data
    from gaitopt.verify_derived import MID_CHECK, check_collocation
    from gaitopt.verify_types import Tolerances

    g, _ = load_gait_data(read_gait(BUNDLED, cell=_bundled_cell(0.3, 0.1), spec=spec), spec)
    tol = Tolerances()
    trap = {c.name: c for c in check_collocation(g, tol)}[MID_CHECK]
    assert not trap.applicable and trap.passed
    doms = []
    for d in g.doms:
        t, q, v, a = d["t"], d["q"], d["v"], d["a"]
        h = np.diff(t)[:, None]
        doms.append(
            {
                **d,
                "has_mid": True,
                "t_mid": (t[:-1] + t[1:]) / 2,
                "q_mid": (q[:-1] + q[1:]) / 2 + h / 8 * (v[:-1] - v[1:]),
                "v_mid": (v[:-1] + v[1:]) / 2 + h / 8 * (a[:-1] - a[1:]),
                "a_mid": (a[:-1] + a[1:]) / 2,
            }
        )
    hs = SimpleNamespace(opts={"collocation": "hermite-simpson"}, doms=doms)

    def mid_check():
        return {c.name: c for c in check_collocation(hs, tol)}[MID_CHECK]

    assert mid_check().applicable and mid_check().value < 1e-6, mid_check()
    for key, k, j, delta, where in (
        ("q_mid", 4, NB + 3, 0.01, "domain0 q_mid nodes 4-5"),
        ("v_mid", 2, 1, 0.01, "domain0 v_mid nodes 2-3"),
        ("t_mid", 6, None, 1e-3, "domain0 t_mid nodes 6-7"),
    ):
        saved = doms[0][key].copy()
        if j is None:
            doms[0][key][k] += delta
        else:
            doms[0][key][k, j] += delta
        c = mid_check()
        assert not c.passed and c.where.startswith(where), c
        doms[0][key] = saved
