"""A frame strip (PNG) and GIF of an exported policy walking in PyBullet (side 3/4 view).

    python benchmarks/policy_strip.py --policy DIR --vx 0.5 --out docs/img/gait3_walk [--seconds 6] [--frames 8]

Uses eval.video.render_walk (TinyRenderer, no display) and picks evenly spaced frames of the
last half of the run for the strip.
"""

from __future__ import annotations

import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "python"))

from gaitopt.cliargs import Parser  # after the path


def main(argv=None) -> int:
    p = Parser(prog="python benchmarks/policy_strip.py", description=__doc__.splitlines()[0])
    p.add_argument("--policy", required=True, help="exported policy folder")
    p.add_argument("--vx", type=float, default=0.5, help="forward command, m/s")
    p.add_argument("--seconds", type=float, default=6.0, help="simulated time, s")
    p.add_argument("--frames", type=int, default=8, help="frames of the strip")
    p.add_argument("-o", "--out", required=True, help="path stem: writes STEM.gif and STEM.png")
    p.add_argument("--library", default=None, help="gait library (default: the policy's)")
    a = p.parse_args(argv)
    from PIL import Image

    from eval.video import render_walk

    trial = {
        "controller": f"policy:{a.policy}",
        "robot_dir": None,
        "library": a.library,
        "backend": "weights",
        "seed": 0,
        "params": {"vx": a.vx, "duration": a.seconds, "fps": 10, "width": 480, "height": 360, "path": a.out + ".gif"},
    }
    res = render_walk(trial)
    gif = Image.open(res["path"])
    frames = []
    try:
        while True:
            frames.append(gif.convert("RGB").copy())
            gif.seek(gif.tell() + 1)
    except EOFError:
        pass
    half = frames[len(frames) // 2 :]
    pick = [half[round(i * (len(half) - 1) / max(a.frames - 1, 1))] for i in range(a.frames)] if half else []
    if pick:
        W, H = pick[0].size  # the camera follows the pelvis: the robot is in the middle
        box = (int(W * 0.3), int(H * 0.05), int(W * 0.7), int(H * 0.95))
        pick = [f.crop(box) for f in pick]
        w, h = pick[0].size
        strip = Image.new("RGB", (w * len(pick), h), "white")
        for i, f in enumerate(pick):
            strip.paste(f, (i * w, 0))
        strip.save(a.out + ".png")
    print(f"{res['path']}: {res['frames']} frames, fell={res['fell']}; strip {a.out}.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
