"""THE reader of the gait / gait-library HDF5 format: one cell as a gait dict.

:func:`read_gait` reads a gait file (:func:`gaitopt.gaits.writer.write_gait`) or one cell of
a library; the dense ``/reference`` of a whole library is read by
:meth:`gaitopt.gaits.library.GaitLibrary.open`.  The gait dict is described in
:mod:`gaitopt.gaits`.
"""

from __future__ import annotations

import os
from typing import Any

import h5py

from gaitopt.gaits.mirror import mirror_gait
from gaitopt.gaits.schema import (
    DOMAINS,
    FORMAT_NAME,
    NODE_FIELDS,
    REFERENCE_FIELDS,
    GaitFileError,
    decode_attr,
    open_file,
)
from gaitopt.robot.errors import RobotError
from gaitopt.robot.spec import RobotSpec, load_robot

__all__ = ["read_gait"]


def read_gait(path: str | os.PathLike, cell: str = "0_0", spec: RobotSpec | None = None) -> dict:
    """Read a gait written by :func:`write_gait` (or one cell of a library).

    A library cell stored as a mirror by reference (format v2: attribute ``mirror_of_cell``
    = the source cell's group name, no domain groups; written by
    :func:`gaitopt.libbuild.assembly.assemble_library`) is rebuilt as
    :func:`gaitopt.gaits.mirror.mirror_gait` of the source cell, with the mirrored cell's own
    attributes and reference and the source cell's options; that needs ``spec``, the robot
    the library was made for.

    Args:
        path: the .h5 file.
        cell: the cell group name under ``/cells`` ("ix_iy").
        spec: the robot, only used for a mirrored-by-reference cell (default: the bundled
            robot, :func:`gaitopt.robot.load_robot`).
    Returns:
        The gait dict (module docstring) plus ``options`` (dict), ``attrs``
        (root attributes), ``joint_names`` (tuple) and ``reference`` (this
        cell's dense arrays: ``phase (n_s,)``, ``q``, ``dq``, ``feet_rel_com``,
        ``base_height``, ``base_quat``, ``frequency`` (float), ``valid`` (bool)).
    Raises:
        GaitFileError: missing / non-HDF5 file, missing groups or datasets; a
            mirrored-by-reference cell read with a robot of another model hash.
    """
    path = os.fspath(path)
    f = open_file(path, "gait file", GaitFileError)
    try:
        with f:
            if decode_attr(f.attrs.get("format")) != FORMAT_NAME:
                raise GaitFileError(f"{path!r} is not a gait file (format={decode_attr(f.attrs.get('format'))!r})")
            gname = f"cells/{cell}"
            if gname not in f:
                raise GaitFileError(f"{path!r} lacks group /{gname}")
            g = f[gname]
            source_cell = decode_attr(g.attrs.get("mirror_of_cell")) if DOMAINS[0] not in g else None
            if source_cell is None:
                return _read_cell(f, path, cell)
            own = _read_cell(f, path, cell, domains=False)
            if f"cells/{source_cell}" not in f or DOMAINS[0] not in f[f"cells/{source_cell}"]:
                raise GaitFileError(
                    f"{path!r}: cell {cell} is stored as the mirror of cell {source_cell}, which has no trajectories"
                )
            source = _read_cell(f, path, str(source_cell))
    except GaitFileError:
        raise
    except (OSError, KeyError, ValueError, IndexError) as exc:
        raise GaitFileError(f"{path!r} is malformed: {type(exc).__name__}: {exc}") from None
    return _mirrored_cell(path, cell, str(source_cell), own, source, spec)


def _mirrored_cell(path: str, cell: str, source_cell: str, own: dict, source: dict, spec: RobotSpec | None) -> dict:
    """The gait dict of a cell stored as the mirror of ``source_cell`` (see :func:`read_gait`)."""
    file_hash = str(own["attrs"].get("robot_hash") or "")
    if spec is None:
        try:
            spec = load_robot()
        except RobotError as exc:
            raise GaitFileError(
                f"{path!r}: cell {cell} is stored as the mirror of cell {source_cell} and "
                f"reading it needs the robot it was made for: {exc}"
            ) from None
    if file_hash != spec.model_hash:
        raise GaitFileError(
            f"{path!r}: cell {cell} is stored as the mirror of cell {source_cell} and reading it needs the "
            f"robot it was made for (model hash {file_hash[:16] or '<none>'}..., not "
            f"{spec.model_hash[:16]}... of robot {spec.name}); pass spec= / --robot"
        )
    try:
        out = mirror_gait(source, spec)
    except (RobotError, KeyError, ValueError, IndexError) as exc:
        raise GaitFileError(
            f"{path!r}: cannot mirror cell {source_cell} into cell {cell}: {type(exc).__name__}: {exc}"
        ) from None
    out.pop("options", None)
    out.update({k: v for k, v in own.items() if k not in DOMAINS})
    out["options"] = dict(source.get("options") or {})
    return out


def _read_cell(f: h5py.File, path: str, cell: str, domains: bool = True) -> dict:
    """One cell as stored (:func:`read_gait` without following ``mirror_of_cell``)."""
    gname = f"cells/{cell}"
    if gname not in f:
        raise GaitFileError(f"{path!r} lacks group /{gname}")
    g = f[gname]
    out: dict[str, Any] = {k: decode_attr(v) for k, v in g.attrs.items()}
    out["attrs"] = {k: decode_attr(v) for k, v in f.attrs.items()}
    out["joint_names"] = tuple(decode_attr(x) for x in f["joint_names"][()])
    for name in DOMAINS if domains else ():
        if name not in g:
            raise GaitFileError(f"{path!r} lacks group /{gname}/{name}")
        dg = g[name]
        dom: dict[str, Any] = {k: decode_attr(v) for k, v in dg.attrs.items()}
        for k in dg:
            if isinstance(dg[k], h5py.Dataset):
                dom[k] = dg[k][()]
        for k in ("t",) + NODE_FIELDS:
            if k not in dom:
                raise GaitFileError(f"{path!r} lacks dataset /{gname}/{name}/{k}")
        if "impact" not in dg:
            raise GaitFileError(f"{path!r} lacks group /{gname}/{name}/impact")
        dom["impact"] = {k: dg["impact"][k][()] for k in dg["impact"]}
        out[name] = dom
    out["options"] = {k: decode_attr(v) for k, v in g["options"].attrs.items()} if "options" in g else {}
    if "solver" in g:
        sg = g["solver"]
        out["solver"] = {k: decode_attr(v) for k, v in sg.attrs.items()}
        out["solver"].update({k: sg[k][()] for k in sg})
    ref: dict[str, Any] = {}
    if "reference" in f:
        ix, iy = (int(x) for x in cell.split("_"))
        r = f["reference"]
        ref["phase"] = r["phase"][()]
        for name in REFERENCE_FIELDS:
            ref[name] = r[name][ix, iy]
        ref["frequency"] = float(r["frequency"][ix, iy])
        ref["valid"] = bool(r["valid"][ix, iy])
    out["reference"] = ref
    return out
