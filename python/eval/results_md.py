"""``results.md``: every result of the paper next to ours, written from a benchmark's
results dict (``results.json``), so that one command reproduces the file.

:func:`build_markdown` writes it (figures copied beside it, linked relatively);
:func:`orderings` decides, from the data, whether each of the paper's orderings of
the gaits holds for us.  ``python -m eval.benchmark --results-md PATH`` writes it at
the end of a run; ``python -m eval.report RESULTS_JSON --results-md PATH`` rebuilds
it from an existing results.json.

Orderings: :mod:`eval.orderings`.
"""

from __future__ import annotations

import datetime
import os
from pathlib import Path

from eval.orderings import (  # noqa: F401 (re-exported: tests and eval.tradeoff use them from here)
    CONTRADICTED,
    DASH,
    HOLDS,
    KINDS,
    NAT_FMT,
    NOT_MEASURED,
    NOT_RESOLVED,
    SAME,
    _f,
    _measure,
    _sample_measure,
    _show,
    _trial_values,
    gait_controllers,
    measure_oscillation,
    measure_push,
    measure_walk,
    orderings,
    overall_verdict,
    pair_verdict,
    t_interval,
    walk_values,
)
from eval.paper import GAITS, paper_key, paper_results
from eval.paper import SOURCE as PAPER_SOURCE
from gaitopt.atomic import atomic_copy, atomic_write_text
from gaitopt.provenance import describe_commit

REPO = Path(__file__).resolve().parents[2]
NAT_KEYS = [
    ("ref_rmse", "ref RMSE [rad]"),
    ("ref_dtw", "ref DTW [rad]"),
    ("symmetry_rmse", "symmetry RMSE [rad]"),
    ("arm_leg_phase_deg", "arm-leg phase [deg]"),
    ("arm_swing_amp", "arm swing [rad]"),
    ("sparc", "SPARC"),
    ("ldlj", "LDLJ"),
    ("hf_share", "power >= 10 Hz"),
    ("cadence", "cadence [1/min]"),
    ("step_length", "step length [m]"),
]
HUMAN_KEYS = [
    ("pelvis_roll_p2p", "pelvis roll p2p [deg]"),
    ("pelvis_yaw_p2p", "pelvis yaw p2p [deg]"),
    ("swing_knee_peak_flexion", "swing knee [deg]"),
    ("walk_ratio", "walk ratio [m/(step/min)]"),
    ("step_width", "step width [m]"),
    ("shoulder_hip_correlation", "arm-leg corr"),
    ("hip_rms", "hip RMS [deg]"),
    ("knee_rms", "knee RMS [deg]"),
    ("gps", "GPS [deg]"),
]
#: the model-based controllers of eval.controllers, labelled as the baseline in every table
MODEL_BASED = ("qp", "step")
FIGURE_FILES = {"velocity_step": "velocity_step.png", "push": "push.png", "walk": "cot_speed.png"}


# ----------------------------------------------------------------------------- small helpers


def default_image_dir(md_path: str, run_dir: str | None) -> str:
    """Where the figures of ``md_path`` go: beside it when it lies in the run's output
    directory, else ``<its directory>/img/results`` (docs/results.md -> docs/img/results)."""
    md_dir = os.path.dirname(os.path.abspath(md_path))
    if run_dir is not None and os.path.abspath(run_dir) == md_dir:
        return md_dir
    return os.path.join(md_dir, "img", "results")


def _cell(s) -> str:
    return str(s).replace("|", "\\|").replace("\n", " ")


def _table(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(_cell(h) for h in header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cell(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def _show_path(p) -> str:
    """A path as written in the report: repository-relative when inside the repository."""
    if not p:
        return str(p)
    try:
        return os.path.relpath(os.path.abspath(p), REPO) if Path(os.path.abspath(p)).is_relative_to(REPO) else str(p)
    except (TypeError, ValueError):
        return str(p)


def _commit(c) -> str:
    """The commit of a run as the report names it (:func:`gaitopt.provenance.describe_commit`,
    the hash as code)."""
    return describe_commit(c, quote="`")


def _paper_source(src) -> str:
    """Where the run read the paper's numbers (they are copied into results.json's ``paper``); a file
    that has moved since is named with today's copy (eval.paper.SOURCE)."""
    shown = _show_path(src)
    text = f"`{shown}`"
    if src and shown != PAPER_SOURCE and not (REPO / shown).is_file():
        text += f" at the run's commit (today: `{PAPER_SOURCE}`)"
    return text + " (shared/paper/paper.tex, section IV)"


def copy_figures(figures: dict, image_dir: str, md_dir: str) -> dict:
    """Copy the figure files (PNG/GIF, and the self-contained rating page) of ``figures``
    ({name: path, "videos": {controller: path}})
    into ``image_dir``; returns the same shape with links relative to ``md_dir`` (missing files left out)."""
    os.makedirs(image_dir, exist_ok=True)
    used: dict[str, str] = {}

    def one(key: str, src) -> str | None:
        if not src or not os.path.isfile(src) or not src.lower().endswith((".png", ".gif", ".html")):
            return None
        name = os.path.basename(src)
        if used.get(name, src) != src:  # two sources with one file name
            name = f"{key}_{name}"
        used[name] = src
        dst = os.path.join(image_dir, name)
        atomic_copy(src, dst)
        return Path(os.path.relpath(dst, md_dir)).as_posix()

    links: dict = {}
    for k, v in figures.items():
        if k == "videos":
            links["videos"] = {c: ln for c, p in (v or {}).items() if (ln := one("video", p))}
        elif isinstance(v, str) and (ln := one(k, v)):
            links[k] = ln
    return links


# ----------------------------------------------------------------------------- the markdown


def _img(links: dict, key: str, alt: str) -> str:
    return f"![{alt}]({links[key]})" if key in links else "*(figure missing)*"


def build_markdown(res: dict, figures: dict, out_path: str, image_dir: str, regenerated_by: str | None = None) -> str:
    """Write ``out_path`` (markdown) from the results dict and {name: figure path, "videos": {controller: path}};
    the figures are copied into ``image_dir`` and linked relative to ``out_path``'s directory.
    ``regenerated_by``: the command that rebuilt the file from results.json (python -m eval.report), if any."""
    meta, S, P = res["meta"], res["summary"], res.get("paper") or paper_results()[0]
    labels = meta.get("labels", {})
    ctrls = list(meta.get("controllers", labels))
    md_dir = os.path.dirname(os.path.abspath(out_path))
    links = copy_figures(figures or {}, image_dir, md_dir)

    def L(c):
        lab = labels.get(c, c)
        return f"{lab} (model-based baseline)" if c in MODEL_BASED else lab

    def pk(c):
        return paper_key(labels.get(c, c))

    def order(d):  # the summary's controllers in run order
        return [c for c in ctrls if c in d] + [c for c in d if c not in ctrls]

    cmd = meta.get("command")
    parts = ["# Results: the paper next to our PyBullet benchmark", ""]
    if regenerated_by:
        gen = f"This file is generated: `{regenerated_by}` rebuilt it from the results.json of the run " + (
            f"`{cmd}`." if cmd else "whose command line was not recorded."
        )
    elif cmd:
        gen = f"This file is generated by `{cmd}`; rerun that command to reproduce it."
    else:
        gen = (
            "This file is generated from a benchmark run's results.json (the run did not record its command "
            "line); rebuild it with `python -m eval.report RESULTS_JSON --results-md PATH`."
        )
    parts += [
        f"> {gen} Do not edit it by hand. Protocols: [benchmark-protocol.md]"
        f"({Path(os.path.relpath(REPO / 'docs' / 'benchmark-protocol.md', md_dir)).as_posix()}).",
        "",
    ]
    lib = meta.get("library")
    lib_s = f"`{_show_path(lib)}`" if lib else "none"
    if meta.get("library_sha256"):
        lib_s += f" (sha256 `{meta['library_sha256'][:16]}`)"
    if meta.get("library_synthetic"):
        lib_s += " **SYNTHETIC: not an optimised gait**"
    rows = [
        ["controllers", ", ".join(f"{L(c)}: `{c}`" for c in ctrls)],
        ["mode", "quick (reduced trial counts)" if meta.get("quick") else "full"],
        ["seed", meta.get("seed")],
        ["trials", f"{meta.get('n_trials')} ({meta.get('errors', 0)} failed), {meta.get('jobs', '?')} processes"],
        ["wall time", f"{_f(meta.get('wall_s'), '{:.0f}')} s"],
        ["date", meta.get("date") or "not recorded"],
        ["commit", _commit(meta.get("commit"))],
        *(
            [
                [
                    "sittings",
                    "; ".join(f"{x.get('start', '?')} on {_commit(x.get('commit'))}" for x in meta["sittings"])
                    + f" ({meta.get('resumed_trials', 0)} trials "
                    "from earlier sittings; wall time: the sittings' up to their last trial)",
                ]
            ]
            if len(meta.get("sittings") or []) > 1
            else []
        ),
        *(
            [
                [
                    "reused",
                    f"{meta['reused_trials']} trials taken from earlier runs (`--reuse`, matched by experiment, "
                    "parameters, seed, policy files, library, robot and backend): "
                    + "; ".join(
                        f"{x.get('trials')} from `{_show_path(x.get('path'))}` (run of {x.get('date') or '?'} on "
                        f"{_commit(x.get('commit'))})"
                        for x in meta.get("reused_from") or []
                    )
                    + "; the command without `--reuse` runs them again",
                ]
            ]
            if meta.get("reused_trials")
            else []
        ),
        ["robot", f"{meta.get('robot')} (model hash `{str(meta.get('robot_hash'))[:16]}`)"],
        ["gait library", lib_s],
        ["paper numbers", _paper_source(meta.get("paper_source"))],
        ["command", f"`{cmd}`" if cmd else "not recorded by this run"],
    ]
    parts += [_table(["", ""], rows), ""]

    # ---- orderings
    ords = orderings(res)
    if ords:
        parts += [
            "## The paper's orderings: do they hold for us?",
            "",
            "A pairwise claim *holds* when our 95 % intervals are separated in the claimed direction, is "
            "*contradicted* when they are separated the other way, *not resolved* when they overlap (or a "
            "value has no interval, e.g. one sample; a deterministic value, repeats that agree, is a point "
            "interval), *not measured* when a gait is missing from the run or "
            "has no value; `<=`/`>=` are judged like `<`/`>`. An ordering is contradicted if any pair is, "
            "else not resolved, else not measured if any pair is, else it holds. Gaits are matched to the "
            "paper's by their labels (eval.paper.paper_key).",
            "",
            _table(
                ["paper's ordering", "paper", "ours: measured by", "verdict"],
                [[f"{o['name']}: {o['claim']}", o["paper"], o["measure"], f"**{o['verdict']}**"] for o in ords],
            ),
            "",
            _table(
                ["ordering", "pair", "ours", "verdict", "why"],
                [
                    [o["name"], p["pair"], p["ours"] or DASH, p["verdict"], p["detail"]]
                    for o in ords
                    for p in o["pairs"]
                ],
            ),
            "",
        ]

    # ---- velocity step
    if "velocity_step" in S:
        vs = S["velocity_step"]
        rows = [
            [
                L(c),
                _f(s.get("rise_time")),
                _f(s.get("t90")),
                _f(s.get("steady_state_error"), "{:.3f}"),
                _f(s.get("oscillation_amplitude"), "{:.3f}"),
                f"{s.get('falls')}/{s.get('n')}",
            ]
            for c, s in ((c, vs[c]) for c in order(vs))
        ]
        G = gait_controllers(res)
        if "gait1" in G and G["gait1"] in vs:
            s1 = vs[G["gait1"]]
            g1 = (
                "gait1 fell in every trial"
                if s1.get("falls") == s1.get("n")
                else "gait1 never reaches 90 % of 1 m/s: reproduced"
                if s1.get("t90") is None
                else f"gait1 reaches 90 % after {_f(s1.get('t90'))} s: not reproduced"
            )
        else:
            g1 = "gait1 was not in this run: not measured"
        parts += [
            "## 1. Velocity step 0 → 1 m/s (paper Fig. 4)",
            "",
            f"**Paper:** {P.get('velocity_step_0_to_1_mps', DASH)}.",
            "",
            _table(
                [
                    "controller",
                    "rise time 10-90 % [s]",
                    "t to 90 % [s]",
                    "steady-state error [m/s]",
                    "oscillation [m/s]",
                    "falls",
                ],
                rows,
            ),
            "",
            f"Ours: {g1}; gait2 vs gait3 oscillation: see the orderings above. Means over the trials that "
            'did not fall; "–": never reached / no trial without a fall.',
            "",
            _img(links, "velocity_step", "velocity step"),
            "",
        ]

    # ---- tracking
    if "tracking" in S:
        tr = S["tracking"]
        rows = [
            [
                L(c),
                _f(tr[c].get("rmse_vx"), "{:.3f}"),
                _f(tr[c].get("rmse_vy"), "{:.3f}"),
                _f(tr[c].get("rmse_yaw"), "{:.3f}"),
                f"{tr[c].get('falls')}/{tr[c].get('n')}",
            ]
            for c in order(tr)
        ]
        parts += [
            "## 2. Command tracking",
            "",
            "**Paper:** no numbers (text only).",
            "",
            _table(["controller", "RMSE vx [m/s]", "RMSE vy [m/s]", "RMSE yaw [rad/s]", "falls"], rows),
            "",
        ]

    # ---- yaw
    if "yaw" in S:
        py = P.get("max_yaw_rate_rad_s", {})
        y = S["yaw"]
        rows = [
            [
                L(c),
                _f(y[c].get("max_yaw_rate")),
                ", ".join(f"{d} {_f(v)}" for d, v in (y[c].get("per_direction") or {}).items()) or DASH,
                _f(py.get(pk(c))) if pk(c) in py else DASH,
            ]
            for c in order(y)
        ]
        parts += [
            "## 3. Maximum yaw rate",
            "",
            "**Paper:** " + ", ".join(f"{g} {_f(v, '{:.1f}')} rad/s" for g, v in py.items()) + ".",
            "",
            _table(["controller", "ours [rad/s]", "per direction [rad/s]", "paper [rad/s]"], rows),
            "",
        ]

    # ---- push
    if "push" in S:
        pp = P.get("push_recovery_percent", {})
        rows = []
        for c in order(S["push"]):
            g = pk(c)
            for i, kind in enumerate(KINDS):
                k = S["push"][c].get(kind)
                if not k:
                    continue
                x50 = k.get("x50") or {}
                if x50.get("x50") is not None:
                    ci = x50.get("ci") or [None, None]
                    x = f"{_f(x50['x50'], '{:.1f}')} {k.get('x_unit', '')}"
                    if ci[0] is not None:
                        x += f" [{_f(ci[0], '{:.1f}')}, {_f(ci[1], '{:.1f}')}]"
                else:
                    x = x50.get("note") or DASH
                w = k.get("wilson95") or [None, None]
                rate = k.get("rate")
                rows.append(
                    [
                        L(c),
                        kind,
                        f"{k.get('recovered')}/{k.get('n')}",
                        _f(None if rate is None else 100 * rate, "{:.0f}"),
                        f"[{_f(100 * w[0], '{:.0f}')}, {_f(100 * w[1], '{:.0f}')}]" if w[0] is not None else DASH,
                        x,
                        _f(pp[g][i], "{:.0f}") if g in pp else DASH,
                        k.get("fell_before_push", 0),
                    ]
                )
        paper = "; ".join(f"{g} {'/'.join(str(v) for v in pp[g])} %" for g in GAITS if g in pp)
        parts += [
            "## 4. Push recovery (paper Fig. 5)",
            "",
            f"**Paper** (linear/angular/both, 300 pushes each): {paper}. The paper gives no impulse "
            "distribution; ours is documented in the protocol, so only the ordering is comparable.",
            "",
            _table(
                [
                    "controller",
                    "test",
                    "recovered",
                    "ours %",
                    "Wilson 95 % [%]",
                    "50 % impulse [95 %]",
                    "paper %",
                    "fell before push",
                ],
                rows,
            ),
            "",
            _img(links, "push", "push recovery"),
            "",
        ]

    # ---- cost of transport
    if "walk" in S:
        cot = P.get("cost_of_transport_J_per_kg_m", {})
        pe, pm = cot.get("C_et", {}), cot.get("C_mt", {})
        rows = [["human (paper)", "", DASH, DASH, _f(pe.get("human")), _f(pm.get("human"))]]
        W = S["walk"]
        for c in order(W):
            g = pk(c)
            half = W[c].get("by_speed", {}).get("0.50", {})
            me, mm = measure_walk(res, c, "C_et"), measure_walk(res, c, "C_mt")
            rows.append(
                [
                    L(c),
                    f"{half.get('falls', DASH)}/{half.get('n', DASH)}",
                    _show(me) if me["value"] is not None else DASH,
                    _show(mm) if mm["value"] is not None else DASH,
                    _f(pe.get(g)) if g in pe else DASH,
                    _f(pm.get(g)) if g in pm else DASH,
                ]
            )
        speeds = sorted({v for c in W for v in W[c].get("by_speed", {})}, key=float)
        parts += [
            "## 5. Cost of transport at 0.5 m/s (paper Table IV)",
            "",
            "Ours: mean over the 0.5 m/s walks that did not fall, with a Student-t 95 % interval of the mean "
            "over the per-trial values in results.json (none with a single walk); `–`: undefined (fell or "
            "did not walk). Eq. 5 is dimensionless; Table IV labels it J/(kg m).",
            "",
            _table(["controller", "falls at 0.5 m/s", "C_et ours", "C_mt ours", "C_et paper", "C_mt paper"], rows),
            "",
        ]
        if len(speeds) > 1:
            rows = [
                [
                    L(c),
                    v,
                    _f(W[c]["by_speed"][v].get("C_et")),
                    _f(W[c]["by_speed"][v].get("C_mt")),
                    f"{W[c]['by_speed'][v].get('falls')}/{W[c]['by_speed'][v].get('n')}",
                ]
                for c in order(W)
                for v in speeds
                if v in W[c].get("by_speed", {})
            ]
            parts += [
                "Against speed (means):",
                "",
                _table(["controller", "vx [m/s]", "C_et", "C_mt", "falls"], rows),
                "",
            ]
        parts += [_img(links, "walk", "cost of transport, step length and cadence against speed"), ""]

        # ---- naturalness
        rows, rows_h = [], []
        for c in order(W):
            for v, sp in sorted(W[c].get("by_speed", {}).items(), key=lambda kv: float(kv[0])):
                nat = sp.get("naturalness") or {}
                rows.append([L(c), v] + [_f(nat.get(k), NAT_FMT.get(k, "{:.2f}")) for k, _ in NAT_KEYS])
                rows_h.append(
                    [L(c), v]
                    + [_f(nat.get(k), NAT_FMT.get(k, "{:.2f}")) for k, _ in HUMAN_KEYS]
                    + [f"{_f(nat.get('targets_met'), '{:.0f}')} / {_f(nat.get('targets_judged'), '{:.0f}')}"]
                )
        parts += [
            "## 6. Naturalness (paper Sec. IV-D; objective proxies of ours)",
            "",
            "**Paper:** only the user study below. Ours on the walk windows (means over the walks that did "
            "not fall; protocol section 6):",
            "",
            _table(["controller", "vx"] + [h for _, h in NAT_KEYS], rows),
            "",
            "Against human walking (gaitopt.gaits.naturalness, docs/naturalness.md):",
            "",
            _table(["controller", "vx"] + [h for _, h in HUMAN_KEYS] + ["targets met"], rows_h),
            "",
        ]

    # ---- user study
    us = P.get("user_study_median_likert_1to5", {})
    ours = res.get("ratings") or {}
    keys = list(GAITS) + [labels.get(c, c) for c in ctrls if pk(c) is None]

    def our_median(q, key):
        for lab, v in (ours.get(q) or {}).items():
            if lab == key or paper_key(lab) == key:
                return f"{_f(v.get('median'), '{:.1f}')} (n = {v.get('n')})"
        return DASH

    rows = [
        [
            k + (" (model-based baseline)" if any(k == labels.get(m) and m in ctrls for m in MODEL_BASED) else ""),
            _f(us.get("naturalness", {}).get(k), "{:.1f}"),
            _f(us.get("coordination", {}).get(k), "{:.1f}"),
            our_median("naturalness", k),
            our_median("coordination", k),
        ]
        for k in keys
    ]
    parts += [
        "## 7. User study (paper Fig. 6): median Likert score 1-5",
        "",
        "**Paper:** 51 raters. Questions: how natural the motion looks; how well legs and upper body/arms "
        "are coordinated.",
        "",
        _table(["gait", "paper naturalness", "paper coordination", "ours naturalness", "ours coordination"], rows),
        "",
    ]
    if not ours:
        page = (figures or {}).get("rating")
        where = (
            f"[rating.html]({links['rating']})"
            if links.get("rating")  # copied beside the images
            else f"rating.html (`{_show_path(page)}`)"
            if page
            else "rating.html (in the run's output directory)"
        )
        parts += [
            f"Ours: no ratings collected: see {where} and its instructions (raters watch the anonymised "
            "videos, answer both questions and download a CSV; `python -m eval.rating *.csv`, or "
            "`--ratings CSV...` to the benchmark, gives the medians).",
            "",
        ]
    vids = links.get("videos") or {}
    if vids:
        parts += [
            "Videos at 0.5 m/s (the ones on the rating page):",
            "",
            " ".join(f"![{L(c)}]({p})" for c, p in vids.items()),
            "",
        ]
    os.makedirs(os.path.dirname(os.path.abspath(out_path)), exist_ok=True)
    atomic_write_text(out_path, "\n".join(parts))
    return out_path


def today() -> str:
    """The date and time (UTC, ISO 8601, seconds) recorded in meta["date"]."""
    return datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0).isoformat()
