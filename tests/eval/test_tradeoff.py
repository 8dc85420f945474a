"""eval.tradeoff: the imitation-weight trade-off table and figure from a benchmark's results."""

import glob
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from eval import EvalError
from eval.tradeoff import main, markdown, tradeoff_rows

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
#: the newest committed full benchmark (benchmarks/results/eval_benchmark_<date>.json.gz; docs/results.md's)
COMMITTED = max(glob.glob(os.path.join(REPO, "benchmarks", "results", "eval_benchmark_*.json.gz")), default=None)


def _walk(ctrl, vx, c_et, ref, rms, fell=False):
    nat = {"ref_rmse": ref, "hip_rms": rms[0], "knee_rms": rms[1], "ankle_rms": rms[2]}
    return {
        "experiment": "walk",
        "controller": ctrl,
        "params": {"vx": vx},
        "result": {"fell": fell, "C_et": c_et, "naturalness": nat},
    }


def _results(policies):
    ctrls = list(policies) + ["qp"]
    push = {
        c: {k: {"n": 100, "rate": r, "wilson95": [r - 0.05, r + 0.05]} for k in ("linear", "angular", "both")}
        for c, r in zip(ctrls, (0.9, 0.6, 0.2))
    }
    trials = []
    for c, base in zip(ctrls, (1.0, 2.0, 3.0)):
        trials += [_walk(c, 0.5, 0.3 * base + 0.01 * i, 0.1 * base, (base, 2 * base, 3 * base + i)) for i in range(3)]
        trials.append(_walk(c, 0.25, 9.0, 9.0, (9, 9, 9)))  # another speed: not counted
        trials.append(_walk(c, 0.5, 9.0, 9.0, (9, 9, 9), fell=True))  # a fall: not counted
    return {
        "meta": {
            "controllers": ctrls,
            "labels": {c: c.split(":")[-1] for c in ctrls},
            "policies": {c: {"reward_weights": w} for c, w in policies.items()},
        },
        "summary": {"push": push},
        "paper": {},
        "trials": trials,
    }


def test_rows_measures_and_order():
    res = _results({"policy:b": {"imitation_joints": 5.0}, "policy:a": {"imitation_joints": 0.0}})
    rows = tradeoff_rows(res, "imitation_joints")
    assert [r["controller"] for r in rows] == ["policy:a", "policy:b", "qp"]  # by weight, then the others
    assert [r["weight"] for r in rows] == [0.0, 5.0, None]
    a = rows[0]  # "policy:a" is the second controller: base 2
    assert a["push_both"]["value"] == pytest.approx(0.6)
    assert a["C_et"]["value"] == pytest.approx(
        0.61
    )  # mean of 0.60, 0.61, 0.62: the 0.25 m/s walk and the fall left out
    assert a["ref_rmse"]["value"] == pytest.approx(0.2)
    # mean over hip, knee, ankle (2, 4, 6 + i) -> 4 + i / 3, averaged over i = 0, 1, 2
    assert a["human_rms"]["value"] == pytest.approx(np.mean([(2 + 4 + 6 + i) / 3 for i in range(3)]))
    assert a["human_rms"]["ci"] is not None and a["human_rms"]["n"] == 3
    assert a["walks"] == (4, 5)  # every speed counted, the fall not kept
    md = markdown(rows, "imitation_joints")
    assert md.count("\n") == 2 + 3 and "(not a policy)" in md and "| 5 | b |" in md
    assert all(line.rstrip().endswith("| 4/5 |") for line in md.splitlines()[2:])


def test_term_missing_and_no_policies_are_errors():
    with pytest.raises(EvalError, match="no reward term 'imitation_feet'"):
        tradeoff_rows(_results({"policy:a": {"imitation_joints": 1.0}}), "imitation_feet")
    res = _results({})
    with pytest.raises(EvalError, match="no policies"):
        tradeoff_rows(res, "imitation_joints")


def test_weights_from_policy_json_when_results_lack_them(tmp_path):
    pdir = tmp_path / "p"
    pdir.mkdir()
    (pdir / "policy.json").write_text(json.dumps({"reward_weights": {"imitation_joints": 2.5}}))
    res = _results({f"policy:{pdir}": {}})
    del res["meta"]["policies"]
    assert tradeoff_rows(res, "imitation_joints")[0]["weight"] == 2.5
    res["meta"]["controllers"][0] = "policy:" + str(tmp_path / "gone")
    res["meta"]["labels"] = {c: c for c in res["meta"]["controllers"]}
    res["summary"]["push"] = {}
    with pytest.raises(EvalError, match="does not record its reward weights"):
        tradeoff_rows(res, "imitation_joints")


def test_committed_run_of_the_shipped_policies():
    """The shipped gait2 (imitation 5) and gait3 (none) against the summary of the same run."""
    from eval.report import load_results

    assert COMMITTED, "no benchmarks/results/eval_benchmark_*.json.gz committed"

    old = os.getcwd()
    os.chdir(REPO)  # the run names its policies by repository-relative paths
    try:
        res = load_results(COMMITTED)
        rows = tradeoff_rows(res, "imitation_joints")
    finally:
        os.chdir(old)
    by = {r["label"]: r for r in rows}
    assert by["gait3"]["weight"] == 0.0 and by["gait2"]["weight"] == 5.0 and by["qp"]["weight"] is None
    for r in rows:
        s = res["summary"]["push"][r["controller"]]["both"]
        assert r["push_both"]["value"] == pytest.approx(s["rate"])
    # gait2 imitates the library: closer to it than gait3 (docs/results.md)
    assert by["gait2"]["ref_rmse"]["value"] < by["gait3"]["ref_rmse"]["value"]


def test_cli_writes_figure_and_table(tmp_path):
    res = _results({"policy:a": {"imitation_joints": 0.0}, "policy:b": {"imitation_joints": 5.0}})
    path = tmp_path / "results.json"
    path.write_text(json.dumps(res))
    out = tmp_path / "fig" / "tradeoff"
    assert main([str(path), "--out", str(out)]) == 0
    png = (out.parent / "tradeoff.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    assert (out.parent / "tradeoff.md").read_text().startswith("| imitation_joints |")
    r = subprocess.run(
        [sys.executable, "-m", "eval.tradeoff", str(tmp_path / "nope.json"), "--out", str(out)],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "no such file" in r.stderr
