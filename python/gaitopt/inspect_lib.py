"""``gaitopt inspect LIBRARY.h5``: table, plots, animation and an HTML report of a gait library.

* the table: one row per grid cell: status (solved / mirror / failed), period, step length
  and width, C_et and C_mt (paper Eq. 3-5), peak |torque| / limit, solve time, iterations,
  how the cell was started (cold / warm / guess / mirror), and the failure reason;
* ``--plot DIR``: PNG heatmaps over the grid (C_et, peak torque ratio, period, convergence),
  joint trajectories (paper joint names) and contact forces of the cell nearest
  ``--vx/--vy``;
* ``--video FILE``: kinematic replay of that cell's gait (two cycles by default), rendered
  offscreen by PyBullet's TinyRenderer (``DIRECT`` mode, ``getCameraImage``), as an
  animated GIF (Pillow);
* ``--html DIR``: one self-contained page (images base64-embedded) with all of the above.

Metrics come from the cell attributes written by ``gaitopt library``; for other files
(``gaitopt solve`` output) they are computed with :func:`gaitopt.solve.gait_metrics` when the
cell has the optimiser's full data, else left blank (synthetic libraries).
"""

from __future__ import annotations

import argparse
import base64
import html
import io
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["InspectError", "add_arguments", "run", "read_cells", "table_lines", "plot_all",
           "render_video", "write_html"]


class InspectError(ValueError):
    """Bad input to ``gaitopt inspect`` (one line)."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("library", help="gait library file (.h5)")
    p.add_argument("--robot", default=None, help="robot directory (default: bundled humanoid23)")
    p.add_argument("--plot", default=None, metavar="DIR", help="write PNG plots into DIR")
    p.add_argument("--video", default=None, metavar="FILE", help="write an animated GIF of one gait")
    p.add_argument("--html", default=None, metavar="DIR", help="write DIR/index.html (self-contained)")
    p.add_argument("--vx", type=float, default=None, help="command of the plotted / animated cell "
                   "(nearest valid cell; default: the valid cell nearest (0.5, 0))")
    p.add_argument("--vy", type=float, default=None, help="see --vx")
    p.add_argument("--cycles", type=int, default=2, help="gait cycles in the video")
    p.add_argument("--fps", type=int, default=20, help="video frames per second")
    p.add_argument("--size", default="320x240", help="video frame size WxH")


# ------------------------------------------------------------------- cells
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
    extra: dict = field(default_factory=dict)


def _s(v: Any) -> Any:
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.generic):
        return v.item()
    return v


def read_cells(path: str, spec) -> list[CellRow]:
    """One :class:`CellRow` per ``/cells/<ix>_<iy>`` group of the library."""
    import h5py

    rows = []
    with h5py.File(path, "r") as f:
        gx, gy = f["grid/vx"][()], f["grid/vy"][()]
        valid = f["reference/valid"][()]
        cells = f["cells"] if "cells" in f else {}
        names = sorted(cells, key=lambda k: tuple(int(x) for x in k.split("_")))
        for key in names:
            ix, iy = (int(x) for x in key.split("_"))
            g = cells[key]
            a = {k: _s(v) for k, v in g.attrs.items()}
            ok = bool(valid[ix, iy]) and a.get("status", "ok") == "ok"
            row = CellRow(ix, iy, float(a.get("vx", gx[ix])), float(a.get("vy", gy[iy])),
                          "failed" if not ok else ("mirror" if a.get("source") == "mirror" else "solved"),
                          reason=str(a.get("reason", "")), period=float(a.get("period", math.nan)),
                          solve_time=float(a.get("solve_time", math.nan)),
                          iterations=int(a.get("iterations", 0) or 0), start=str(a.get("start", "")))
            for k in ("step_length", "step_width", "C_et", "C_mt"):
                setattr(row, k, float(a.get(k, math.nan)))
            row.peak_torque = float(a.get("peak_torque_ratio", math.nan))
            if ok and math.isnan(row.C_et) and math.isnan(row.step_length):
                _fill_metrics(row, path, key, spec)
            rows.append(row)
    return rows


def _fill_metrics(row: CellRow, path: str, key: str, spec) -> None:
    """Metrics of a cell without stored ones (e.g. ``gaitopt solve`` output), if it has full data."""
    from gaitopt.gaitfile import read_gait
    from gaitopt.solve import gait_metrics

    try:
        g = read_gait(path, cell=key, spec=spec)
        if np.asarray(g["domain0"]["q"]).shape[1] != 6 + spec.nu:
            return
        m = gait_metrics(g, spec, float(g.get("options", {}).get("mu", spec.friction)))
    except Exception:  # noqa: BLE001 - e.g. synthetic cells without dynamics
        return
    row.step_length, row.step_width, row.C_et, row.C_mt = (m["step_length"], m["step_width"],
                                                           m["C_et"], m["C_mt"])
    row.peak_torque = float(max(m["peak_torque_ratio"].values()))


def _f(v: float, fmt: str) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        width = fmt.split(".")[0]
        return format("-", f">{width}") if width else "-"
    return format(v, fmt)


def table_lines(rows: list[CellRow]) -> list[str]:
    head = (f"{'vx':>6} {'vy':>6}  {'status':<7}{'period':>7}{'step L':>8}{'step W':>8}{'C_et':>7}"
            f"{'C_mt':>7}{'tau/lim':>8}{'solve s':>9}{'iter':>6}  start / reason")
    units = (f"{'m/s':>6} {'m/s':>6}  {'':<7}{'s':>7}{'m':>8}{'m':>8}{'':>7}{'':>7}{'peak':>8}"
             f"{'':>9}{'':>6}")
    out = [head, units, "-" * len(head)]
    for r in rows:
        tail = r.reason if r.status == "failed" else r.start
        out.append(f"{r.vx:>+6.2f} {r.vy:>+6.2f}  {r.status:<7}{_f(r.period, '7.3f')}"
                   f"{_f(r.step_length, '8.3f')}{_f(r.step_width, '8.3f')}{_f(r.C_et, '7.3f')}"
                   f"{_f(r.C_mt, '7.3f')}{_f(r.peak_torque, '8.2f')}{_f(r.solve_time, '9.2f')}"
                   f"{r.iterations:>6}  {tail}")
    n = len(rows)
    counts = {s: sum(r.status == s for r in rows) for s in ("solved", "mirror", "failed")}
    out.append(f"{n} cells: {counts['solved']} solved, {counts['mirror']} mirrored, "
               f"{counts['failed']} failed")
    return out


# ------------------------------------------------------------------- plots
def _pretty(name: str) -> str:
    return name.replace("_", " ")


def _grid(rows: list[CellRow], gx, gy, attr: str) -> np.ndarray:
    z = np.full((len(gy), len(gx)), np.nan)
    for r in rows:
        if r.status != "failed":
            z[r.iy, r.ix] = getattr(r, attr)
    return z


def _heatmap(ax, gx, gy, z, title, fmt, cmap="viridis", cbar_label=""):
    import matplotlib.pyplot as plt

    dx = (gx[1] - gx[0]) if len(gx) > 1 else 0.1
    dy = (gy[1] - gy[0]) if len(gy) > 1 else 0.1
    extent = (gx[0] - dx / 2, gx[-1] + dx / 2, gy[0] - dy / 2, gy[-1] + dy / 2)
    im = ax.imshow(np.ma.masked_invalid(z), origin="lower", extent=extent, aspect="auto", cmap=cmap)
    plt.colorbar(im, ax=ax, label=cbar_label)
    if z.size <= 250:
        for iy in range(len(gy)):
            for ix in range(len(gx)):
                ax.text(gx[ix], gy[iy], "x" if not np.isfinite(z[iy, ix]) else format(z[iy, ix], fmt),
                        ha="center", va="center", fontsize=6 if z.size > 60 else 8, color="w")
    ax.set_xlabel("vx [m/s]")
    ax.set_ylabel("vy [m/s]")
    ax.set_title(title)


def plot_heatmaps(rows, gx, gy, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []
    for attr, title, fmt, label, fname in (
            ("C_et", "energetic cost of transport C_et", ".2f", "C_et", "heatmap_cot.png"),
            ("peak_torque", "peak |torque| / limit", ".2f", "ratio", "heatmap_torque.png"),
            ("period", "gait cycle period", ".2f", "s", "heatmap_period.png")):
        fig, ax = plt.subplots(figsize=(max(5, 0.45 * len(gx) + 2), max(3.5, 0.45 * len(gy) + 1.5)))
        _heatmap(ax, gx, gy, _grid(rows, gx, gy, attr), title, fmt, cbar_label=label)
        fig.tight_layout()
        fig.savefig(out / fname, dpi=110)
        plt.close(fig)
        files.append(out / fname)
    # convergence: category colour, iterations as text
    code = {"solved": 2.0, "mirror": 1.0, "failed": 0.0}
    z = np.full((len(gy), len(gx)), np.nan)
    it = np.zeros((len(gy), len(gx)), int)
    for r in rows:
        z[r.iy, r.ix] = code[r.status]
        it[r.iy, r.ix] = r.iterations
    from matplotlib.colors import ListedColormap

    fig, ax = plt.subplots(figsize=(max(5, 0.45 * len(gx) + 2), max(3.5, 0.45 * len(gy) + 1.5)))
    dx = (gx[1] - gx[0]) if len(gx) > 1 else 0.1
    dy = (gy[1] - gy[0]) if len(gy) > 1 else 0.1
    ax.imshow(np.ma.masked_invalid(z), origin="lower", cmap=ListedColormap(["#d62728", "#9ecae1", "#2ca02c"]),
              vmin=0, vmax=2, extent=(gx[0] - dx / 2, gx[-1] + dx / 2, gy[0] - dy / 2, gy[-1] + dy / 2),
              aspect="auto")
    for r in rows:
        ax.text(r.vx, r.vy, {"solved": str(r.iterations), "mirror": "m", "failed": "x"}[r.status],
                ha="center", va="center", fontsize=6 if z.size > 60 else 8)
    ax.set_xlabel("vx [m/s]")
    ax.set_ylabel("vy [m/s]")
    ax.set_title("convergence (green: solved, Ipopt iterations; blue: mirrored; red: failed)", fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "heatmap_convergence.png", dpi=110)
    plt.close(fig)
    files.append(out / "heatmap_convergence.png")
    return files


def choose_cell(lib, vx: float | None, vy: float | None) -> tuple[int, int]:
    """The valid cell nearest (vx, vy) (default (0.5, 0))."""
    vx = 0.5 if vx is None else vx
    vy = 0.0 if vy is None else vy
    ok = np.argwhere(lib.valid_grid)
    d = (lib.grid_vx[ok[:, 0]] - vx) ** 2 + (lib.grid_vy[ok[:, 1]] - vy) ** 2
    ix, iy = ok[int(np.argmin(d))]
    return int(ix), int(iy)


def _cell_domains(path: str, ix: int, iy: int, spec) -> dict | None:
    """The cell's ``t``, ``q``, ``wrench`` per domain (None: no trajectories, e.g. a failed cell).

    Through :func:`gaitopt.gaitfile.read_gait` with ``spec``, so that a mirrored cell stored by
    reference (format v2) is rebuilt from its source; cells without the full gait data
    (synthetic libraries: no accelerations or impacts) are read as they are.
    """
    import h5py

    from gaitopt.gaitfile import GaitFileError, read_gait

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
            partial = {d: {k: g[d][k][()] for k in g[d] if k in ("t", "q", "wrench")}
                       for d in ("domain0", "domain1") if d in g}
    try:
        gait = read_gait(path, cell=f"{ix}_{iy}", spec=spec)
    except GaitFileError as e:
        if partial is None:  # a mirror by reference that cannot be rebuilt
            raise InspectError(str(e)) from e
        return partial
    return {d: {k: np.asarray(gait[d][k]) for k in ("t", "q", "wrench") if k in gait[d]}
            for d in ("domain0", "domain1")}


def plot_cell(lib, path: str, ix: int, iy: int, spec, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    vx, vy = lib.grid_vx[ix], lib.grid_vy[iy]
    tag = f"vx{vx:+.2f}_vy{vy:+.2f}"
    ref = lib.cell(ix, iy)
    period = 1.0 / float(lib.frequency_grid[ix, iy])
    t = lib.phase * period
    names = list(lib.joint_names)
    groups = [("left leg", [n for n in names if n.startswith("left_") and ("hip" in n or "knee" in n or "ankle" in n)]),
              ("right leg", [n for n in names if n.startswith("right_") and ("hip" in n or "knee" in n or "ankle" in n)]),
              ("torso", [n for n in names if n.startswith("torso")]),
              ("arms", [n for n in names if "shoulder" in n or "elbow" in n])]
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for ax, (title, js) in zip(axes.flat, groups):
        for n in js:
            ax.plot(t, ref["q"][:, names.index(n)], label=_pretty(n))
        ax.axvline(period * 0.5, color="k", lw=0.5, ls=":")
        ax.set_title(title)
        ax.set_ylabel("q [rad]")
        ax.legend(fontsize=6, ncol=2)
    for ax in axes[1]:
        ax.set_xlabel("cycle time [s] (right stance, then left stance)")
    fig.suptitle(f"joint trajectories, vx = {vx:+.2f} m/s, vy = {vy:+.2f} m/s (period {period:.3f} s)")
    fig.tight_layout()
    f1 = out / f"joints_{tag}.png"
    fig.savefig(f1, dpi=100)
    plt.close(fig)
    files = [f1]
    doms = _cell_domains(path, ix, iy, spec)
    if doms and all("wrench" in d for d in doms.values()):
        fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
        t0 = 0.0
        for d, (name, label) in enumerate((("domain0", "right"), ("domain1", "left"))):
            dom = doms[name]
            tt = dom["t"] - dom["t"][0] + t0
            w = dom["wrench"]
            for k, lab in enumerate(("fx", "fy", "fz")):
                axes[0].plot(tt, w[:, k], color=f"C{k}", label=lab if d == 0 else None, marker=".", ms=3)
            for k, lab in enumerate(("mx", "my", "mz")):
                axes[1].plot(tt, w[:, 3 + k], color=f"C{k}", label=lab if d == 0 else None, marker=".", ms=3)
            axes[0].text(tt.mean(), 0.0, f"{label} stance", ha="center", fontsize=8)
            t0 = tt[-1]
        axes[0].set_ylabel("force [N]")
        axes[1].set_ylabel("moment [N m]")
        axes[1].set_xlabel("cycle time [s]")
        for ax in axes:
            ax.legend(fontsize=7)
            ax.axvline(doms["domain0"]["t"][-1] - doms["domain0"]["t"][0], color="k", lw=0.5, ls=":")
        fig.suptitle(f"stance-sole contact wrench (sole frame), vx = {vx:+.2f}, vy = {vy:+.2f}")
        fig.tight_layout()
        f2 = out / f"contact_{tag}.png"
        fig.savefig(f2, dpi=100)
        plt.close(fig)
        files.append(f2)
    return files


def plot_all(lib, rows, path, spec, out: Path, vx, vy) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    files = plot_heatmaps(rows, lib.grid_vx, lib.grid_vy, out)
    ix, iy = choose_cell(lib, vx, vy)
    return files + plot_cell(lib, path, ix, iy, spec, out)


# ------------------------------------------------------------------- video
def _euler_zyx_matrix(yaw, pitch, roll) -> np.ndarray:
    cy, sy, cp, sp, cr, sr = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch), np.cos(roll), np.sin(roll)
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return Rz @ Ry @ Rx


def _quat_xyzw(R: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(R).as_quat()


def _base_pose(qb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(position, rotation matrix) from [x y z yaw pitch roll] or [x y z qw qx qy qz]."""
    if qb.shape[0] == 6:
        return qb[:3], _euler_zyx_matrix(qb[3], qb[4], qb[5])
    from scipy.spatial.transform import Rotation

    w, x, y, z = qb[3:7]
    return qb[:3], Rotation.from_quat([x, y, z, w]).as_matrix()


def render_video(path: str, ix: int, iy: int, spec, out_file: str, *, cycles: int = 2, fps: int = 20,
                 size: tuple[int, int] = (320, 240)) -> int:
    """Kinematic replay of a cell's q trajectory rendered by PyBullet TinyRenderer; GIF. Returns frames."""
    import pybullet as pb
    from PIL import Image

    doms = _cell_domains(path, ix, iy, spec)
    if not doms:
        raise InspectError(f"cell {ix}_{iy} has no trajectories to animate")
    t_all, q_all = [], []
    t0 = 0.0
    for name in ("domain0", "domain1"):
        t = doms[name]["t"] - doms[name]["t"][0]
        t_all.append(t + t0)
        q_all.append(doms[name]["q"])
        t0 += t[-1]
    period = t0
    T = np.concatenate(t_all)
    Q = np.concatenate(q_all)
    nb = Q.shape[1] - spec.nu
    disp = Q[-1, :2] - Q[0, :2]
    cid = pb.connect(pb.DIRECT)
    try:
        pb.setAdditionalSearchPath(str(Path(spec.urdf_path).parent))
        body = pb.loadURDF(str(spec.urdf_path), useFixedBase=False, physicsClientId=cid,
                           flags=pb.URDF_USE_INERTIA_FROM_FILE)
        plane = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=[20, 20, 0.001], rgbaColor=[0.85, 0.85, 0.8, 1],
                                   physicsClientId=cid)
        pb.createMultiBody(0, plane, vis, [0, 0, -0.001], physicsClientId=cid)
        jidx = {pb.getJointInfo(body, j, physicsClientId=cid)[1].decode(): j
                for j in range(pb.getNumJoints(body, physicsClientId=cid))}
        try:
            joints = [jidx[n] for n in spec.joint_names]
        except KeyError as exc:
            raise InspectError(f"URDF lacks joint {exc}") from None
        dyn = pb.getDynamicsInfo(body, -1, physicsClientId=cid)
        loc_p, loc_o = np.asarray(dyn[3]), dyn[4]
        R_loc = np.asarray(pb.getMatrixFromQuaternion(loc_o)).reshape(3, 3)
        w, h = size
        frames = []
        n_frames = max(2, int(round(cycles * period * fps)))
        for k in range(n_frames):
            tc = k / fps
            c, tt = divmod(tc, period)
            q = np.array([np.interp(tt, T, Q[:, i]) for i in range(Q.shape[1])])
            q[:2] += c * disp
            p, R = _base_pose(q[:nb])
            # PyBullet places the base by its inertial frame
            pb.resetBasePositionAndOrientation(body, (p + R @ loc_p).tolist(), _quat_xyzw(R @ R_loc).tolist(),
                                               physicsClientId=cid)
            for j, v in zip(joints, q[nb:]):
                pb.resetJointState(body, j, float(v), physicsClientId=cid)
            target = [float(p[0]), float(p[1]), 0.8]
            view = pb.computeViewMatrixFromYawPitchRoll(target, 3.0, 60.0, -15.0, 0.0, 2, physicsClientId=cid)
            proj = pb.computeProjectionMatrixFOV(45.0, w / h, 0.1, 20.0, physicsClientId=cid)
            img = pb.getCameraImage(w, h, view, proj, renderer=pb.ER_TINY_RENDERER, physicsClientId=cid)
            rgb = np.reshape(np.asarray(img[2], dtype=np.uint8), (h, w, 4))[:, :, :3]
            frames.append(Image.fromarray(rgb))
    finally:
        pb.disconnect(cid)
    out = Path(out_file)
    frames[0].save(out, save_all=True, append_images=frames[1:], duration=int(1000 / fps), loop=0,
                   optimize=False)
    return len(frames)


# -------------------------------------------------------------------- html
def _img_tag(p: Path, alt: str) -> str:
    mime = "image/gif" if p.suffix.lower() == ".gif" else "image/png"
    data = base64.b64encode(p.read_bytes()).decode()
    return f'<figure><img alt="{html.escape(alt)}" src="data:{mime};base64,{data}"><figcaption>{html.escape(alt)}</figcaption></figure>'


def write_html(out_dir: Path, lib_path: str, lib, rows, images: list[Path], video: Path | None) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    head = ["vx", "vy", "status", "period s", "step L m", "step W m", "C_et", "C_mt", "peak tau/lim",
            "solve s", "iter", "start / reason"]
    trs = []
    for r in rows:
        cls = {"failed": "f", "mirror": "m"}.get(r.status, "")
        cells = [f"{r.vx:+.2f}", f"{r.vy:+.2f}", r.status, _f(r.period, ".3f"), _f(r.step_length, ".3f"),
                 _f(r.step_width, ".3f"), _f(r.C_et, ".3f"), _f(r.C_mt, ".3f"), _f(r.peak_torque, ".2f"),
                 _f(r.solve_time, ".2f"), str(r.iterations), r.reason if r.status == "failed" else r.start]
        trs.append(f'<tr class="{cls}">' + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
    counts = {s: sum(r.status == s for r in rows) for s in ("solved", "mirror", "failed")}
    figs = "\n".join(_img_tag(p, p.stem.replace("_", " ")) for p in images)
    vid = _img_tag(video, "gait animation " + video.stem) if video else ""
    page = f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>gait library {html.escape(os.path.basename(lib_path))}</title>
<style>body{{font-family:sans-serif;margin:1em}} table{{border-collapse:collapse;font-size:12px}}
td,th{{border:1px solid #ccc;padding:2px 6px;text-align:right}} tr.f{{background:#fdd}} tr.m{{background:#eef}}
figure{{display:inline-block;margin:0.5em}} img{{max-width:100%}}</style></head><body>
<h1>Gait library <code>{html.escape(os.path.basename(lib_path))}</code></h1>
<p>robot {html.escape(lib.attrs.get('robot_name', '?'))} (hash {html.escape(lib.robot_hash[:16])}...),
created by {html.escape(lib.attrs.get('created_by', '?'))}{' (SYNTHETIC)' if lib.synthetic else ''};
grid {len(lib.grid_vx)} x {len(lib.grid_vy)}; {counts['solved']} solved, {counts['mirror']} mirrored,
{counts['failed']} failed; sha256 {lib.sha256[:16]}...</p>
<h2>Plots</h2>
{figs}
{'<h2>Animation</h2>' + vid if vid else ''}
<h2>Cells</h2>
<table><tr>{''.join(f'<th>{html.escape(h)}</th>' for h in head)}</tr>
{chr(10).join(trs)}
</table></body></html>
"""
    p = out_dir / "index.html"
    p.write_text(page, encoding="utf-8")
    return p


# --------------------------------------------------------------------- run
def run(args: argparse.Namespace) -> int:
    from gaitopt.library import GaitLibrary, LibraryError
    from gaitopt.robot import RobotError, load_robot

    try:
        spec = load_robot(args.robot)
    except RobotError as e:
        raise InspectError(str(e)) from e
    try:
        lib = GaitLibrary.open(args.library, robot_hash=spec.model_hash)
    except LibraryError as e:
        raise InspectError(str(e)) from e
    try:
        w, h = (int(x) for x in str(args.size).lower().split("x"))
        if not (16 <= w <= 4096 and 16 <= h <= 4096):
            raise ValueError
    except ValueError:
        raise InspectError(f"--size {args.size!r}: expected WxH, e.g. 320x240") from None
    if args.cycles < 1 or args.fps < 1:
        raise InspectError("--cycles and --fps must be >= 1")
    for d in (args.plot, args.html):
        if d is not None and Path(d).exists() and not Path(d).is_dir():
            raise InspectError(f"{d} exists and is not a directory")
    if args.video is not None:
        if Path(args.video).suffix.lower() != ".gif":
            raise InspectError(f"--video {args.video}: only animated GIF (.gif) is supported "
                               "(no ffmpeg / imageio here for MP4)")
        if not Path(args.video).resolve().parent.is_dir():
            raise InspectError(f"--video {args.video}: directory does not exist")
    rows = read_cells(args.library, spec)
    print(f"library    {args.library}: robot {lib.attrs.get('robot_name', '?')}, grid "
          f"{len(lib.grid_vx)} x {len(lib.grid_vy)}, created by {lib.attrs.get('created_by', '?')}"
          f"{' (SYNTHETIC)' if lib.synthetic else ''}")
    print("\n".join(table_lines(rows)))
    images: list[Path] = []
    if args.plot is not None:
        images = plot_all(lib, rows, args.library, spec, Path(args.plot), args.vx, args.vy)
        print(f"plots      {len(images)} PNG files in {args.plot}")
    ix, iy = choose_cell(lib, args.vx, args.vy)
    video = None
    if args.video is not None:
        n = render_video(args.library, ix, iy, spec, args.video, cycles=args.cycles, fps=args.fps, size=(w, h))
        video = Path(args.video)
        print(f"video      {args.video}: {n} frames of cell vx = {lib.grid_vx[ix]:+.2f}, vy = {lib.grid_vy[iy]:+.2f}")
    if args.html is not None:
        out = Path(args.html)
        out.mkdir(parents=True, exist_ok=True)
        if not images:
            images = plot_all(lib, rows, args.library, spec, out, args.vx, args.vy)
        if video is None:
            video = out / "gait.gif"
            try:
                render_video(args.library, ix, iy, spec, str(video), cycles=args.cycles, fps=args.fps, size=(w, h))
            except InspectError:
                video = None
        p = write_html(out, args.library, lib, rows, images, video)
        print(f"html       {p}")
    return 0
