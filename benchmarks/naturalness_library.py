"""Naturalness of a gait library against human walking (gaitopt.gaits.naturalness metrics and targets).

For every valid cell it computes :func:`gaitopt.gaits.naturalness.gait_naturalness` and
prints, per metric, the median and range over all cells and over the forward cells
(vy = 0, |vx| >= 0.3), the values of the 0.5 and 1.0 m/s forward cells, the human
reference, the target, and how many cells meet it. Also written to
benchmarks/results/naturalness_library_<date>.log (--log PATH, --no-log).

    python benchmarks/naturalness_library.py [--library robots/humanoid23/library.h5] [--baseline OLD.h5]
"""

from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))

import results_log  # benchmarks/, the script's own folder
from gaitopt.cliargs import Parser
from gaitopt.gaits import naturalness as N
from gaitopt.gaits.schema import cell_is_valid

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
TEXT = {
    "torso_roll_p2p": "small",
    "step_length": "0.42 at 0.5, 0.61 at 1.0 m/s",
    "cadence": "72 at 0.5, 98 at 1.0 m/s",
    "shoulder_hip_correlation": "< 0 (anti-phase)",
    "hip_rms": "0 (mean curve; SD ~6)",
    "knee_rms": "0 (mean curve; SD ~6)",
    "ankle_rms": "0 (mean curve; SD ~4)",
}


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
    p = Parser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--library", default=os.path.join(ROOT, "robots", "humanoid23", "library.h5"), help="gait library to score"
    )
    p.add_argument(
        "--baseline",
        default=None,
        metavar="OLD.h5",
        help="another library of the same grid (e.g. the style-torque one): per-cell C_et / C_mt "
        "and targets met, old next to new",
    )
    results_log.add_arguments(p, "naturalness_library")
    args = p.parse_args(argv)
    with results_log.tee(args, "naturalness_library"):
        return run_benchmark(args)


def run_benchmark(args) -> int:
    human = N.load_human_data()
    cells = N.library_naturalness(args.library, human=human)
    fwd = [(vx, vy, m) for vx, vy, m in cells if N.is_forward(vx, vy)]
    pick = {v: next((m for vx, vy, m in cells if abs(vx - v) < 1e-6 and abs(vy) < 1e-6), None) for v in (0.5, 1.0)}
    print(
        f"library {os.path.relpath(args.library, ROOT)}: {len(cells)} valid cells, {len(fwd)} forward "
        f"(vy = 0, |vx| >= {N.FORWARD_MIN_SPEED}); human reference: robots/human_walking.yaml; "
        "* = target judged on forward cells only"
    )
    print()
    print(
        "| metric | unit | median (all) | range (all) | median (forward) | range (forward) | vx 0.5 | vx 1.0 "
        "| human | target | cells meeting it |"
    )
    print("|" + "---|" * 11)
    results = {id(m): {r.metric: r for r in N.check_targets(m, vx, vy)} for vx, vy, m in cells}
    for metric, (label, unit, fmt, key) in ROWS.items():

        def col(group, metric=metric, fmt=fmt):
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
        print(
            f"| {label} | {unit} | {a_med} | {a_rng} | {f_med} | {f_rng} | {one[0]} | {one[1]} | "
            f"{_human(key, metric, human)} | {_target(metric)} | {meet} |"
        )
    all_ok = sum(all(r.passed for r in results[id(m)].values()) for _, _, m in cells)
    print()
    print(f"cells meeting every target: {all_ok}/{len(cells)}")
    if args.baseline:
        compare(args.baseline, args.library, cells, human)
    return 0


def _cell_attrs(path) -> dict:
    """(vx, vy) -> attrs of the valid cells (C_et, C_mt from the library build)."""
    import h5py

    out = {}
    with h5py.File(path, "r") as f:
        for c in f["cells"].values():
            a = dict(c.attrs)
            if cell_is_valid(a):
                out[(round(float(a["vx"]), 6), round(float(a["vy"]), 6))] = a
    return out


def compare(baseline, library, cells, human) -> None:
    """Per cell: C_et and C_mt (paper Eq. 3-5) and the naturalness targets met, baseline next to
    this library; medians of the ratios."""
    old_cells = {(round(vx, 6), round(vy, 6)): m for vx, vy, m in N.library_naturalness(baseline, human=human)}
    new_cells = {(round(vx, 6), round(vy, 6)): m for vx, vy, m in cells}
    old_a, new_a = _cell_attrs(baseline), _cell_attrs(library)
    keys = sorted(set(old_a) & set(new_a))
    print()
    print(
        f"baseline {os.path.relpath(baseline, ROOT) if os.path.isabs(baseline) else baseline}: "
        f"{len(old_a)} valid cells; {len(keys)} cells valid in both"
    )
    print()
    print("| vx | vy | C_et old | C_et new | C_mt old | C_mt new | targets met old | new |")
    print("|" + "---|" * 8)
    r_et, r_mt = [], []
    for k in keys:
        o, n = old_a[k], new_a[k]
        met = []
        for cells_, key in ((old_cells, k), (new_cells, k)):
            m = cells_.get(key)
            res = [r for r in N.check_targets(m, *k) if r.applies] if m is not None else []
            met.append(f"{sum(r.passed for r in res)}/{len(res)}" if res else "-")
        vals = [
            float(o.get("C_et", np.nan)),
            float(n.get("C_et", np.nan)),
            float(o.get("C_mt", np.nan)),
            float(n.get("C_mt", np.nan)),
        ]
        if np.isfinite(vals[0]) and np.isfinite(vals[1]) and vals[0] > 0:
            r_et.append(vals[1] / vals[0])
        if np.isfinite(vals[2]) and np.isfinite(vals[3]) and vals[2] > 0:
            r_mt.append(vals[3] / vals[2])
        print(
            f"| {k[0]:+.1f} | {k[1]:+.1f} | "
            + " | ".join("-" if not np.isfinite(v) else f"{v:.3f}" for v in vals)
            + f" | {met[0]} | {met[1]} |"
        )
    print()
    if r_et:
        print(
            f"C_et new / old: median {np.median(r_et):.2f} (range {min(r_et):.2f} .. {max(r_et):.2f}) over "
            f"{len(r_et)} moving cells; C_mt new / old: median {np.median(r_mt):.2f} "
            f"(range {min(r_mt):.2f} .. {max(r_mt):.2f})"
        )


if __name__ == "__main__":
    sys.exit(main())
