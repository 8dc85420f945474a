"""The paper's orderings of the gaits, judged from a benchmark's results (``results.json``).

Orderings: a pairwise claim "a > b" (or "<") *holds* when the 95 % intervals of a
and b are separated in the claimed direction, is *contradicted* when they are
separated the other way, *not resolved* when they overlap (or a value has no
interval), and *not measured* when a gait is missing from the run or has no value.
"<=" and ">=" are judged like "<" and ">".  A deterministic value (repeated trials that agree within :data:`SAME`) is
a point
interval against a sampled one, and two of them are compared as values.  Intervals: Wilson 95 % for push recovery
rates (from the summary); Student-t 95 % over the per-trial values for the cost of
transport, the reference RMSE and the oscillation amplitude (``res["trials"]``).
"""

from __future__ import annotations

import numpy as np

from eval.paper import GAITS, paper_key, paper_results

KINDS = ("linear", "angular", "both")
NOT_RESOLVED, HOLDS, CONTRADICTED, NOT_MEASURED = "not resolved", "holds", "contradicted", "not measured"
DASH = "–"
NAT_FMT = {
    "ref_rmse": "{:.3f}",
    "symmetry_rmse": "{:.3f}",
    "arm_swing_amp": "{:.3f}",
    "step_length": "{:.3f}",
    "walk_ratio": "{:.4f}",
    "step_width": "{:.3f}",
    "cadence": "{:.1f}",
    "arm_leg_phase_deg": "{:.1f}",
    "hf_share": "{:.1%}",
}


def _f(x, fmt="{:.2f}") -> str:
    if x is None:
        return DASH
    try:
        if isinstance(x, float) and not np.isfinite(x):
            return DASH
        return fmt.format(x)
    except (TypeError, ValueError):
        return str(x)


#: relative spread below which repeated trials count as one deterministic value
SAME = 1e-3


def t_interval(values, level: float = 0.95) -> tuple[float | None, tuple[float, float] | None]:
    """(mean, Student-t ``level`` interval of the mean) of per-trial values; interval None for n < 2
    and for values that agree within :data:`SAME` of their mean (repeats of a deterministic trial
    whose seed barely matters are one measurement, not n)."""
    v = np.asarray([x for x in values if x is not None], float)
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return None, None
    m = float(v.mean())
    if len(v) < 2 or np.ptp(v) <= SAME * abs(m):
        return m, None
    from scipy.stats import t

    half = float(t.ppf(0.5 + level / 2, len(v) - 1) * v.std(ddof=1) / np.sqrt(len(v)))
    return m, (m - half, m + half)


def gait_controllers(res: dict) -> dict[str, str]:
    """{'gait1'..'gait3': controller spec} for the controllers whose labels name a paper gait (first wins)."""
    labels = res["meta"].get("labels", {})
    out: dict[str, str] = {}
    for c in res["meta"].get("controllers", list(labels)):
        g = paper_key(labels.get(c, c))
        if g and g not in out:
            out[g] = c
    return out


def _measure(value, ci, n, why="", fmt="{:.2f}", scale=1.0, deterministic=False) -> dict:
    return {"value": value, "ci": ci, "n": n, "why": why, "fmt": fmt, "scale": scale, "deterministic": deterministic}


def _sample_measure(vals, fmt: str) -> dict:
    """The measure of per-trial values: mean and t interval, or one deterministic value."""
    m, ci = t_interval(vals)
    if ci is None and len(vals) > 1:
        return _measure(
            m,
            None,
            len(vals),
            f"its {len(vals)} trials agree within {SAME:.1%} (deterministic): one value",
            fmt=fmt,
            deterministic=True,
        )
    return _measure(m, ci, len(vals), "" if ci else f"n = {len(vals)}: no interval", fmt=fmt)


def _trial_values(res: dict, ctrl: str, experiment: str, get) -> list | None:
    """Per-trial values ``get(trial)`` (None skipped) of one controller; None when results.json has no such trials."""
    trials = [t for t in res.get("trials") or [] if t.get("experiment") == experiment and t.get("controller") == ctrl]
    if not trials:
        return None
    return [v for t in trials if "result" in t and (v := get(t)) is not None]


def measure_push(res: dict, ctrl: str, kind: str) -> dict:
    s = ((res["summary"].get("push") or {}).get(ctrl) or {}).get(kind)
    if not s or not s.get("n") or s.get("rate") is None:
        return _measure(None, None, 0, f"no {kind} push trials")
    return _measure(s["rate"], tuple(s["wilson95"]), s["n"], fmt="{:.0f}", scale=100.0)


def walk_values(res: dict, ctrl: str, vx: float, get) -> list | None:
    """``get(result)`` of each walk of ``ctrl`` at ``vx`` that did not fall (None values skipped);
    None when results.json has no walk trials of ``ctrl``."""

    def one(t):
        r = t["result"]
        if abs(float(t["params"].get("vx", np.nan)) - vx) > 1e-9 or r.get("fell"):
            return None
        return get(r)

    return _trial_values(res, ctrl, "walk", one)


def measure_walk(res: dict, ctrl: str, key: str, vx: float = 0.5) -> dict:
    """C_et / C_mt (result keys) or a naturalness key of the walks at ``vx``: t interval over the trials."""
    vals = walk_values(
        res, ctrl, vx, lambda r: r.get(key) if key in ("C_et", "C_mt") else (r.get("naturalness") or {}).get(key)
    )
    if vals is None:  # no per-trial data: the summary's point value
        sp = (((res["summary"].get("walk") or {}).get(ctrl) or {}).get("by_speed") or {}).get(f"{vx:.2f}") or {}
        v = sp.get(key) if key in ("C_et", "C_mt") else (sp.get("naturalness") or {}).get(key)
        if v is None:
            return _measure(None, None, 0, f"no {key} at {vx} m/s")
        return _measure(v, None, sp.get("n", 0) - sp.get("falls", 0), "point value only (no per-trial values)")
    if not [x for x in vals if x is not None]:
        return _measure(None, None, 0, f"no {key} at {vx} m/s (every walk fell or did not walk)")
    return _sample_measure(vals, NAT_FMT.get(key, "{:.2f}"))


def measure_oscillation(res: dict, ctrl: str) -> dict:
    vals = _trial_values(
        res,
        ctrl,
        "velocity_step",
        lambda t: None if t["result"].get("fell") else (t["result"].get("metrics") or {}).get("oscillation_amplitude"),
    )
    if vals is None:
        v = ((res["summary"].get("velocity_step") or {}).get(ctrl) or {}).get("oscillation_amplitude")
        if v is None:
            return _measure(None, None, 0, "no oscillation amplitude")
        return _measure(v, None, 0, "point value only (no per-trial values)", fmt="{:.3f}")
    if not [x for x in vals if x is not None]:
        return _measure(None, None, 0, "no velocity step without a fall", fmt="{:.3f}")
    return _sample_measure(vals, "{:.3f}")


def _show(m: dict) -> str:
    s = m["scale"]
    v = _f(m["value"] * s, m["fmt"])
    if m["ci"]:
        v += f" [{_f(m['ci'][0] * s, m['fmt'])}, {_f(m['ci'][1] * s, m['fmt'])}]"
    return v + (f" (n = {m['n']})" if m["n"] else "")


def pair_verdict(a: str, claim: str, b: str, ma: dict | None, mb: dict | None) -> dict:
    """Verdict of the claim ``a <claim> b`` (claim one of > >= < <=) from two measures
    (None: the gait was not in the run).  See the module docstring for the rule."""
    out = {"pair": f"{a} {claim} {b}", "ours": ""}
    missing = [g for g, m in ((a, ma), (b, mb)) if m is None]
    if missing:
        return {
            **out,
            "verdict": NOT_MEASURED,
            "detail": f"{' and '.join(missing)} {'was' if len(missing) == 1 else 'were'} not in this run",
        }
    out["ours"] = f"{a} {_show(ma)} vs {b} {_show(mb)}" if ma["value"] is not None and mb["value"] is not None else ""
    nodata = [f"{g}: {m['why']}" for g, m in ((a, ma), (b, mb)) if m["value"] is None]
    if nodata:
        return {**out, "verdict": NOT_MEASURED, "detail": "; ".join(nodata)}
    if ma["deterministic"] and mb["deterministic"]:  # exact values of the same deterministic condition
        a_v, b_v = ma["value"], mb["value"]
        holds = (
            a_v > b_v if claim == ">" else a_v >= b_v if claim == ">=" else a_v < b_v if claim == "<" else a_v <= b_v
        )
        note = (
            f"one deterministic value each (repeated trials agree within {SAME:.1%}): compared as values of "
            "this condition, without an interval"
        )
        if a_v == b_v and claim in (">", "<"):
            return {**out, "verdict": NOT_RESOLVED, "detail": "equal deterministic values"}
        return {**out, "verdict": HOLDS if holds else CONTRADICTED, "detail": note}
    # a deterministic value (repeats that agree) is its own interval against a sampled one
    ia, ib = (m["ci"] or ((m["value"], m["value"]) if m["deterministic"] else None) for m in (ma, mb))
    if ia is None or ib is None:
        why = "; ".join(f"{g}: {m['why'] or 'no interval'}" for g, m, i in ((a, ma, ia), (b, mb, ib)) if i is None)
        return {**out, "verdict": NOT_RESOLVED, "detail": why}
    (alo, ahi), (blo, bhi) = ia, ib
    if claim.startswith(">"):
        holds, reversed_ = alo > bhi, blo > ahi
    else:
        holds, reversed_ = ahi < blo, bhi < alo
    if holds:
        return {**out, "verdict": HOLDS, "detail": "intervals separated in the claimed direction"}
    if reversed_:
        return {**out, "verdict": CONTRADICTED, "detail": "intervals separated in the opposite direction"}
    return {**out, "verdict": NOT_RESOLVED, "detail": "intervals overlap"}


def overall_verdict(pairs: list[dict]) -> str:
    """contradicted if any pair is; else not resolved if any is; else not measured if any is; else holds."""
    vs = [p["verdict"] for p in pairs]
    for v in (CONTRADICTED, NOT_RESOLVED, NOT_MEASURED):
        if v in vs:
            return v
    return HOLDS


def orderings(res: dict) -> list[dict]:
    """The paper's orderings of the gaits, each judged from the data:
    [{"name", "claim", "paper", "measure", "pairs": [pair_verdict...], "verdict"}]."""
    G = gait_controllers(res)
    P = res.get("paper") or paper_results()[0]
    S = res["summary"]
    out = []

    def add(name, claim, paper, measure, chain, fn):
        ms = {g: (fn(G[g]) if g in G else None) for g in GAITS}
        pairs = [pair_verdict(a, rel, b, ms[a], ms[b]) for a, rel, b in chain]
        out.append(
            {
                "name": name,
                "claim": claim,
                "paper": paper,
                "measure": measure,
                "pairs": pairs,
                "verdict": overall_verdict(pairs),
            }
        )

    if "push" in S:
        pp = P.get("push_recovery_percent", {})
        for i, kind in enumerate(KINDS):
            paper = " > ".join(f"{pp[g][i]} %" for g in ("gait3", "gait2", "gait1") if g in pp)
            add(
                f"robustness ({kind} push)",
                "gait3 > gait2 > gait1",
                paper,
                "recovery % with Wilson 95 % interval",
                [("gait3", ">", "gait2"), ("gait2", ">", "gait1")],
                lambda c, k=kind: measure_push(res, c, k),
            )
    if "walk" in S:
        cet = P.get("cost_of_transport_J_per_kg_m", {}).get("C_et", {})
        add(
            "cost of transport",
            "gait2 <= gait1 < gait3",
            f"C_et {_f(cet.get('gait2'))} <= {_f(cet.get('gait1'))} < {_f(cet.get('gait3'))}",
            "C_et at 0.5 m/s, mean with t 95 % interval over the walks",
            [("gait2", "<=", "gait1"), ("gait1", "<", "gait3")],
            lambda c: measure_walk(res, c, "C_et"),
        )
        us = P.get("user_study_median_likert_1to5", {}).get("naturalness", {})
        add(
            "naturalness",
            "gait1 >= gait2 > gait3",
            f"user-study median {_f(us.get('gait1'), '{:.1f}')} >= {_f(us.get('gait2'), '{:.1f}')} > "
            f"{_f(us.get('gait3'), '{:.1f}')}",
            "joint RMSE to the gait-library reference at 0.5 m/s (ref RMSE, rad; lower = closer to the optimised "
            "gait = more natural), mean with t 95 % interval over the walks: the claim reads "
            "ref RMSE gait1 <= gait2 < gait3",
            [("gait1", "<=", "gait2"), ("gait2", "<", "gait3")],
            lambda c: measure_walk(res, c, "ref_rmse"),
        )
    if "velocity_step" in S:
        add(
            "velocity-step oscillation",
            "gait2 > gait3",
            "text: gait2 oscillates more around the target than gait3",
            "oscillation amplitude over the last 3 s [m/s], mean with t 95 % interval over the trials",
            [("gait2", ">", "gait3")],
            lambda c: measure_oscillation(res, c),
        )
    return out
