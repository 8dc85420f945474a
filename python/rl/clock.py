"""The gait clock of an exported policy, self-contained in ``policy.json`` (no HDF5 at run time).

The policy's observation starts with the clock (phase, sin 2*pi*phase, cos 2*pi*phase).  The
phase starts at 0 and advances by ``f * dt`` per policy step (``dt = 1 / control.policy_hz``,
wrapped into [0, 1)), where the cycle frequency f [Hz] depends on the command (vx, vy).  During
training f comes from the gait library (:meth:`gaitopt.gaits.library.GaitLibrary.frequency`) or is
a constant.  :func:`clock_spec` writes it into ``policy.json["clock"]``:

* ``{"kind": "constant", "frequency": f, ...}``, or
* ``{"kind": "bilinear", "grid_vx": [...], "grid_vy": [...], "frequency": [[...]] (n_vx rows of
  n_vy), "outside_grid": "clamp", "rounding": "float32", "library_sha256": ...}``: the
  library's frequency on its (vx, vy) grid (failed cells already filled from the nearest valid
  one, as the library does), interpolated bilinearly with the command clamped to the grid; the
  library returns float32, and that rounded value is what the training clock advanced by.

:func:`clock_frequency` evaluates either form with numpy alone.  ``python -m rl.policy_meta
add-clock DIR`` (:mod:`rl.policy_meta`) adds the table to a policy exported before it existed (the shipped ones) and
seals ``policy.json`` again (:func:`gaitopt.integrity.write_sealed_json`) after checking every
file it lists.
"""

from __future__ import annotations

import os

import numpy as np

from gaitopt.gaits.library import GaitLibrary, file_sha256, recorded_library

__all__ = ["CLOCK_UPDATE", "clock_table", "clock_spec", "clock_frequency"]

#: How the phase advances, as written into policy.json.
CLOCK_UPDATE = (
    "phase = 0 at reset; after each policy step phase = (phase + frequency(vx, vy) / "
    "control.policy_hz) mod 1; clock block = (phase, sin 2 pi phase, cos 2 pi phase)"
)


def clock_table(library) -> dict:
    """The ``bilinear`` clock of a :class:`~gaitopt.gaits.library.GaitLibrary` (see module docstring)."""
    n_vx, n_vy = len(library.grid_vx), len(library.grid_vy)
    # the library's own frequency table, with its failed cells filled (what its query reads)
    freq = np.asarray(library._freq_flat, dtype=np.float64).reshape(n_vx, n_vy)
    return {
        "kind": "bilinear",
        "grid_vx": [float(x) for x in library.grid_vx],
        "grid_vy": [float(y) for y in library.grid_vy],
        "frequency": freq.tolist(),
        "outside_grid": "clamp",
        "rounding": "float32",
        "library_sha256": library.sha256,
        "update": CLOCK_UPDATE,
    }


def clock_spec(meta: dict, library: str | None = None, robot_dir: str | None = None) -> dict | None:
    """The ``clock`` entry for a policy's metadata: constant when ``meta["gait_frequency"]`` is a
    number, the library's table when it is ``"library"`` (``library``: the file; default the one
    ``meta["library"]`` records, :func:`gaitopt.gaits.library.recorded_library`); None when the
    metadata says neither.  ValueError when the library is missing or is not the recorded one."""
    gf = meta.get("gait_frequency")
    if gf is None:
        return None
    if gf != "library":
        return {"kind": "constant", "frequency": float(gf), "update": CLOCK_UPDATE}
    record = meta.get("library") or {}
    path = library or recorded_library(record, robot_dir)
    if not path or not os.path.isfile(path):
        raise ValueError(f"the policy's gait library {record.get('path')!r} is not here (give --library)")
    if record.get("sha256") and file_sha256(path) != record["sha256"]:
        raise ValueError(
            f"{path}: not the gait library the policy was trained with (sha256 differs from "
            "policy.json's library.sha256)"
        )
    return clock_table(GaitLibrary.open(path))


def _axis(grid: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower index and upper weight along one axis, x clamped to the grid."""
    n = len(grid)
    if n == 1:
        return np.zeros(x.shape, np.int64), np.zeros(x.shape)
    xc = np.clip(x, grid[0], grid[-1])
    i = np.clip(np.searchsorted(grid, xc, side="right") - 1, 0, n - 2)
    return i, (xc - grid[i]) / (grid[i + 1] - grid[i])


def clock_frequency(clock: dict, vx, vy, rounded: bool = True) -> np.ndarray:
    """The gait-cycle frequency [Hz] (float64 array) for commands ``vx``, ``vy`` (broadcast).

    ``rounded``: apply the table's ``rounding`` (float32: the value the training clock used);
    False gives the exact bilinear value.
    """
    vx, vy = np.broadcast_arrays(np.asarray(vx, np.float64), np.asarray(vy, np.float64))
    if clock["kind"] == "constant":
        return np.full(vx.shape, float(clock["frequency"]))
    if clock["kind"] != "bilinear":
        raise ValueError(f"unknown clock kind {clock['kind']!r}")
    gx, gy = np.asarray(clock["grid_vx"], np.float64), np.asarray(clock["grid_vy"], np.float64)
    table = np.asarray(clock["frequency"], np.float64).reshape(len(gx), len(gy))
    ix, wx = _axis(gx, vx)
    iy, wy = _axis(gy, vy)
    jx = np.minimum(ix + 1, len(gx) - 1)
    jy = np.minimum(iy + 1, len(gy) - 1)
    f = (
        (1 - wx) * (1 - wy) * table[ix, iy]
        + (1 - wx) * wy * table[ix, jy]
        + wx * (1 - wy) * table[jx, iy]
        + wx * wy * table[jx, jy]
    )
    if rounded and clock.get("rounding") == "float32":
        f = f.astype(np.float32).astype(np.float64)
    return f
