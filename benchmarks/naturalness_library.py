"""Naturalness of a gait library against human walking (issue 16's metrics and targets).

For every valid cell it computes :func:`gaitopt.gaits.naturalness.gait_naturalness` and
prints, per metric, the median and range over all cells and over the forward cells
(vy = 0, |vx| >= 0.3), the values of the 0.5 and 1.0 m/s forward cells, the human
reference, the target, and how many cells meet it. Also written to
benchmarks/results/naturalness_library_<date>.log (--log PATH, --no-log).

    python benchmarks/naturalness_library.py [--library robots/humanoid23/library.h5]
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))

from gaitopt.gaits import naturalness as N  # noqa: E402

import results_log  # noqa: E402  (benchmarks/, the script's own folder)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
#: metric -> (label, unit, format, human reference from robots/human_walking.yaml or text)
ROWS = {
    "pelvis_roll_p2p": ("pelvis roll p2p", "deg", "{:.1f}", "pelvis_obliquity_range"),
    "pelvis_yaw_p2p": ("pelvis yaw p2p", "deg", "{:.1f}", "pelvis_rotation_range"),
    "pelvis_pitch_p2p": ("pelvis pitch p2p", "deg", "{:.1f}", "pelvis_tilt_range"),
    "torso_roll_p2p": ("torso roll joint p2p", "deg", "{:.1f}", None),
    "torso_yaw_p2p": ("torso yaw joint p2p", "deg", "{:.1f}", "thorax_rotation_range"),
    "shoulder_abduction_max": ("max shoulder abduction", "deg", "{:.1f}", "shoulder_abduction_mean"),
    "hip_yaw_max": ("max abs hip yaw", "deg", "{:.1f}", "hip_rotation_range"),
    "swing_knee_peak_flexion": ("swing-knee peak flexion", "deg", "{:.1f}", "swing_knee_peak_flexion"),
    "step_length": ("step length", "m", "{:.3f}", None),
    "cadence": ("cadence", "steps/min", "{:.0f}", None),
    "walk_ratio": ("walk ratio", "m per step/min", "{:.4f}", "walk_ratio"),
    "step_width": ("step width (sole centres)", "m", "{:.3f}", "step_width"),
    "shoulder_hip_correlation": ("corr(shoulder pitch, same-side hip pitch)", "", "{:+.2f}", None),
    "hip_rms": ("hip flexion RMS from the norm", "deg", "{:.1f}", None),
    "knee_rms": ("knee flexion RMS from the norm", "deg", "{:.1f}", None),
    "ankle_rms": ("ankle dorsiflexion RMS from the norm", "deg", "{:.1f}", None),
}
TEXT = {"torso_roll_p2p": "small", "step_length": "0.42 at 0.5, 0.61 at 1.0 m/s",
        "cadence": "72 at 0.5, 98 at 1.0 m/s", "shoulder_hip_correlation": "< 0 (anti-phase)",
        "hip_rms": "0 (mean curve; SD ~6)", "knee_rms": "0 (mean curve; SD ~6)",
        "ankle_rms": "0 (mean curve; SD ~4)"}


def _human(key, metric, data):
    if key is None:
        return TEXT.get(metric, "")
    f = data["figures"][key]
    fmt = ROWS[metric][2]
    return f"{fmt.format(f['mean'])} +- {fmt.format(f['sd'])}" + (" (mean)" if key.endswith("_mean") else "")


def _target(metric):
    tg = next((t for t in N.TARGETS if t.metric == metric), None)
    if tg is None:
        return ""
    star = "*" if tg.forward_only else ""
    if tg.lo is not None and tg.hi is not None:
        return f"{star}{tg.lo:g}-{tg.hi:g}"
    return f"{star}<= {tg.hi:g}" if tg.hi is not None else f"{star}>= {tg.lo:g}"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--library", default=os.path.join(ROOT, "robots", "humanoid23", "library.h5"))
    results_log.add_arguments(p, "naturalness_library")
    args = p.parse_args(argv)
    with results_log.tee(args, "naturalness_library"):
        return run_benchmark(args)


def run_benchmark(args) -> int:
    human = N.load_human_data()
    cells = N.library_naturalness(args.library, human=human)
    fwd = [(vx, vy, m) for vx, vy, m in cells if N.is_forward(vx, vy)]
    pick = {v: next((m for vx, vy, m in cells if abs(vx - v) < 1e-6 and abs(vy) < 1e-6), None)
            for v in (0.5, 1.0)}
    print(f"library {os.path.relpath(args.library, ROOT)}: {len(cells)} valid cells, {len(fwd)} forward "
          f"(vy = 0, |vx| >= {N.FORWARD_MIN_SPEED}); human reference: robots/human_walking.yaml; "
          "* = target judged on forward cells only")
    print()
    print("| metric | unit | median (all) | range (all) | median (forward) | range (forward) | vx 0.5 | vx 1.0 "
          "| human | target | cells meeting it |")
    print("|" + "---|" * 11)
    results = {id(m): {r.metric: r for r in N.check_targets(m, vx, vy)} for vx, vy, m in cells}
    for metric, (label, unit, fmt, key) in ROWS.items():
        def col(group):
            v = np.array([getattr(m, metric) for _, _, m in group], float)
            v = v[np.isfinite(v)]
            if not len(v):
                return "-", "-"
            return fmt.format(np.median(v)), f"{fmt.format(v.min())} .. {fmt.format(v.max())}"
        a_med, a_rng = col(cells)
        f_med, f_rng = col(fwd)
        one = [fmt.format(getattr(pick[v], metric)) if pick[v] is not None else "-" for v in (0.5, 1.0)]
        meet = ""
        if any(t.metric == metric for t in N.TARGETS):
            judged = [results[id(m)][metric] for _, _, m in cells if results[id(m)][metric].applies]
            meet = f"{sum(r.passed for r in judged)}/{len(judged)}"
        print(f"| {label} | {unit} | {a_med} | {a_rng} | {f_med} | {f_rng} | {one[0]} | {one[1]} | "
              f"{_human(key, metric, human)} | {_target(metric)} | {meet} |")
    all_ok = sum(all(r.passed for r in results[id(m)].values()) for _, _, m in cells)
    print()
    print(f"cells meeting every target: {all_ok}/{len(cells)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
