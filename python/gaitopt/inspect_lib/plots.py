"""PNG plots of a library: heatmaps over the grid, joint trajectories and contact wrenches of a cell.

matplotlib is imported when a plot is drawn (``--plot`` / ``--html`` only).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitopt.gaits.naturalness import SAGITTAL, gait_naturalness, load_human_data, normative_curve
from gaitopt.gaits.reader import read_gait
from gaitopt.inspect_lib.table import CellRow, cell_domains, choose_cell

__all__ = ["plot_heatmaps", "plot_cell", "plot_all"]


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
                ax.text(
                    gx[ix],
                    gy[iy],
                    "x" if not np.isfinite(z[iy, ix]) else format(z[iy, ix], fmt),
                    ha="center",
                    va="center",
                    fontsize=6 if z.size > 60 else 8,
                    color="w",
                )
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
        ("period", "gait cycle period", ".2f", "s", "heatmap_period.png"),
    ):
        fig, ax = plt.subplots(figsize=(max(5, 0.45 * len(gx) + 2), max(3.5, 0.45 * len(gy) + 1.5)))
        _heatmap(ax, gx, gy, _grid(rows, gx, gy, attr), title, fmt, cbar_label=label)
        fig.tight_layout()
        fig.savefig(out / fname, dpi=110)
        plt.close(fig)
        files.append(out / fname)
    # naturalness: the fraction of the targets that apply to a cell which it meets
    z = np.full((len(gy), len(gx)), np.nan)
    for r in rows:
        if r.nat_judged > 0:
            z[r.iy, r.ix] = r.nat_met / r.nat_judged
    if np.isfinite(z).any():
        fig, ax = plt.subplots(figsize=(max(5, 0.45 * len(gx) + 2), max(3.5, 0.45 * len(gy) + 1.5)))
        _heatmap(
            ax,
            gx,
            gy,
            z,
            "naturalness targets met (fraction of those that apply)",
            ".2f",
            cmap="RdYlGn",
            cbar_label="fraction",
        )
        fig.tight_layout()
        fig.savefig(out / "heatmap_naturalness.png", dpi=110)
        plt.close(fig)
        files.append(out / "heatmap_naturalness.png")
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
    ax.imshow(
        np.ma.masked_invalid(z),
        origin="lower",
        cmap=ListedColormap(["#d62728", "#9ecae1", "#2ca02c"]),
        vmin=0,
        vmax=2,
        extent=(gx[0] - dx / 2, gx[-1] + dx / 2, gy[0] - dy / 2, gy[-1] + dy / 2),
        aspect="auto",
    )
    for r in rows:
        ax.text(
            r.vx,
            r.vy,
            {"solved": str(r.iterations), "mirror": "m", "failed": "x"}[r.status],
            ha="center",
            va="center",
            fontsize=6 if z.size > 60 else 8,
        )
    ax.set_xlabel("vx [m/s]")
    ax.set_ylabel("vy [m/s]")
    ax.set_title("convergence (green: solved, Ipopt iterations; blue: mirrored; red: failed)", fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "heatmap_convergence.png", dpi=110)
    plt.close(fig)
    files.append(out / "heatmap_convergence.png")
    return files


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
    groups = [
        ("left leg", [n for n in names if n.startswith("left_") and ("hip" in n or "knee" in n or "ankle" in n)]),
        ("right leg", [n for n in names if n.startswith("right_") and ("hip" in n or "knee" in n or "ankle" in n)]),
        ("torso", [n for n in names if n.startswith("torso")]),
        ("arms", [n for n in names if "shoulder" in n or "elbow" in n]),
    ]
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
    f_h = _plot_human_band(path, ix, iy, spec, vx, vy, tag, out)
    if f_h is not None:
        files.append(f_h)
    doms = cell_domains(path, ix, iy, spec)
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


def _plot_human_band(path: str, ix: int, iy: int, spec, vx: float, vy: float, tag: str, out: Path):
    """Sagittal hip, knee and ankle angles of a cell over its cycle (from touchdown, human sign
    conventions) in front of the normative human mean +- 1 SD band; None if not measurable."""
    import matplotlib.pyplot as plt

    try:
        m = gait_naturalness(read_gait(path, cell=f"{ix}_{iy}", spec=spec), spec=spec)
    except Exception:  # a cell without full data, a robot without the joints
        return None
    if not m.curves:
        return None
    human = load_human_data()
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    for ax, key in zip(axes, SAGITTAL):
        pct, mean, sd = normative_curve(key, human)
        ax.fill_between(pct, mean - sd, mean + sd, color="0.8", label="human mean +- 1 SD")
        ax.plot(pct, mean, color="0.5", lw=1)
        if key in m.curves:
            ax.plot(m.curves["percent"], m.curves[key], color="C0", lw=2, label="this gait")
        rms = {"hip_flexion": m.hip_rms, "knee_flexion": m.knee_rms, "ankle_dorsiflexion": m.ankle_rms}[key]
        ax.set_title(f"{_pretty(key)} (RMS from the norm {rms:.1f} deg)", fontsize=9)
        ax.set_xlabel("gait cycle [%] from touchdown")
        ax.set_ylabel("deg")
    axes[0].legend(fontsize=7)
    fig.suptitle(
        f"sagittal joint angles against human walking, vx = {vx:+.2f}, vy = {vy:+.2f} (robots/human_walking.yaml)",
        fontsize=10,
    )
    fig.tight_layout()
    f = out / f"human_{tag}.png"
    fig.savefig(f, dpi=100)
    plt.close(fig)
    return f


def plot_all(lib, rows, path, spec, out: Path, vx, vy) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    files = plot_heatmaps(rows, lib.grid_vx, lib.grid_vy, out)
    ix, iy = choose_cell(lib, vx, vy)
    return files + plot_cell(lib, path, ix, iy, spec, out)
