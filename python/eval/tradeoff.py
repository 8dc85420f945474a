"""The imitation trade-off: robustness against naturalness and cost of transport over a
sweep of one reward weight, from one benchmark run of the sweep's policies.

```
python -m rl.sweep --preset gait2 --weight imitation_joints=0,1,2.5,5,10 --out runs/imitation
python -m eval.benchmark --policy runs/imitation/*/policy --controller qp \\
    --experiments push walk --jobs 2 --out report_imitation/
python -m eval.tradeoff report_imitation/results.json --term imitation_joints --out docs/img/tradeoff
```

For every policy of the run the swept weight is the one it was trained with (its
``policy.json``'s ``reward_weights``, recorded in results.json by ``eval.benchmark``); the
measures are those of ``docs/results.md`` (``eval.results_md``): push recovery (linear,
angular, both; Wilson 95 %), and over the 0.5 m/s walks the cost of transport C_et, the
joint RMSE to the gait library's reference, and the RMS difference of the hip, knee and
ankle curves from the normative human ones (``gaitopt.gaits.naturalness``); Student-t 95 %
over trials.  Controllers without the weight (the QP tracker) are drawn as reference
points.  Writes ``OUT.png`` (one figure: push recovery against each of the three) and
``OUT.md`` (one table), and prints the table.
"""

from __future__ import annotations

import json
import os
import sys

import numpy as np

from eval import EvalError
from eval.results_md import KINDS, _f, _sample_measure, _table, _trial_values, measure_push, measure_walk, walk_values
from gaitopt.cliargs import Parser, add_out

#: the three sagittal joints whose RMS from the human curves make the "human RMS" measure
SAGITTAL = ("hip_rms", "knee_rms", "ankle_rms")


def controller_weights(res: dict, ctrl: str) -> dict | None:
    """The reward weights ``ctrl`` was trained with: results.json's ``meta.policies`` (written by
    eval.benchmark), else the ``policy.json`` of the policy directory named by ``ctrl``; None for a
    controller that is not a policy."""
    if not ctrl.startswith("policy:"):
        return None
    rec = ((res["meta"].get("policies") or {}).get(ctrl) or {}).get("reward_weights")
    if rec is not None:
        return dict(rec)
    path = os.path.join(ctrl[len("policy:") :], "policy.json")
    try:
        with open(path, encoding="utf-8") as f:
            return dict(json.load(f)["reward_weights"])
    except (OSError, ValueError, KeyError, TypeError):
        raise EvalError(f"{ctrl}: results.json does not record its reward weights and {path} is not readable") from None


def measure_human_rms(res: dict, ctrl: str, vx: float = 0.5) -> dict:
    """Mean over the sagittal joints of the RMS difference from the human curves [deg], per walk at ``vx``."""

    def get(r):
        nat = r.get("naturalness") or {}
        vals = [nat.get(k) for k in SAGITTAL]
        if any(v is None or not np.isfinite(v) for v in vals):
            return None
        return float(np.mean(vals))

    vals = walk_values(res, ctrl, vx, get)
    if not vals:
        return {
            "value": None,
            "ci": None,
            "n": 0,
            "why": f"no walk at {vx} m/s without a fall",
            "fmt": "{:.1f}",
            "scale": 1.0,
            "deterministic": False,
        }
    return _sample_measure(vals, "{:.1f}")


def walks_kept(res: dict, ctrl: str) -> tuple[int, int]:
    """(walks of ``ctrl`` without a fall, all its walks), over every commanded speed."""
    fell = _trial_values(res, ctrl, "walk", lambda t: bool(t["result"].get("fell"))) or []
    return len(fell) - sum(fell), len(fell)


def tradeoff_rows(res: dict, term: str, vx: float = 0.5) -> list[dict]:
    """One row per controller: ``label``, ``weight`` (of ``term``; None for a controller that is
    not a policy), the measures ``push_<kind>``, ``C_et``, ``ref_rmse``, ``human_rms`` and
    ``walks`` ((kept, all): walks without a fall, every speed).  Policies
    sorted by weight, then the others. EvalError when no policy of the run has ``term``."""
    rows = []
    for ctrl in res["meta"]["controllers"]:
        w = controller_weights(res, ctrl)
        if w is not None and term not in w:
            raise EvalError(f"{ctrl}: no reward term {term!r} in its weights ({', '.join(sorted(w))})")
        row = {
            "controller": ctrl,
            "label": res["meta"]["labels"].get(ctrl, ctrl),
            "weight": None if w is None else float(w.get(term, 0.0)),
        }
        for kind in KINDS:
            row[f"push_{kind}"] = measure_push(res, ctrl, kind)
        row["C_et"] = measure_walk(res, ctrl, "C_et", vx)
        row["ref_rmse"] = measure_walk(res, ctrl, "ref_rmse", vx)
        row["human_rms"] = measure_human_rms(res, ctrl, vx)
        row["walks"] = walks_kept(res, ctrl)
        rows.append(row)
    if not any(r["weight"] is not None for r in rows):
        raise EvalError("the run has no policies: nothing was swept")
    return sorted(rows, key=lambda r: (r["weight"] is None, r["weight"] if r["weight"] is not None else 0.0))


def _val(m: dict) -> str:
    if m["value"] is None:
        return "–"
    s = m["fmt"].format(m["value"] * m["scale"])
    if m["ci"] is not None:
        lo, hi = (x * m["scale"] for x in m["ci"])
        s += f" [{m['fmt'].format(lo)}, {m['fmt'].format(hi)}]"
    return s


def markdown(rows: list[dict], term: str, vx: float = 0.5) -> str:
    """The table: one line per controller, 95 % intervals in brackets; the last column counts the
    benchmark's walks (every commanded speed) that ended without a fall."""
    header = [
        f"{term}",
        "controller",
        *[f"push {k} [%]" for k in KINDS],
        f"C_et at {vx} m/s",
        "ref RMSE [rad]",
        "human RMS [deg]",
        "walks without a fall",
    ]
    body = [
        [
            _f(r["weight"], "{:g}") if r["weight"] is not None else "(not a policy)",
            r["label"],
            *[_val(r[f"push_{k}"]) for k in KINDS],
            _val(r["C_et"]),
            _val(r["ref_rmse"]),
            _val(r["human_rms"]),
            "{}/{}".format(*r["walks"]) if r["walks"][1] else "–",
        ]
        for r in rows
    ]
    return _table(header, body) + "\n"


def plot(rows: list[dict], term: str, path: str, vx: float = 0.5) -> str:
    """Push recovery (both kinds at once) against human RMS, library RMSE and C_et; one point per
    controller with its 95 % intervals, the policies joined in weight order and labelled by weight."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    xs = [
        ("human_rms", "RMS from human hip/knee/ankle curves [deg]\n(lower: more human)"),
        ("ref_rmse", "joint RMSE to the library reference [rad]\n(lower: closer to the optimised gait)"),
        ("C_et", f"cost of transport C_et at {vx} m/s\n(lower: cheaper)"),
    ]
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.4), sharey=True)

    def err(m, scale=1.0):
        if m["value"] is None or m["ci"] is None:
            return 0.0, 0.0
        return (m["value"] - m["ci"][0]) * scale, (m["ci"][1] - m["value"]) * scale

    missing: dict[str, str] = {}
    for ax, (key, xlabel) in zip(axes, xs):
        line = []
        for r in rows:
            mx, my = r[key], r["push_both"]
            if mx["value"] is None or my["value"] is None:
                missing.setdefault(r["label"], (mx if mx["value"] is None else my)["why"])
                continue
            x, y = mx["value"] * mx["scale"], my["value"] * 100.0
            ex, ey = err(mx, mx["scale"]), err(my, 100.0)
            policy = r["weight"] is not None
            ax.errorbar(
                [x],
                [y],
                xerr=np.array([ex]).T,
                yerr=np.array([ey]).T,
                fmt="o" if policy else "s",
                color="C0" if policy else "C3",
                ms=6,
                capsize=3,
                lw=1,
            )
            ax.annotate(
                f"{r['weight']:g}" if policy else r["label"],
                (x, y),
                textcoords="offset points",
                xytext=(6, 4),
                fontsize=9,
            )
            if policy:
                line.append((x, y))
        if len(line) > 1:
            ax.plot(*zip(*line), color="C0", lw=0.8, alpha=0.6)
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("push recovery, linear + angular [%]")
    fig.suptitle(
        f"{term}: robustness against naturalness and cost (points labelled by weight; bars: 95 % intervals)",
        fontsize=11,
    )
    if missing:  # say what is not drawn, and why
        fig.text(
            0.01, 0.01, "not drawn: " + "; ".join(f"{k} ({v})" for k, v in missing.items()), fontsize=8, color="0.35"
        )
    fig.tight_layout(rect=(0, 0.04 if missing else 0, 1, 1))
    from gaitopt.atomic import atomic_path

    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
    return path


def main(argv=None) -> int:
    from eval.report import load_results
    from gaitopt.atomic import atomic_path

    ap = Parser(prog="python -m eval.tradeoff", description=__doc__.split("\n\n")[0])
    ap.add_argument("results", help="results.json (or .json.gz) of python -m eval.benchmark")
    ap.add_argument("--term", default="imitation_joints", help="the swept reward term")
    add_out(ap, "output prefix: OUT.png and OUT.md", required=True)
    ap.add_argument("--vx", type=float, default=0.5, help="walking speed of C_et and the naturalness measures")
    a = ap.parse_args(argv)
    try:
        res = load_results(a.results)
        rows = tradeoff_rows(res, a.term, a.vx)
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        md = markdown(rows, a.term, a.vx)
        with atomic_path(a.out + ".md") as tmp:
            with open(tmp, "w", encoding="utf-8") as f:
                f.write(md)
        plot(rows, a.term, a.out + ".png", a.vx)
    except EvalError as exc:
        print(f"python -m eval.tradeoff: error: {exc}", file=sys.stderr)
        return 2
    print(md, end="")
    print(f"wrote {a.out}.md and {a.out}.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
