"""results.md (eval.results_md) and ``python -m eval.report``: the paper's numbers next to ours,
the orderings' verdicts, figure copies and links, bad input.

tests/eval/data/results_quick.json is a trimmed copy of a real ``--quick`` run (qp, gait2, gait3;
yaw traces dropped, trial values rounded to 6 digits; summaries untouched).
"""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from eval import results_md as rm

DATA = Path(__file__).parent / "data" / "results_quick.json"
PYTHON = str(Path(__file__).resolve().parents[2] / "python")
PNG = b"\x89PNG\r\n\x1a\n" + b"\0" * 32  # only copied, never decoded


def quick():
    return json.loads(DATA.read_text())


def _cli(module, *args):
    env = dict(os.environ, PYTHONPATH=PYTHON)
    return subprocess.run([sys.executable, "-m", module, *args], capture_output=True, text=True, env=env, timeout=300)


def _row(md: str, section: str, *first_cells: str) -> list[str]:
    """The cells of the first table row of ``section`` (a '## ' heading prefix) starting with ``first_cells``."""
    body = md.split("\n## " + section, 1)[1].split("\n## ", 1)[0]
    for line in body.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and cells[: len(first_cells)] == list(first_cells):
            return cells
    raise AssertionError(f"no row {first_cells} in section {section!r}")


# ----------------------------------------------------------------------------- constructed results


def _push(k, n=100):
    from eval.stats import wilson_interval

    return {
        "n": n,
        "recovered": k,
        "rate": k / n,
        "wilson95": list(wilson_interval(k, n)),
        "errors": 0,
        "fell_before_push": 0,
        "x50": {"x50": None, "note": "n/a"},
        "x_unit": "N s",
    }


def make_res(push=None, cet=None, ref=None, osc=None):
    """A results dict; push {gait: (k_linear, k_angular, k_both) of 100}, cet/ref/osc {gait: [per-trial values]}.
    The qp controller is always there (model-based baseline)."""
    gaits = sorted(set(push or {}) | set(cet or {}) | set(ref or {}) | set(osc or {}))
    ctrls = ["qp"] + [f"policy:runs/{g}" for g in gaits]
    labels = {"qp": "qp", **{f"policy:runs/{g}": g for g in gaits}}
    S = {"push": {"qp": {k: _push(10) for k in rm.KINDS}}, "walk": {}, "velocity_step": {}}
    trials = []
    for g in gaits:
        c = f"policy:runs/{g}"
        if push and g in push:
            S["push"][c] = {kind: _push(k) for kind, k in zip(rm.KINDS, push[g])}
        ce, rf = (cet or {}).get(g, []), (ref or {}).get(g, [])
        for i in range(max(len(ce), len(rf))):
            trials.append(
                {
                    "experiment": "walk",
                    "controller": c,
                    "params": {"vx": 0.5},
                    "result": {
                        "fell": False,
                        "C_et": ce[i] if i < len(ce) else None,
                        "C_mt": 0.1,
                        "naturalness": {"ref_rmse": rf[i] if i < len(rf) else None},
                    },
                }
            )
        n = max(len(ce), len(rf))
        S["walk"][c] = {
            "by_speed": {
                "0.50": {
                    "n": n,
                    "falls": 0,
                    "C_et": sum(ce) / len(ce) if ce else None,
                    "C_mt": 0.1,
                    "naturalness": {"ref_rmse": rf[0] if rf else None},
                }
            },
            "C_et": None,
            "C_mt": None,
        }
        for v in (osc or {}).get(g, []):
            trials.append(
                {
                    "experiment": "velocity_step",
                    "controller": c,
                    "params": {},
                    "result": {"fell": False, "metrics": {"oscillation_amplitude": v}},
                }
            )
        S["velocity_step"][c] = {"n": len((osc or {}).get(g, [])), "falls": 0, "oscillation_amplitude": None}
    S["walk"]["qp"] = {"by_speed": {"0.50": {"n": 1, "falls": 1, "C_et": None, "C_mt": None}}, "C_et": None}
    S["velocity_step"]["qp"] = {"n": 1, "falls": 1}
    from eval.paper import paper_results

    return {
        "meta": {
            "controllers": ctrls,
            "labels": labels,
            "quick": False,
            "seed": 3,
            "n_trials": len(trials),
            "errors": 0,
            "wall_s": 12.0,
            "jobs": 2,
            "robot": "humanoid23",
            "robot_hash": "ab" * 32,
            "library": "lib.h5",
            "paper_source": "test",
            "command": "python -m eval.benchmark --seed 3",
        },
        "paper": paper_results()[0],
        "summary": S,
        "ratings": None,
        "trials": trials,
    }


def verdicts(res):
    return {o["name"]: o for o in rm.orderings(res)}


def test_robustness_verdicts_holds_unresolved_contradicted_not_measured():
    # Wilson intervals of k/100: 95 -> [0.89, 0.98], 50 -> [0.40, 0.60], 5 -> [0.02, 0.11]
    o = verdicts(make_res(push={"gait3": (95, 50, 5), "gait2": (50, 55, 95), "gait1": (5, 45, 50)}))
    lin, ang, both = (o[f"robustness ({k} push)"] for k in rm.KINDS)
    assert [p["verdict"] for p in lin["pairs"]] == ["holds", "holds"] and lin["verdict"] == "holds"
    assert [p["verdict"] for p in ang["pairs"]] == ["not resolved", "not resolved"]
    assert ang["verdict"] == "not resolved"
    assert [p["verdict"] for p in both["pairs"]] == ["contradicted", "holds"] and both["verdict"] == "contradicted"
    assert lin["pairs"][0]["pair"] == "gait3 > gait2" and "95 [89, 98]" in lin["pairs"][0]["ours"]

    o = verdicts(make_res(push={"gait3": (95, 95, 95), "gait2": (5, 5, 5)}))  # no gait1
    lin = o["robustness (linear push)"]
    assert lin["pairs"][0]["verdict"] == "holds"
    assert lin["pairs"][1]["verdict"] == "not measured" and lin["pairs"][1]["detail"] == "gait1 was not in this run"
    assert lin["verdict"] == "not measured"


def test_cot_naturalness_oscillation_verdicts_from_per_trial_intervals():
    base = {"gait1": [0.60, 0.61, 0.62], "gait2": [0.50, 0.51, 0.52], "gait3": [0.90, 0.91, 0.92]}
    o = verdicts(make_res(cet=base, ref=base))
    assert [p["verdict"] for p in o["cost of transport"]["pairs"]] == ["holds", "holds"]  # 0.51 <= 0.61 < 0.91
    # ref RMSE: gait1 <= gait2 is contradicted (0.61 > 0.51, separated), gait2 < gait3 holds
    assert [p["verdict"] for p in o["naturalness"]["pairs"]] == ["contradicted", "holds"]
    assert o["naturalness"]["verdict"] == "contradicted"
    wide = {"gait1": [0.4, 0.8, 0.6], "gait2": [0.5, 0.51, 0.52], "gait3": [0.9, 0.91, 0.92]}
    assert verdicts(make_res(cet=wide))["cost of transport"]["pairs"][0]["verdict"] == "not resolved"
    # one walk each: a mean but no interval -> not resolved, and it says why
    p = verdicts(make_res(cet={"gait1": [0.6], "gait2": [0.5], "gait3": [0.9]}))["cost of transport"]["pairs"][0]
    assert p["verdict"] == "not resolved" and "no interval" in p["detail"] and "0.50" in p["ours"]
    # oscillation: gait2 > gait3 claimed
    o = verdicts(make_res(osc={"gait2": [0.10, 0.11, 0.12], "gait3": [0.02, 0.03, 0.04]}))
    assert o["velocity-step oscillation"]["verdict"] == "holds"
    o = verdicts(make_res(osc={"gait2": [0.02, 0.03, 0.04], "gait3": [0.10, 0.11, 0.12]}))
    assert o["velocity-step oscillation"]["verdict"] == "contradicted"
    # a gait present whose walks all fell: not measured, with the reason
    res = make_res(cet={"gait1": [0.6, 0.61], "gait2": [0.5, 0.52], "gait3": [0.9, 0.92]})
    for t in res["trials"]:
        if t["controller"].endswith("gait1"):
            t["result"] = {"fell": True}
    p = verdicts(res)["cost of transport"]["pairs"][0]
    assert p["verdict"] == "not measured" and p["detail"].startswith("gait1: no C_et")


def test_t_interval():
    m, ci = rm.t_interval([1.0, 2.0, 3.0])
    assert m == 2.0 and ci == pytest.approx((2 - 4.302653 / 3**0.5, 2 + 4.302653 / 3**0.5), rel=1e-6)
    assert rm.t_interval([1.0]) == (1.0, None) and rm.t_interval([]) == (None, None)


def test_markdown_paper_numbers_next_to_ours_and_verdicts(tmp_path):
    res = make_res(
        push={"gait3": (95, 50, 5), "gait2": (50, 55, 95)},
        cet={"gait2": [0.50, 0.51, 0.52], "gait3": [0.90, 0.91, 0.92]},
    )
    out = tmp_path / "results.md"
    rm.build_markdown(res, {}, str(out), str(tmp_path))
    md = out.read_text()
    assert "`python -m eval.benchmark --seed 3`" in md and "generated by" in md
    r = _row(md, "4. Push recovery", "gait3", "linear")
    assert r[2:4] == ["95/100", "95"] and r[6] == "58"  # ours next to the paper's %
    assert _row(md, "4. Push recovery", "gait2", "both")[6] == "30"
    assert _row(md, "4. Push recovery", "qp (model-based baseline)", "linear")[6] == "–"
    r = _row(md, "5. Cost of transport", "gait2")
    assert r[2].startswith("0.51 [0.49, 0.53] (n = 3)") and r[4:6] == ["0.54", "0.35"]
    assert _row(md, "5. Cost of transport", "human (paper)")[4:6] == ["0.20", "0.05"]
    assert _row(md, "The paper's orderings", "robustness (both push): gait3 > gait2 > gait1")[3] == "**contradicted**"
    assert _row(md, "The paper's orderings", "cost of transport", "gait2 <= gait1")[3] == "not measured"
    assert "no ratings collected: see rating.html" in md
    assert not [f for f in os.listdir(tmp_path) if f.endswith(".tmp")]  # atomic write left no temp file


def test_markdown_on_the_quick_run(tmp_path):
    res = quick()
    out = tmp_path / "docs" / "results.md"
    rm.build_markdown(res, {}, str(out), rm.default_image_dir(str(out), str(tmp_path / "run")))
    md = out.read_text()
    assert _row(md, "3. Maximum yaw rate", "gait2")[1:] == ["3.33", "left 3.33", "2.10"]
    assert _row(md, "3. Maximum yaw rate", "gait3")[3] == "3.00"
    assert _row(md, "3. Maximum yaw rate", "qp (model-based baseline)")[1] == "1.03"
    assert _row(md, "4. Push recovery", "gait3", "linear")[2:7] == [
        "7/10",
        "70",
        "[40, 89]",
        "38.7 N s [22.9, 149.3]",
        "58",
    ]
    assert _row(md, "5. Cost of transport", "gait2")[2:6] == ["0.29 (n = 1)", "0.16 (n = 1)", "0.54", "0.35"]
    assert _row(md, "1. Velocity step", "gait3")[1:6] == ["0.58", "0.64", "0.002", "0.065", "0/1"]
    assert _row(md, "1. Velocity step", "qp (model-based baseline)")[5] == "1/1"
    assert _row(md, "2. Command tracking", "qp (model-based baseline)")[4] == "1/3"
    assert _row(md, "6. Naturalness", "gait2", "0.50")[2] == "0.088"
    assert _row(md, "7. User study", "gait1")[1:] == ["4.0", "3.6", "–", "–"]
    for name in ("robustness (linear push)", "cost of transport", "naturalness"):
        assert (
            _row(
                md,
                "The paper's orderings",
                name,
                "gait2 > gait1" if "robust" in name else "gait2 <= gait1" if "cost" in name else "gait1 <= gait2",
            )[3]
            == "not measured"
        )
    # gait3 70 % [40, 89] vs gait2 100 % [72, 100]: overlapping
    assert _row(md, "The paper's orderings", "robustness (linear push)", "gait3 > gait2")[3] == "not resolved"
    assert "quick (reduced trial counts)" in md and "not recorded by this run" in md


def test_ratings_are_shown_next_to_the_paper(tmp_path):
    res = quick()
    res["ratings"] = {
        "naturalness": {"gait2": {"median": 3.0, "n": 7}},
        "coordination": {"gait2": {"median": 4.0, "n": 7}},
    }
    rm.build_markdown(res, {}, str(tmp_path / "r.md"), str(tmp_path))
    md = (tmp_path / "r.md").read_text()
    assert _row(md, "7. User study", "gait2")[1:] == ["3.6", "3.4", "3.0 (n = 7)", "4.0 (n = 7)"]
    assert "no ratings collected" not in md


def test_images_copied_and_links_resolve(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    figs = {}
    for name, f in rm.FIGURE_FILES.items():
        (run / f).write_bytes(PNG + name.encode())
        figs[name] = str(run / f)
    (run / "video_gait2.gif").write_bytes(b"GIF89a" + b"\0" * 10)
    figs["videos"] = {"policy:robots/humanoid23/policies/gait2": str(run / "video_gait2.gif")}
    figs["walk_missing"] = str(run / "nope.png")
    md_path = tmp_path / "docs" / "results.md"
    img = rm.default_image_dir(str(md_path), str(run))
    assert Path(img) == tmp_path / "docs" / "img" / "results"
    rm.build_markdown(quick(), figs, str(md_path), img)
    md = md_path.read_text()
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert len(links) == 4 and all(not os.path.isabs(ln) and ln.startswith("img/results/") for ln in links)
    for ln in links:
        dst = md_path.parent / ln
        assert dst.is_file() and dst.read_bytes() == (run / dst.name).read_bytes()
    # the default: the markdown in the run's own directory, images beside it (no copy onto itself)
    md2 = run / "results.md"
    assert rm.default_image_dir(str(md2), str(run)) == str(run)
    rm.build_markdown(quick(), figs, str(md2), str(run))
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md2.read_text())
    assert "push.png" in links and all((run / ln).is_file() for ln in links)
    assert (run / "push.png").read_bytes() == PNG + b"push"


def test_cli_bad_input_one_line_exit_2(tmp_path):
    (tmp_path / "x.json").write_text('{"meta": {}}')
    (tmp_path / "junk.json").write_text("not json")
    for args, msg in (
        ([str(tmp_path / "missing.json")], "no such file"),
        ([str(tmp_path / "x.json")], "not a results.json"),
        ([str(tmp_path / "junk.json")], "not a results.json"),
        ([], "required"),
    ):
        r = _cli("eval.report", *args)
        assert r.returncode == 2, r
        assert r.stderr.strip().count("\n") == 0 and "error:" in r.stderr and msg in r.stderr, r.stderr
        assert r.stdout == ""


def test_cli_rebuilds_markdown_and_html_from_results_json(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    (run / "results.json").write_text(DATA.read_text())
    md = tmp_path / "docs" / "results.md"
    r = _cli("eval.report", str(run / "results.json"), "--results-md", str(md), "--html", str(tmp_path / "i.html"))
    assert r.returncode == 0, r.stderr
    assert "re-plotted" in r.stdout
    text = md.read_text()
    assert f"`python -m eval.report {run / 'results.json'} --results-md {md}" in text
    for f in rm.FIGURE_FILES.values():  # re-plotted from the trials, copied beside the markdown, linked
        assert (md.parent / "img" / "results" / f).read_bytes()[:8] == PNG[:8]
        assert f"](img/results/{f})" in text
    assert (tmp_path / "i.html").stat().st_size > 10000


def test_benchmark_records_its_command_and_writes_results_md(tmp_path):
    from eval.benchmark import parse_args

    a = parse_args(["--controller", "stand", "--out", "o u t"])
    assert a.command == "python -m eval.benchmark --controller stand --out 'o u t'" and a.results_md is None
    md = tmp_path / "docs" / "results.md"
    r = _cli(
        "eval.benchmark",
        "--controller",
        "stand",
        "--quick",
        "--experiments",
        "velocity_step",
        "--jobs",
        "1",
        "--no-progress",
        "--out",
        str(tmp_path / "rep"),
        "--results-md",
        str(md),
    )
    assert r.returncode == 0, r.stderr
    meta = json.loads((tmp_path / "rep" / "results.json").read_text())["meta"]
    assert meta["command"].startswith("python -m eval.benchmark --controller stand") and meta["date"]
    text = md.read_text()
    assert f"This file is generated by `{meta['command']}`" in text
    assert (md.parent / "img" / "results" / "velocity_step.png").is_file()
    assert "](img/results/velocity_step.png)" in text


def test_identical_repeats_are_one_deterministic_value():
    """Repeats of a deterministic trial give no interval; two such values are compared exactly."""
    assert rm.t_interval([0.29, 0.29, 0.29]) == (pytest.approx(0.29), None)
    a = rm._sample_measure([0.1, 0.1, 0.1], "{:.2f}")
    b = rm._sample_measure([0.3, 0.3, 0.3], "{:.2f}")
    assert a["deterministic"] and a["ci"] is None and a["n"] == 3
    assert rm.pair_verdict("gait2", "<", "gait3", a, b)["verdict"] == rm.HOLDS
    assert rm.pair_verdict("gait2", ">", "gait3", a, b)["verdict"] == rm.CONTRADICTED
    assert rm.pair_verdict("gait2", ">", "gait3", a, a)["verdict"] == rm.NOT_RESOLVED
    noisy = rm._sample_measure([0.2, 0.4, 0.3], "{:.2f}")
    assert not noisy["deterministic"] and noisy["ci"] is not None
    # one deterministic side against a sampled one ([0.05, 0.55]): the value is a point interval
    assert rm.pair_verdict("gait2", "<", "gait3", a, noisy)["verdict"] == rm.NOT_RESOLVED  # 0.1 inside it
    far = rm._sample_measure([0.8, 0.8, 0.8], "{:.2f}")
    assert rm.pair_verdict("gait2", ">", "gait3", far, noisy)["verdict"] == rm.HOLDS
    assert rm.pair_verdict("gait2", "<=", "gait3", far, noisy)["verdict"] == rm.CONTRADICTED
    assert rm.pair_verdict("gait2", "<", "gait3", noisy, far)["verdict"] == rm.HOLDS


def test_rebuilt_report_finds_the_rating_page_where_the_videos_are(tmp_path):
    from eval.report import rebuild_figures

    res = quick()
    rep, elsewhere = tmp_path / "report", tmp_path / "archive"
    rep.mkdir()
    elsewhere.mkdir()
    for t in res["trials"]:
        if t["experiment"] == "video":
            t["result"]["path"] = str(rep / t["result"]["path"])
            (rep / os.path.basename(t["result"]["path"])).write_bytes(b"GIF89a")
    figs, _ = rebuild_figures(res, str(elsewhere), str(tmp_path / "plots"))
    assert "rating" not in figs  # no page anywhere: none is linked
    (rep / "rating.html").write_text("<html></html>")
    figs, _ = rebuild_figures(res, str(elsewhere), str(tmp_path / "plots"))
    assert figs["rating"] == str(rep / "rating.html") and len(figs["videos"]) == 3
    md = tmp_path / "docs" / "results.md"
    rm.build_markdown(res, figs, str(md), rm.default_image_dir(str(md), str(elsewhere)))
    assert "[rating.html](img/results/rating.html)" in md.read_text()
    assert (md.parent / "img" / "results" / "rating.html").read_text() == "<html></html>"


def test_header_names_only_commits_that_exist(tmp_path):
    # results.json keeps gaitopt.provenance's short form; the generated doc says it in words
    res = make_res(push={"gait3": (95, 50, 5), "gait2": (50, 55, 95), "gait1": (5, 45, 50)})
    res["meta"].update(
        commit="cdb1e2a+changes",
        paper_source="docs/paper/tables.yaml",
        sittings=[
            {"start": "2026-12-23T23:44:56Z", "commit": "cdb1e2a"},
            {"start": "2026-12-24T00:01:00Z", "commit": "0a805f0+changes"},
        ],
    )
    out = tmp_path / "results.md"
    rm.build_markdown(res, {}, str(out), str(tmp_path))
    head = out.read_text().split("\n## ", 1)[0]
    assert "+changes" not in head
    assert "| commit | `cdb1e2a` with uncommitted changes |" in head
    assert "on `cdb1e2a`; 2026-12-24T00:01:00Z on `0a805f0` with uncommitted changes" in head
    # a paper file that has moved since the run is named with today's copy
    assert "`docs/paper/tables.yaml` at the run's commit (today: `python/eval/data/paper_tables.yaml`)" in head
    res["meta"].update(commit="cdb1e2a", paper_source="python/eval/data/paper_tables.yaml")
    rm.build_markdown(res, {}, str(out), str(tmp_path))
    head = out.read_text().split("\n## ", 1)[0]
    assert "| commit | `cdb1e2a` |" in head and "today:" not in head
