"""The self-contained HTML report (``index.html``): the paper's tables and figures
side by side with ours, each with its protocol.  Figures are PNGs (matplotlib,
Agg) and GIFs inlined as base64, so the one file can be mailed around.

``python -m eval.report RESULTS_JSON [--html OUT.html] [--results-md PATH]``
rebuilds the HTML and/or the markdown report (:mod:`eval.results_md`) from an
existing results.json without re-running trials: the figures are re-plotted from
the trials in results.json (the experiments' plot functions); the GIFs, which
need the simulator, are the ones beside results.json.  With neither option both
are rebuilt beside results.json (index.html, results.md).  Bad input: one line
on stderr, exit status 2.
"""

from __future__ import annotations

import base64
import html
import json
import os
import sys

from eval.paper import paper_key

PROTOCOLS = {
    "velocity_step": "Command 0 for 2 s, then 1 m/s forward (heading frame); CoM forward velocity at 50 Hz. "
    "Rise time 10-90 % of the target; steady state = last 3 s: error = target - mean, "
    "oscillation = half the 5-95 % range. Starts from the standing pose + U(+-0.01) rad joint noise.",
    "tracking": "Constant (vx, vy, yaw rate) commands on a grid; RMSE of the CoM velocity in the heading frame "
    "and of the yaw rate after a transient (3 s; quick 2 s); falls counted.",
    "yaw": "Yaw-rate command ramped from 0 (at 2 s) to 4 rad/s at 0.5 rad/s^2 (quick 1 rad/s^2), vx = vy = 0; "
    "result: the highest yaw rate (1 s moving average) sustained for 2 s before any fall.",
    "push": "Zero command; after 2 s, at a random gait phase, an impulse on the torso CoM over 0.1 s: linear "
    "|J| ~ U(0, 60) N s horizontal, uniform direction; angular |L| ~ U(0, 1) omega_ref d^T I d, d uniform "
    "on the sphere, I the whole-body inertia, omega_ref = 60 N s / (m h_com); both: one severity for both. "
    "Success: no fall for 3 s after the impulse. Recovery % with Wilson 95 % intervals; 50 % point of a "
    "logistic fit.",
    "walk": "Constant vx (0.5 m/s for Table IV; 0.25-1 m/s for the speed sweep): after a settle time the "
    "mechanical power of all motors is integrated at 1 kHz over the window; C_et = E_m / (m g D), "
    "C_mt = E_m+ / (m g D), D the CoM distance travelled (paper Eq. 3-5), averaged over samples.",
    "naturalness": "On the walk windows: joint RMSE and DTW to the gait-library reference, left/right symmetry "
    "(q(t) vs mirrored q(t + T/2)), arm-leg phase (left shoulder pitch vs right hip pitch at the "
    "gait frequency; human ~0 deg), SPARC of the CoM speed, LDLJ of the joint velocities, the share of "
    "their power at >= 10 Hz (chatter between control steps); and the "
    "figures of gaitopt.gaits.naturalness against robots/human_walking.yaml (the gait library's "
    "metrics: pelvis motion, swing knee, walk ratio, step width, arm-leg correlation, hip / knee "
    "RMS from the human curves, targets met).",
}


def _img(path: str) -> str:
    if not path or not os.path.isfile(path):
        return "<p><i>(figure missing)</i></p>"
    mime = "image/gif" if path.endswith(".gif") else "image/png"
    with open(path, "rb") as f:
        b64 = base64.b64encode(f.read()).decode()
    return f'<img style="max-width:100%" src="data:{mime};base64,{b64}">'


def _f(x, fmt="{:.2f}", pct=False) -> str:
    if x is None:
        return "&ndash;"
    try:
        return fmt.format(100 * x if pct else x)
    except (TypeError, ValueError):
        return html.escape(str(x))


def _table(header: list[str], rows: list[list[str]]) -> str:
    h = "".join(f"<th>{html.escape(c)}</th>" for c in header)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><tr>{h}</tr>{body}</table>"


def build_html(res: dict, figures: dict, out_path: str) -> str:
    """Write ``out_path`` from the results dict (as in results.json) and {name: figure path}."""
    S, P, labels = res["summary"], res["paper"], res["meta"]["labels"]
    ctrls = res["meta"]["controllers"]
    L = lambda c: html.escape(labels.get(c, c))  # noqa: E731
    parts = [
        f"""<!doctype html><html><head><meta charset="utf-8"><title>Sim-to-sim benchmark</title>
<style>body{{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em}}
table{{border-collapse:collapse;margin:.5em 0}}
td,th{{border:1px solid #bbb;padding:3px 8px;text-align:right}} th{{background:#eee}} .proto{{color:#444;font-size:90%}}
.warn{{color:#a00}}</style></head><body>
<h1>PyBullet sim-to-sim benchmark</h1>
<p>Controllers: {", ".join(L(c) for c in ctrls)}. Mode: {
            "quick (reduced trial counts)" if res["meta"]["quick"] else "full"
        };
seed {res["meta"]["seed"]}; {res["meta"]["n_trials"]} trials, {res["meta"]["jobs"]} processes,
{res["meta"]["wall_s"]:.0f} s.
Paper numbers from {html.escape(res["meta"]["paper_source"])}. Robot {html.escape(res["meta"]["robot"])}
(hash {res["meta"]["robot_hash"][:12]}). Gait library: {html.escape(str(res["meta"].get("library")))}
{'<span class="warn">(SYNTHETIC: not an optimised gait)</span>' if res["meta"].get("library_synthetic") else ""}.
CoT implementation: {html.escape(res["meta"]["cot_impl"])}. Failed trials: {res["meta"]["errors"]}.</p>
<p>Protocols in full: docs/benchmark-protocol.md. Raw numbers: results.json.</p>"""
    ]
    # ---- velocity step
    if "velocity_step" in S:
        rows = [
            [
                L(c),
                _f(s.get("rise_time")),
                _f(s.get("t90")),
                _f(s.get("steady_state_error"), "{:.3f}"),
                _f(s.get("oscillation_amplitude"), "{:.3f}"),
                f"{s['falls']}/{s['n']}",
            ]
            for c, s in S["velocity_step"].items()
        ]
        parts.append(
            f"<h2>1. Velocity step 0 &rarr; 1 m/s (paper Fig. 4)</h2><p class='proto'>{PROTOCOLS['velocity_step']}</p>"
            f"<p><b>Paper:</b> {html.escape(str(P.get('velocity_step_0_to_1_mps')))}</p>"
            + _table(
                [
                    "controller",
                    "rise time 10-90% [s]",
                    "t to 90% [s]",
                    "steady-state error [m/s]",
                    "oscillation amplitude [m/s]",
                    "falls",
                ],
                rows,
            )
            + _img(figures.get("velocity_step"))
        )
    # ---- tracking
    if "tracking" in S:
        rows = [
            [
                L(c),
                _f(s.get("rmse_vx"), "{:.3f}"),
                _f(s.get("rmse_vy"), "{:.3f}"),
                _f(s.get("rmse_yaw"), "{:.3f}"),
                f"{s['falls']}/{s['n']}",
            ]
            for c, s in S["tracking"].items()
        ]
        cells = []
        for c, s in S["tracking"].items():
            for cell in s["cells"]:
                r = cell["rmse"] or [None] * 3
                cells.append(
                    [
                        L(c),
                        html.escape(str(cell["command"])),
                        "fell" if cell["fell"] else "",
                        _f(r[0], "{:.3f}"),
                        _f(r[1], "{:.3f}"),
                        _f(r[2], "{:.3f}"),
                    ]
                )
        parts.append(
            f"<h2>2. Command tracking</h2><p class='proto'>{PROTOCOLS['tracking']}</p><p><b>Paper:</b> no "
            "numbers (text only).</p>"
            + _table(["controller", "RMSE vx [m/s]", "RMSE vy [m/s]", "RMSE yaw [rad/s]", "falls"], rows)
            + "<details><summary>per command</summary>"
            + _table(["controller", "command (vx, vy, yaw)", "", "RMSE vx", "RMSE vy", "RMSE yaw"], cells)
            + "</details>"
        )
    # ---- yaw
    if "yaw" in S:
        py = P.get("max_yaw_rate_rad_s", {})
        rows = [
            [L(c), _f(s.get("max_yaw_rate")), _f(py.get(paper_key(labels.get(c, c)) or "", None))]
            for c, s in S["yaw"].items()
        ]
        parts.append(
            f"<h2>3. Maximum yaw rate</h2><p class='proto'>{PROTOCOLS['yaw']}</p>"
            + _table(["controller", "ours [rad/s]", "paper [rad/s]"], rows)
            + "<p>Paper: gait2 2.1 rad/s, gait3 3.0 rad/s.</p>"
        )
    # ---- push
    if "push" in S:
        rows = []
        pp = P.get("push_recovery_percent", {})
        for c, s in S["push"].items():
            g = paper_key(labels.get(c, c))
            for i, kind in enumerate(("linear", "angular", "both")):
                k = s.get(kind)
                if not k:
                    continue
                x50 = k.get("x50") or {}
                rows.append(
                    [
                        L(c),
                        kind,
                        f"{k['recovered']}/{k['n']}",
                        _f(k["rate"], "{:.1f}", pct=True),
                        f"[{100 * k['wilson95'][0]:.1f}, {100 * k['wilson95'][1]:.1f}]",
                        (
                            _f(x50.get("x50"), "{:.1f}") + f" {k['x_unit']}"
                            if x50.get("x50") is not None
                            else html.escape(x50.get("note", ""))
                        ),
                        _f(pp[g][i], "{:.0f}") if g in pp else "&ndash;",
                    ]
                )
        parts.append(
            f"<h2>4. Push recovery (paper Fig. 5)</h2><p class='proto'>{PROTOCOLS['push']}</p>"
            + _table(["controller", "test", "recovered", "ours %", "Wilson 95% [%]", "50% impulse", "paper %"], rows)
            + _img(figures.get("push"))
        )
    # ---- CoT
    if "walk" in S:
        cot = P.get("cost_of_transport_J_per_kg_m", {})
        rows = [
            ["human (paper)", "", _f(cot.get("C_et", {}).get("human")), _f(cot.get("C_mt", {}).get("human")), "", ""]
        ]
        for c, s in S["walk"].items():
            g = paper_key(labels.get(c, c))
            half = s["by_speed"].get("0.50", {})
            rows.append(
                [
                    L(c),
                    f"{half.get('falls', '-')}/{half.get('n', '-')} falls",
                    _f(s.get("C_et")),
                    _f(s.get("C_mt")),
                    _f(cot.get("C_et", {}).get(g)) if g else "&ndash;",
                    _f(cot.get("C_mt", {}).get(g)) if g else "&ndash;",
                ]
            )
        parts.append(
            f"<h2>5. Cost of transport at 0.5 m/s (paper Table IV)</h2><p class='proto'>{PROTOCOLS['walk']}</p>"
            + _table(["controller", "", "C_et ours", "C_mt ours", "C_et paper", "C_mt paper"], rows)
            + _img(figures.get("walk"))
        )
        # ---- naturalness
        from eval.results_md import HUMAN_KEYS, NAT_FMT, NAT_KEYS

        human = HUMAN_KEYS + [("targets_met", "targets met")]
        rows, rows_h = [], []
        for c, s in S["walk"].items():
            for v, sp in sorted(s["by_speed"].items(), key=lambda kv: float(kv[0])):
                nat = sp.get("naturalness") or {}
                rows.append([L(c), v] + [_f(nat.get(k), NAT_FMT.get(k, "{:.2f}")) for k, _ in NAT_KEYS])
                rows_h.append(
                    [L(c), v]
                    + [_f(nat.get(k), NAT_FMT.get(k, "{:.2f}")) for k, _ in human[:-1]]
                    + [_f(nat.get("targets_met")) + " / " + _f(nat.get("targets_judged"))]
                )
        parts.append(
            f"<h2>6. Naturalness</h2><p class='proto'>{PROTOCOLS['naturalness']}</p>"
            + _table(["controller", "vx"] + [h for _, h in NAT_KEYS], rows)
            + "<p>Against human walking (gaitopt.gaits.naturalness, docs/naturalness.md):</p>"
            + _table(["controller", "vx"] + [h for _, h in human], rows_h)
        )
    # ---- videos & user study
    us = P.get("user_study_median_likert_1to5", {})
    rows = [
        [
            html.escape(g),
            _f(us.get("naturalness", {}).get(g), "{:.1f}"),
            _f(us.get("coordination", {}).get(g), "{:.1f}"),
        ]
        for g in ("gait1", "gait2", "gait3")
    ]
    ours = res.get("ratings")
    if ours:
        for q, per in ours.items():
            for g, v in per.items():
                rows.append(
                    [
                        html.escape(f"ours: {g} ({q}, n={v['n']})"),
                        _f(v["median"], "{:.1f}") if q == "naturalness" else "",
                        _f(v["median"], "{:.1f}") if q == "coordination" else "",
                    ]
                )
    vids = "".join(
        f"<div style='display:inline-block;margin:4px'><b>{L(c)}</b><br>{_img(p)}</div>"
        for c, p in figures.get("videos", {}).items()
    )
    parts.append(
        "<h2>Videos and user study (paper Fig. 6)</h2><p class='proto'>Each gait at 0.5 m/s, rendered "
        "offscreen (PyBullet TinyRenderer). The rating page (rating.html) asks the paper's two Likert "
        "questions; merge rater CSVs with <code>python -m eval.rating *.csv</code> or pass "
        "<code>--ratings</code> to the benchmark for the medians.</p>"
        + vids
        + _table(["gait", "naturalness median", "coordination median"], rows)
    )
    parts.append("</body></html>")
    with open(out_path, "w", encoding="utf-8") as f:
        f.write("\n".join(parts))
    return out_path


# ----------------------------------------------------------------------------- rebuilding from results.json

REQUIRED = ("meta", "summary", "paper")


def load_results(path: str) -> dict:
    """A results.json (or results.json.gz) of ``python -m eval.benchmark`` as a dict; EvalError (one
    line) otherwise.

    A results.json carries the SHA-256 of its content (``gaitopt.integrity``, top-level
    ``"sha256"``): one whose content does not match is refused.  Files without it predate sealed
    results (the runs committed under benchmarks/results/ until 2026-12-24) and are read as they
    are, as legacy files."""
    import gzip

    from eval import EvalError
    from gaitopt.integrity import HASH_KEY, IntegrityError, unseal

    if not os.path.isfile(path):
        raise EvalError(f"{path!r}: no such file")
    try:
        with gzip.open(path, "rt", encoding="utf-8") if path.endswith(".gz") else open(path, encoding="utf-8") as f:
            res = json.load(f)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, EOFError) as exc:
        raise EvalError(f"{path!r}: not a results.json (not JSON: {exc})") from None
    if isinstance(res, dict) and HASH_KEY in res:
        try:
            res = unseal(res, path)
        except IntegrityError as exc:
            raise EvalError(f"{exc}; it cannot be trusted as a results.json") from None
    # else: a legacy (unsealed) results.json, accepted explicitly
    missing = [k for k in REQUIRED if not isinstance(res, dict) or not isinstance(res.get(k), dict)]
    if not missing and not isinstance(res["meta"].get("labels"), dict):
        missing = ["meta.labels"]
    if missing:
        raise EvalError(f"{path!r}: not a results.json of python -m eval.benchmark (no {', '.join(missing)})")
    return res


def rebuild_figures(res: dict, run_dir: str, plot_dir: str) -> tuple[dict, dict]:
    """Re-plot the figures of ``res`` into ``plot_dir`` from its trials; a figure that cannot be
    re-plotted (no trials in results.json, plotting failed) is the file of that name in ``run_dir``
    if there is one.  Returns ({name: path, "videos": {controller: GIF}}, {name: how it was obtained})."""
    from eval.experiments import push
    from eval.experiments.locomotion import VelocityStep, Walk
    from eval.results_md import FIGURE_FILES

    S, labels = res["summary"], res["meta"]["labels"]
    trials = [t for t in res.get("trials") or [] if "result" in t]
    has = {e: any(t["experiment"] == e for t in trials) for e in ("velocity_step", "push")}
    plots = {
        "velocity_step": (has["velocity_step"], lambda p: VelocityStep.plot(trials, labels, p)),
        "push": (has["push"], lambda p: push.plot(trials, _nan_fits(S["push"]), labels, p)),
        "walk": (bool(S.get("walk")), lambda p: Walk.plot(S["walk"], labels, p)),
    }
    figures: dict = {}
    how: dict = {}
    for name, (possible, plot) in plots.items():
        if name not in S:
            continue
        old = os.path.join(run_dir, FIGURE_FILES[name])
        why = "no trials in results.json"
        if possible:
            try:
                figures[name] = plot(os.path.join(plot_dir, FIGURE_FILES[name]))
                how[name] = "re-plotted from results.json"
                continue
            except Exception as exc:  # fall back to the run's own file, and say so
                why = f"re-plot failed: {type(exc).__name__}: {' '.join(str(exc).split())}"
        if os.path.isfile(old):
            figures[name], how[name] = old, f"reused {old} ({why})"
        else:
            how[name] = f"missing ({why}; no {FIGURE_FILES[name]} beside results.json)"
    vids = {}
    for t in trials:
        if t["experiment"] != "video" or not t["result"].get("frames"):
            continue
        p = t["result"].get("path") or ""
        beside = os.path.join(run_dir, os.path.basename(p))
        if os.path.isfile(beside) or os.path.isfile(p):
            vids[t["controller"]] = beside if os.path.isfile(beside) else p
    figures["videos"] = vids
    if vids:
        how["videos"] = f"{len(vids)} GIF(s) reused (rendering needs the simulator)"
    # the rating page lies beside results.json, or where the run wrote its videos
    for d in dict.fromkeys([run_dir] + [os.path.dirname(p) for p in vids.values()]):
        if os.path.isfile(os.path.join(d, "rating.html")):
            figures["rating"] = os.path.join(d, "rating.html")
            break
    return figures, how


def _nan_fits(push_summary: dict) -> dict:
    """The push summary with the logistic fits' nulls (NaN in results.json) back as NaN, as push.plot expects."""
    out = {}
    for c, kinds in push_summary.items():
        out[c] = {}
        for kind, k in kinds.items():
            fit = k.get("x50") if isinstance(k, dict) else None
            if isinstance(fit, dict):
                k = {
                    **k,
                    "x50": {f: (float("nan") if fit.get(f) is None else fit[f]) for f in ("x50", "a", "b")}
                    | {f: v for f, v in fit.items() if f not in ("x50", "a", "b")},
                }
            out[c][kind] = k
    return out


def main(argv=None) -> int:
    import datetime
    import shlex
    import tempfile

    from eval import EvalError
    from eval.results_md import build_markdown, default_image_dir
    from gaitopt.cliargs import Parser

    ap = Parser(
        prog="python -m eval.report",
        description="Rebuild index.html and/or results.md from a results.json without re-running trials.",
    )
    ap.add_argument("results_json", help="results.json of python -m eval.benchmark")
    ap.add_argument("--html", default=None, metavar="OUT.html", help="write the HTML report here")
    ap.add_argument(
        "--results-md",
        default=None,
        metavar="PATH",
        help="write the markdown report here (images: beside it when PATH is in the results.json "
        "directory, else DIR(PATH)/img/results)",
    )
    try:
        a = ap.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    try:
        res = load_results(a.results_json)
        run_dir = os.path.dirname(os.path.abspath(a.results_json))
        html_out, md_out = a.html, a.results_md
        if html_out is None and md_out is None:
            html_out, md_out = os.path.join(run_dir, "index.html"), os.path.join(run_dir, "results.md")
        for p in (html_out, md_out):
            if p and os.path.isdir(p):
                raise EvalError(f"{p!r}: is a directory (give a file path)")
        if not res["meta"].get("date"):
            mtime = datetime.datetime.fromtimestamp(os.path.getmtime(a.results_json), datetime.timezone.utc)
            res["meta"]["date"] = f"{mtime.replace(microsecond=0).isoformat()} (results.json modification time)"
        cmd = shlex.join(["python", "-m", "eval.report", *(sys.argv[1:] if argv is None else argv)])
        with tempfile.TemporaryDirectory(prefix="eval-report-") as tmp:
            figures, how = rebuild_figures(res, run_dir, tmp)
            wrote = []
            if html_out:
                os.makedirs(os.path.dirname(os.path.abspath(html_out)), exist_ok=True)
                wrote.append(build_html(res, figures, html_out))
            if md_out:
                img = default_image_dir(md_out, run_dir)
                build_markdown(res, figures, md_out, img, regenerated_by=cmd)
                wrote.append(f"{md_out} (images in {img})")
    except (EvalError, OSError) as exc:
        msg = " ".join(str(exc).split()) or type(exc).__name__
        print(f"python -m eval.report: error: {msg}", file=sys.stderr)
        return 2
    print("wrote " + ", ".join(wrote))
    for name, h in how.items():
        print(f"  {name}: {h}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
