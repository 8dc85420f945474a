"""``gaitopt inspect LIBRARY.h5``: table, plots, animation and an HTML report of a gait library.

Modules: :mod:`~gaitopt.inspect_lib.table` (cells, the table), :mod:`~gaitopt.inspect_lib.plots`,
:mod:`~gaitopt.inspect_lib.video`, :mod:`~gaitopt.inspect_lib.html`; this module: the arguments and
:func:`run`.

* the table: one row per grid cell: status (solved / mirror / failed), period, step length
  and width, C_et and C_mt (paper Eq. 3-5), peak |torque| / limit, naturalness targets met
  (:mod:`gaitopt.gaits.naturalness`), solve time, iterations,
  how the cell was started (cold / warm / guess / mirror), and the failure reason;
* ``--plot DIR``: PNG heatmaps over the grid (C_et, peak torque ratio, period, naturalness,
  convergence), joint trajectories (paper joint names), the sagittal angles against the human
  band, and contact forces of the cell nearest
  ``--vx/--vy``;
* ``--video FILE``: kinematic replay of that cell's gait (two cycles by default), rendered
  offscreen by PyBullet's TinyRenderer (``DIRECT`` mode, ``getCameraImage``), as an
  animated GIF (Pillow);
* ``--strip FILE``: a PNG frame strip of that cell's cycle, side and front views;
* ``--html DIR``: one self-contained page (images base64-embedded) with all of the above.

Metrics come from the cell attributes written by ``gaitopt library``; for other files
(``gaitopt solve`` output) they are computed with :func:`gaitopt.gaits.metrics.gait_metrics` when the
cell has the optimiser's full data, else left blank (synthetic libraries).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from gaitopt.gaits.library import GaitLibrary, LibraryError
from gaitopt.inspect_lib.html import write_html
from gaitopt.inspect_lib.plots import plot_all
from gaitopt.inspect_lib.table import InspectError, choose_cell, read_cells, table_lines
from gaitopt.inspect_lib.video import render_strip, render_video
from gaitopt.robot.errors import RobotError
from gaitopt.robot.spec import load_robot

__all__ = [
    "InspectError",
    "add_arguments",
    "run",
    "read_cells",
    "table_lines",
    "plot_all",
    "render_video",
    "write_html",
]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("library", help="gait library file (.h5)")
    p.add_argument("--robot", default=None, help="robot directory (default: bundled humanoid23)")
    p.add_argument("--plot", default=None, metavar="DIR", help="write PNG plots into DIR")
    p.add_argument("--video", default=None, metavar="FILE", help="write an animated GIF of one gait")
    p.add_argument(
        "--strip",
        default=None,
        metavar="FILE",
        help="write a PNG frame strip (side and front views over one cycle) of one gait",
    )
    p.add_argument("--frames", type=int, default=8, help="frames per row of --strip")
    p.add_argument("--html", default=None, metavar="DIR", help="write DIR/index.html (self-contained)")
    p.add_argument(
        "--vx",
        type=float,
        default=None,
        help="command of the plotted / animated cell (nearest valid cell; default: the valid cell nearest (0.5, 0))",
    )
    p.add_argument("--vy", type=float, default=None, help="see --vx")
    p.add_argument("--cycles", type=int, default=2, help="gait cycles in the video")
    p.add_argument("--fps", type=int, default=20, help="video frames per second")
    p.add_argument("--size", default="320x240", help="video frame size WxH")


def run(args: argparse.Namespace) -> int:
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
            raise InspectError(
                f"--video {args.video}: only animated GIF (.gif) is supported (no ffmpeg / imageio here for MP4)"
            )
        if not Path(args.video).resolve().parent.is_dir():
            raise InspectError(f"--video {args.video}: directory does not exist")
    if args.strip is not None:
        if Path(args.strip).suffix.lower() != ".png":
            raise InspectError(f"--strip {args.strip}: expected a .png file name")
        if not Path(args.strip).resolve().parent.is_dir():
            raise InspectError(f"--strip {args.strip}: directory does not exist")
        if not 1 <= args.frames <= 40:
            raise InspectError("--frames must be in [1, 40]")
    rows = read_cells(args.library, spec)
    print(
        f"library    {args.library}: robot {lib.attrs.get('robot_name', '?')}, grid "
        f"{len(lib.grid_vx)} x {len(lib.grid_vy)}, created by {lib.attrs.get('created_by', '?')}"
        f"{' (SYNTHETIC)' if lib.synthetic else ''}"
    )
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
    if args.strip is not None:
        row = next((r for r in rows if (r.ix, r.iy) == (ix, iy)), None)
        label = f"vx = {lib.grid_vx[ix]:+.2f} m/s, vy = {lib.grid_vy[iy]:+.2f} m/s: one cycle, side and front" + (
            f"; naturalness targets met {row.nat_met}/{row.nat_judged}" if row and row.nat_judged > 0 else ""
        )
        n = render_strip(args.library, ix, iy, spec, args.strip, frames=args.frames, label=label)
        print(
            f"strip      {args.strip}: {n} frames x 2 views of cell "
            f"vx = {lib.grid_vx[ix]:+.2f}, vy = {lib.grid_vy[iy]:+.2f}"
        )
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
