"""The cells of a library as rows, and the printed table."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import h5py
import numpy as np

from gaitopt.gaits.metrics import gait_metrics
from gaitopt.gaits.naturalness import ATTR_PREFIX, gait_naturalness, naturalness_attrs, robot_targets
from gaitopt.gaits.reader import read_gait
from gaitopt.gaits.schema import GaitFileError, cell_is_valid, decode_attr

__all__ = ["InspectError", "CellRow", "read_cells", "table_lines", "choose_cell", "cell_domains", "format_value"]


class InspectError(ValueError):
    """Bad input to ``gaitopt inspect`` (one line)."""


@dataclass
class CellRow:
    ix: int
    iy: int
    vx: float
    vy: float
    status: str  # "solved" / "mirror" / "failed"
    reason: str = ""
    period: float = math.nan
    step_length: float = math.nan
    step_width: float = math.nan
    C_et: float = math.nan
    C_mt: float = math.nan
    peak_torque: float = math.nan
    solve_time: float = math.nan
    iterations: int = 0
    start: str = ""
    #: naturalness targets met / judged (gaitopt.gaits.naturalness; -1: not measured)
    nat_met: int = -1
    nat_judged: int = -1
    extra: dict = field(default_factory=dict)


def read_cells(path: str, spec) -> list[CellRow]:
    """One :class:`CellRow` per ``/cells/<ix>_<iy>`` group of the library."""
    rows = []
    with h5py.File(path, "r") as f:
        gx, gy = f["grid/vx"][()], f["grid/vy"][()]
        valid = f["reference/valid"][()]
        cells = f["cells"] if "cells" in f else {}
        names = sorted(cells, key=lambda k: tuple(int(x) for x in k.split("_")))
        for key in names:
            ix, iy = (int(x) for x in key.split("_"))
            g = cells[key]
            a = {k: decode_attr(v) for k, v in g.attrs.items()}
            ok = bool(valid[ix, iy]) and cell_is_valid(a)
            row = CellRow(
                ix,
                iy,
                float(a.get("vx", gx[ix])),
                float(a.get("vy", gy[iy])),
                "failed" if not ok else ("mirror" if a.get("source") == "mirror" else "solved"),
                reason=str(a.get("reason", "")),
                period=float(a.get("period", math.nan)),
                solve_time=float(a.get("solve_time", math.nan)),
                iterations=int(a.get("iterations", 0) or 0),
                start=str(a.get("start", "")),
            )
            for k in ("step_length", "step_width", "C_et", "C_mt"):
                setattr(row, k, float(a.get(k, math.nan)))
            row.peak_torque = float(a.get("peak_torque_ratio", math.nan))
            if ok and math.isnan(row.C_et) and math.isnan(row.step_length):
                _fill_metrics(row, path, key, spec)
            if f"{ATTR_PREFIX}targets_met" in a:
                row.nat_met, row.nat_judged = (
                    int(a[f"{ATTR_PREFIX}targets_met"]),
                    int(a[f"{ATTR_PREFIX}targets_judged"]),
                )
            rows.append(row)
    for row in rows:  # cells stored without the naturalness attributes (older files)
        if row.status != "failed" and row.nat_judged < 0:
            _fill_naturalness(row, path, spec)
    return rows


def _fill_naturalness(row: CellRow, path: str, spec) -> None:
    try:
        g = read_gait(path, cell=f"{row.ix}_{row.iy}", spec=spec)
        a = naturalness_attrs(gait_naturalness(g, spec=spec), row.vx, row.vy, robot_targets(spec))
    except Exception:  # e.g. synthetic cells without dynamics
        return
    row.nat_met, row.nat_judged = a[f"{ATTR_PREFIX}targets_met"], a[f"{ATTR_PREFIX}targets_judged"]


def _fill_metrics(row: CellRow, path: str, key: str, spec) -> None:
    """Metrics of a cell without stored ones (e.g. ``gaitopt solve`` output), if it has full data."""
    try:
        g = read_gait(path, cell=key, spec=spec)
        if np.asarray(g["domain0"]["q"]).shape[1] != 6 + spec.nu:
            return
        m = gait_metrics(g, spec, float(g.get("options", {}).get("mu", spec.friction)))
    except Exception:  # e.g. synthetic cells without dynamics
        return
    row.step_length, row.step_width, row.C_et, row.C_mt = (m["step_length"], m["step_width"], m["C_et"], m["C_mt"])
    row.peak_torque = float(max(m["peak_torque_ratio"].values()))


def format_value(v: float, fmt: str) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        width = fmt.split(".")[0]
        return format("-", f">{width}") if width else "-"
    return format(v, fmt)


def table_lines(rows: list[CellRow]) -> list[str]:
    head = (
        f"{'vx':>6} {'vy':>6}  {'status':<7}{'period':>7}{'step L':>8}{'step W':>8}{'C_et':>7}"
        f"{'C_mt':>7}{'tau/lim':>8}{'human':>7}{'solve s':>9}{'iter':>6}  start / reason"
    )
    units = (
        f"{'m/s':>6} {'m/s':>6}  {'':<7}{'s':>7}{'m':>8}{'m':>8}{'':>7}{'':>7}{'peak':>8}{'targets':>7}{'':>9}{'':>6}"
    )
    out = [head, units, "-" * len(head)]
    for r in rows:
        tail = r.reason if r.status == "failed" else r.start
        out.append(
            f"{r.vx:>+6.2f} {r.vy:>+6.2f}  {r.status:<7}{format_value(r.period, '7.3f')}"
            f"{format_value(r.step_length, '8.3f')}{format_value(r.step_width, '8.3f')}{format_value(r.C_et, '7.3f')}"
            f"{format_value(r.C_mt, '7.3f')}{format_value(r.peak_torque, '8.2f')}"
            f"{(f'{r.nat_met}/{r.nat_judged}' if r.nat_judged >= 0 else '-'):>7}{format_value(r.solve_time, '9.2f')}"
            f"{r.iterations:>6}  {tail}"
        )
    n = len(rows)
    counts = {s: sum(r.status == s for r in rows) for s in ("solved", "mirror", "failed")}
    out.append(f"{n} cells: {counts['solved']} solved, {counts['mirror']} mirrored, {counts['failed']} failed")
    judged = [r for r in rows if r.nat_judged > 0]
    if judged:
        out.append(
            f"human-likeness: {sum(r.nat_met == r.nat_judged for r in judged)}/{len(judged)} valid cells "
            "meet every naturalness target that applies to them (column human: targets met / judged; "
            "docs/naturalness.md)"
        )
    return out


def choose_cell(lib, vx: float | None, vy: float | None) -> tuple[int, int]:
    """The valid cell nearest (vx, vy) (default (0.5, 0))."""
    vx = 0.5 if vx is None else vx
    vy = 0.0 if vy is None else vy
    ok = np.argwhere(lib.valid_grid)
    d = (lib.grid_vx[ok[:, 0]] - vx) ** 2 + (lib.grid_vy[ok[:, 1]] - vy) ** 2
    ix, iy = ok[int(np.argmin(d))]
    return int(ix), int(iy)


def cell_domains(path: str, ix: int, iy: int, spec) -> dict | None:
    """The cell's ``t``, ``q``, ``wrench`` per domain (None: no trajectories, e.g. a failed cell).

    Through :func:`gaitopt.gaits.reader.read_gait` with ``spec``, so that a mirrored cell stored by
    reference (format v2) is rebuilt from its source; cells without the full gait data
    (synthetic libraries: no accelerations or impacts) are read as they are.
    """
    key = f"cells/{ix}_{iy}"
    with h5py.File(path, "r") as f:
        if key not in f:
            return None
        g = f[key]
        if "domain0" not in g:
            if "mirror_of_cell" not in g.attrs:
                return None
            partial = None
        else:
            partial = {
                d: {k: g[d][k][()] for k in g[d] if k in ("t", "q", "wrench")} for d in ("domain0", "domain1") if d in g
            }
    try:
        gait = read_gait(path, cell=f"{ix}_{iy}", spec=spec)
    except GaitFileError as e:
        if partial is None:  # a mirror by reference that cannot be rebuilt
            raise InspectError(str(e)) from e
        return partial
    return {
        d: {k: np.asarray(gait[d][k]) for k in ("t", "q", "wrench") if k in gait[d]} for d in ("domain0", "domain1")
    }
