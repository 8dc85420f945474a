"""The bundled library and files in the older layouts still read through the one reader."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from gaitopt.gaits.library import GaitLibrary
from gaitopt.gaits.reader import read_gait
from gaitopt.gaits.schema import DOMAINS, REFERENCE_FIELDS
from gaitopt.gaits.writer import write_gait, write_library
from gaitopt.robot import default_robot_dir, load_robot
from gaitopt.verify import verify_gait

BUNDLED = default_robot_dir() / "library.h5"


@pytest.fixture(scope="module")
def spec():
    return load_robot()


def test_bundled_library_opens(spec):
    lib = GaitLibrary.open(BUNDLED, robot_hash=spec.model_hash)
    with h5py.File(BUNDLED, "r") as f:
        coverage = f.attrs["coverage"]
        cells = sorted(f["cells"])
        mirrored = [c for c in cells if "mirror_of_cell" in f["cells"][c].attrs]
    assert f"{int(lib.valid_grid.sum())}/{lib.valid_grid.size}" == coverage
    assert mirrored, "the bundled library stores mirrored cells by reference"
    ref = lib.reference(np.linspace(0, 1, 7), np.full(7, 0.3), np.full(7, -0.15))
    assert ref.q.shape == (7, spec.nu) and np.all(np.isfinite(ref.q))


def test_every_bundled_cell_reads(spec):
    with h5py.File(BUNDLED, "r") as f:
        cells = sorted(f["cells"])
        valid = f["reference/valid"][()]
    for c in cells:
        ix, iy = (int(x) for x in c.split("_"))
        g = read_gait(BUNDLED, cell=c, spec=spec)
        if valid[ix, iy]:
            assert all(np.asarray(g[d]["q"]).shape[1] == 6 + spec.nu for d in DOMAINS), c


def test_a_mirrored_cell_verifies_and_round_trips(tmp_path, spec):
    with h5py.File(BUNDLED, "r") as f:
        cell = next(c for c in sorted(f["cells"]) if "mirror_of_cell" in f["cells"][c].attrs)
    g = read_gait(BUNDLED, cell=cell, spec=spec)
    assert verify_gait(g, spec).ok
    p = tmp_path / "one.h5"
    options = g.pop("options")
    for k in ("attrs", "joint_names", "reference"):
        g.pop(k)
    write_gait(p, g, spec, options)
    back = read_gait(p, spec=spec)
    for d in DOMAINS:
        for k in ("t", "q", "v", "a", "u", "wrench"):
            np.testing.assert_array_equal(back[d][k], g[d][k])
    assert back["options"] == options


def test_a_version_1_library_reads(tmp_path):
    """Format v1 (no ``configuration``, byte-string attributes, no mirrored cells)."""
    p = tmp_path / "v1.h5"
    names = ["left_a", "right_a"]
    n_s = 8
    ref = {"phase": np.arange(n_s) / n_s, "frequency": np.ones((1, 1)), "valid": np.ones((1, 1), bool)}
    for k, tr in REFERENCE_FIELDS.items():
        ref[k] = np.zeros((1, 1, n_s) + tuple(2 if t is None else t for t in tr))
    ref["base_quat"][..., 0] = 1.0
    write_library(
        p,
        robot_name="r",
        robot_hash="h",
        created_by="x",
        joint_names=names,
        grid_vx=[0.0],
        grid_vy=[0.0],
        reference=ref,
        cells={
            (0, 0): {
                "vx": 0.0,
                "vy": 0.0,
                "status": "ok",
                "domains": [{"t": np.arange(3.0), "q": np.zeros((3, 8))}, {"t": np.arange(3.0), "q": np.zeros((3, 8))}],
            }
        },
    )
    with h5py.File(p, "r+") as f:  # as version 1 wrote it: no content hash either
        f.attrs["version"] = 1
        del f.attrs["configuration"]
        f.attrs.pop("content_sha256", None)
        f.attrs["format"] = np.bytes_(b"gaitopt-gait-library")
        f["cells/0_0"].attrs["status"] = np.bytes_(b"ok")
    lib = GaitLibrary.open(p, robot_hash="h")
    assert lib.joint_names == tuple(names) and lib.valid_grid.all()
    with h5py.File(p, "r") as f:
        assert f["cells/0_0/domain1"].attrs["phase_min"] == 0.5


def test_cell_validity_rule(tmp_path, spec):
    """The one rule (gaitopt.gaits.schema.cell_is_valid) agrees with what the writers record in
    /reference/valid, and reads the older attribute codings (text flags, byte-string status)."""
    from gaitopt.gaits.schema import cell_is_valid
    from gaitopt.gaits.synthetic import write_synthetic_library

    p = tmp_path / "lib.h5"
    write_synthetic_library(
        str(p),
        spec.joint_names,
        spec.standing_q,
        grid_vx=(0.0, 0.5),
        grid_vy=(0.0,),
        num_samples=8,
        failed_cells=[(1, 0)],
    )
    with h5py.File(p, "r") as f:
        valid = f["reference/valid"][()]
        seen = {tuple(int(x) for x in k.split("_")): cell_is_valid(dict(g.attrs)) for k, g in f["cells"].items()}
    assert seen == {(0, 0): True, (1, 0): False} and seen == {k: bool(valid[k]) for k in seen}
    assert cell_is_valid({"valid": np.bool_(False), "status": "ok"}) is False  # the flag decides where present
    assert cell_is_valid({"valid": "true"}) and not cell_is_valid({"valid": b"0"})
    assert cell_is_valid({"status": np.bytes_(b"ok")}) and not cell_is_valid({"status": "failed"})
    assert not cell_is_valid({})
