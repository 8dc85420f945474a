"""Assembly of the library file from the cell store (through THE writer, :mod:`gaitopt.gaits.writer`)."""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import h5py
import numpy as np

from gaitopt.atomic import atomic_path
from gaitopt.gaits.content import seal_open_file
from gaitopt.gaits.mirror import mirror_gait
from gaitopt.gaits.reader import read_gait
from gaitopt.gaits.schema import (
    CELL,
    DOMAINS,
    MID_FIELDS,
    NODE_FIELDS,
    REFERENCE_FIELDS,
    SOLVER_POINTS,
    GaitFileError,
    cell_group,
    decode_attr,
    reference_shape,
)
from gaitopt.gaits.writer import copy_cell, libver, write_failed_cell, write_reference, write_root
from gaitopt.libbuild.grid import cell_name

__all__ = ["assemble_library"]


def _same_arrays(a: Mapping, b: Mapping, keys: Iterable[str]) -> bool:
    for k in keys:
        x, y = a.get(k), b.get(k)
        if (x is None) != (y is None):
            return False
        if x is None:
            continue
        x, y = np.asarray(x), np.asarray(y)
        if x.shape != y.shape or not np.allclose(x, y, rtol=1e-12, atol=1e-12):
            return False
    return True


def _is_mirror_of(mirrored: Mapping, source: Mapping, spec) -> bool:
    """True if ``mirrored`` (a stored cell) is :func:`mirror_gait` of ``source`` with ``spec``
    (so that the library may store it by reference; a stale mirror is copied in full)."""
    try:
        expect = mirror_gait(source, spec)
    except Exception:  # not mirrorable: keep the full copy
        return False
    if dict(expect.get("options") or {}) != dict(mirrored.get("options") or {}):
        return False
    for d in DOMAINS:
        e, m = expect[d], mirrored[d]
        if set(k for k in e if k != "impact") != set(k for k in m if k != "impact"):
            return False
        if any(str(e[k]) != str(m[k]) for k in ("stance", "phase_type")):
            return False
        if not _same_arrays(
            e, m, ("t",) + NODE_FIELDS + MID_FIELDS + ("bezier", "output_joints", "phase_min", "phase_max")
        ):
            return False
        if set(e["impact"]) != set(m["impact"]) or not _same_arrays(e["impact"], m["impact"], e["impact"]):
            return False
    return True


def _mirror_source_cell(store: Path, stem: str, cell_of: Mapping[str, str], spec) -> str | None:
    """Library group name of the source of the mirrored store cell ``stem``, if the library can
    store it by reference (source in the grid and stored, trajectories exactly its mirror)."""
    try:
        mirrored = read_gait(store / f"{stem}.h5")
        src_stem = str(mirrored.get("mirror_of", ""))
        if (
            mirrored.get("source") != "mirror"
            or src_stem not in cell_of
            or mirrored["attrs"].get("robot_hash") != spec.model_hash
        ):
            return None
        source = read_gait(store / f"{src_stem}.h5")
    except GaitFileError:
        return None
    if source.get("source") == "mirror" or source["attrs"].get("robot_hash") != spec.model_hash:
        return None
    return cell_of[src_stem] if _is_mirror_of(mirrored, source, spec) else None


def assemble_library(
    output: str | os.PathLike,
    store: str | os.PathLike,
    gx: Sequence[float],
    gy: Sequence[float],
    spec,
    *,
    extra_attrs: Mapping[str, Any] | None = None,
    solver_points: bool = True,
) -> dict:
    """Write the library file from the cell store, atomically (temp + ``os.replace``).

    Per grid cell: an ok cell's whole group (attributes, both domains with impacts, options,
    solver record) from its store file, its dense reference row; a mirrored cell whose
    trajectories are exactly :func:`~gaitopt.gaits.mirror.mirror_gait` of its source cell is
    stored by reference: its attributes plus ``mirror_of_cell = "<ix>_<iy>"`` (the source's
    group), no domain / options / solver groups (:func:`gaitopt.gaits.reader.read_gait`
    rebuilds it); a failed cell: a group with ``status = "failed"``, ``valid = False``, the
    ``reason`` and the solver statistics; a cell absent from the store is recorded as failed
    (``reason = "not solved"``).  ``solver_points=False`` (``--slim``): the ``solver`` groups
    keep their attributes but not the primal-dual point
    (:data:`~gaitopt.gaits.schema.SOLVER_POINTS`; the store keeps it).  Dense references are
    float32, gzip-compressed, chunked per cell; other datasets are compressed only above
    :data:`~gaitopt.gaits.writer.COMPRESS_MIN_BYTES`.  Returns coverage counts.
    """
    store = Path(store)
    gx, gy = np.asarray(gx, float), np.asarray(gy, float)
    nx, ny, n = len(gx), len(gy), spec.nu
    ref: dict[str, np.ndarray] | None = None
    phase = None
    counts = {"ok": 0, "mirror": 0, "failed": 0}
    cell_of = {cell_name(gx[ix], gy[iy]): cell_group(ix, iy) for ix in range(nx) for iy in range(ny)}
    exclude = () if solver_points else tuple(f"solver/{k}" for k in SOLVER_POINTS)
    valid = np.zeros((nx, ny), bool)
    freq = np.full((nx, ny), np.nan)
    with atomic_path(os.fspath(output)) as tmp:
        with h5py.File(tmp, "w", libver=libver()) as f:
            write_root(
                f,
                robot_name=spec.name,
                robot_hash=spec.model_hash,
                created_by="gaitopt library",
                joint_names=spec.joint_names,
                grid_vx=gx,
                grid_vy=gy,
                extra_attrs={"solver_points": bool(solver_points), **(extra_attrs or {})},
            )
            cells_g = f.create_group("cells")
            for ix in range(nx):
                for iy in range(ny):
                    stem = cell_name(gx[ix], gy[iy])
                    cf = store / f"{stem}.h5"
                    gname = cell_group(ix, iy)
                    if not cf.exists():
                        info = {"reason": "not solved", "iterations": 0, "solve_time": 0.0}
                        ff = store / f"{stem}.failed.json"
                        if ff.exists():
                            with contextlib.suppress(OSError, ValueError):
                                info.update(json.loads(ff.read_text()))
                        write_failed_cell(cells_g, gname, gx[ix], gy[iy], info)
                        counts["failed"] += 1
                        continue
                    with h5py.File(cf, "r") as src:
                        cell = src[CELL]
                        source_cell = (
                            _mirror_source_cell(store, stem, cell_of, spec)
                            if decode_attr(cell.attrs.get("source", "")) == "mirror"
                            else None
                        )
                        g = cells_g.create_group(gname)
                        if source_cell is not None:
                            for k, v in cell.attrs.items():
                                g.attrs[k] = v
                            g.attrs["mirror_of_cell"] = source_cell
                        else:
                            copy_cell(cell, g, exclude)
                        r = src["reference"]
                        if ref is None:
                            phase = r["phase"][()]
                            ref = {
                                k: np.full((nx, ny, len(phase)) + r[k].shape[3:], np.nan, np.float32)
                                for k in REFERENCE_FIELDS
                            }
                        if r["phase"].shape != phase.shape:
                            raise ValueError(f"{cf}: {r['phase'].shape[0]} phase samples, expected {phase.shape[0]}")
                        for k in REFERENCE_FIELDS:
                            ref[k][ix, iy] = r[k][0, 0]
                        freq[ix, iy] = float(r["frequency"][0, 0])
                        valid[ix, iy] = bool(r["valid"][0, 0])
                    counts["mirror" if decode_attr(g.attrs.get("source", "")) == "mirror" else "ok"] += 1
            if ref is None:
                phase = np.arange(100) / 100
                ref = {k: np.full(reference_shape(k, nx, ny, 100, n), np.nan, np.float32) for k in REFERENCE_FIELDS}
            write_reference(f, {"phase": phase, "frequency": freq, "valid": valid, **ref}, compress=True)
            f.attrs["coverage"] = f"{int(valid.sum())}/{nx * ny}"
            seal_open_file(f)  # the content hash, last (gaitopt.gaits.content)
    return counts
