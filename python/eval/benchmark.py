"""The benchmark command line: every experiment for every controller, then the report.

    python -m eval.benchmark --policy runs/gait1 runs/gait2 runs/gait3 --out report/
    python -m eval.benchmark --controller stand --quick --out report/

Writes ``OUT/results.json`` (configuration, seeds, the command line, the paper's
numbers, the summaries and every trial's result), ``OUT/index.html``
(self-contained), ``OUT/results.md`` (the paper next to ours, ``--results-md PATH``
elsewhere: ``--results-md docs/results.md`` puts its images into docs/img/results/),
the figures, GIFs and ``OUT/rating.html``.  ``python -m eval.report OUT/results.json``
rebuilds the reports without re-running trials.  Every finished trial is recorded in
``OUT/trials.jsonl`` as it finishes (one sealed line each): a killed run continues with the
same command plus ``--resume`` (only the trials not recorded are run; the journal is removed
once results.json and the reports are written).  One benchmark per folder: it is locked while
a run writes it (gaitopt.locks), a fresh run never writes over an earlier run's files, and
``--force`` replaces them (the old run's files are removed first).  ``--reuse
OLD/results.json`` takes the trials an earlier run already made (matched by what decides them:
experiment, parameters, seed, the policy files' hashes, library, robot, backend), so adding a
controller to a finished run costs only its own
trials.  Bad input: a one-line error on stderr and exit status 2.
"""

from __future__ import annotations

import json
import os
import shlex
import sys
import time

from eval import EvalError
from eval.benchmark_folder import JOURNAL, RESULTS, SYNTHETIC, check_files, check_out, inspect, refusal, remove_stale
from gaitopt.cliargs import Parser, add_jobs, add_out
from gaitopt.gaits.library import bundled_library, file_sha256, recorded_library
from gaitopt.provenance import git_commit, machine
from rl.rundir import policy_dir_of

EXPS = ("velocity_step", "tracking", "yaw", "push", "walk", "video")


def parse_args(argv):
    ap = Parser(prog="python -m eval.benchmark", description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", nargs="*", default=[], help="exported policy directories")
    ap.add_argument(
        "--controller",
        nargs="*",
        default=[],
        choices=["stand", "qp", "step"],
        help="built-in controllers: stand, qp (the library's gait on a clock), step (the library's gait "
        "with step-placement feedback, eval.controllers.step)",
    )
    add_out(ap, "report directory", required=True)
    ap.add_argument("--quick", action="store_true", help="reduced trial counts")
    add_jobs(ap, "worker processes", default=max(1, os.cpu_count() or 2))
    ap.add_argument("--seed", type=int, default=0, help="random seed of the trials")
    ap.add_argument("--library", default=None, help="gait library (QP reference, naturalness; default: the policies')")
    ap.add_argument("--robot", default=None, help="robot directory (default robots/humanoid23)")
    ap.add_argument(
        "--runtime",
        dest="backend",
        default="weights",
        choices=["weights", "torchscript", "onnx"],
        help="how a policy runs: its weights in torch, its TorchScript or its ONNX file",
    )
    ap.add_argument("--push-trials", type=int, default=None, help="trials per push test (default 300; quick 10)")
    ap.add_argument(
        "--experiments", nargs="+", default=list(EXPS), metavar="EXP", help=f"experiments to run, from {' '.join(EXPS)}"
    )
    ap.add_argument("--ratings", nargs="*", default=[], help="rating CSVs from rating.html")
    ap.add_argument(
        "--results-md",
        default=None,
        metavar="PATH",
        help="the markdown report (default OUT/results.md, images beside it; elsewhere images go to "
        "DIR(PATH)/img/results)",
    )
    ap.add_argument(
        "--resume",
        action="store_true",
        help="continue the killed run in OUT (its trials.jsonl), running only the trials it lacks; "
        "a finished OUT of this plan is left as it is",
    )
    ap.add_argument(
        "--force",
        action="store_true",
        help="run over the finished or unfinished benchmark in OUT (its files are removed first; with "
        "--resume, a journal of this plan is still continued)",
    )
    ap.add_argument(
        "--reuse",
        nargs="+",
        default=[],
        metavar="RESULTS_JSON",
        help="earlier runs' results.json(.gz): this plan's trials found there (same experiment, parameters, "
        "seed, policy files, library, robot and backend) are taken from them instead of being run",
    )
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = ap.parse_args(argv)
    a.command = shlex.join(["python", "-m", "eval.benchmark", *(sys.argv[1:] if argv is None else argv)])
    return a


def _validate(a, synthetic_dir: str):
    from eval.controllers import controller_label, make_controller
    from gaitopt.robot import RobotError, load_robot

    try:
        robot = load_robot(a.robot)
    except RobotError as exc:
        raise EvalError(f"robot: {exc}") from None
    # a training run folder (rl.train --out) holds its exported policy in policy/ (rl.rundir.RunDir.policy)
    a.policy = [policy_dir_of(p) for p in a.policy]
    specs = list(a.controller) + [f"policy:{p}" for p in a.policy]
    if not specs:
        raise EvalError("nothing to run: give --policy DIR... and/or --controller stand|qp|step")
    exps = [e.strip() for item in a.experiments for e in item.split(",") if e.strip()]
    bad = [e for e in exps if e not in EXPS]
    if bad:
        raise EvalError(f"unknown experiment(s) {bad}; choose from {','.join(EXPS)}")
    if a.jobs < 1:
        raise EvalError("--jobs must be >= 1")
    for p in a.policy:
        if not os.path.isdir(p):
            raise EvalError(f"--policy {p!r}: not a directory")
    for r in a.reuse:
        if not os.path.isfile(r):
            raise EvalError(f"--reuse {r!r}: no such file")
    for r in a.ratings:
        if not os.path.isfile(r):
            raise EvalError(f"--ratings {r!r}: no such file")
    library = a.library
    if library is not None and not os.path.isfile(library):
        raise EvalError(f"--library {library!r}: no such file")
    if library is None:  # the policies' library, if they name one that exists
        from eval.controllers.policy import read_metadata

        for p in a.policy:
            lp = recorded_library(read_metadata(p).get("library"), a.robot)
            if lp:
                library = lp
                break
    if library is None and {"qp", "step"} & set(a.controller):  # else the robot's own library
        library = bundled_library(robot.robot_dir)
    synthetic = False
    if library is None and {"qp", "step"} & set(a.controller):
        from gaitopt.gaits.synthetic import write_synthetic_library

        library = os.path.join(synthetic_dir, SYNTHETIC)
        if not (a.resume and os.path.isfile(library)):  # a resumed run keeps the library of its trials
            write_synthetic_library(
                library,
                robot.joint_names,
                robot.standing_q,
                robot_name=robot.name,
                robot_hash=robot.model_hash,
                base_height=float(robot.standing_base_height),
                grid_vx=tuple(x / 10 for x in range(-10, 11, 5)),
                grid_vy=(-0.4, 0.0, 0.4),
            )
        print(
            f"note: no gait library given; the model-based controllers track a SYNTHETIC library ({library})",
            file=sys.stderr,
        )
    if library is not None:
        from gaitopt.gaits.library import GaitLibrary, LibraryError

        try:
            synthetic = bool(GaitLibrary.open(library).synthetic)
        except (LibraryError, OSError) as exc:
            raise EvalError(f"gait library {library!r}: {exc}") from None
    for s in specs:  # build each once here so that a bad input fails before any trial
        make_controller(s, robot, library=library, backend=a.backend)
    labels = {s: controller_label(s) for s in specs}
    if len(set(labels.values())) != len(labels):
        labels = {s: s.replace("policy:", "") for s in specs}
    return robot, specs, exps, library, synthetic, labels


def run(a) -> dict | None:
    """Run the benchmark for parsed args; returns the results dict (also written to OUT), or None
    when ``--resume`` finds OUT finished with this plan (nothing is changed)."""
    from gaitopt.locks import LockError, output_lock

    check_out(a.out, getattr(a, "results_md", None))
    os.makedirs(a.out, exist_ok=True)
    try:
        with output_lock(a.out, "benchmark folder"):  # one benchmark per folder; a dead holder's lock is taken over
            try:
                return _run(a)
            except EvalError as exc:  # a refusal releases the lock cleanly (the next run finds no stale holder)
                refused = exc
    except LockError as exc:
        raise EvalError(str(exc)) from None
    raise refused


def _make_trials(a, robot, specs, exps, library, labels) -> tuple[list[dict], dict, dict | None]:
    """The plan: every trial of every experiment for every controller; its config and push reference."""
    from eval.experiments import push, result_version
    from eval.experiments.locomotion import Tracking, VelocityStep, Walk, YawRate

    cfg = {
        "quick": a.quick,
        "seed": a.seed,
        "robot_dir": a.robot,
        "library": library,
        "backend": a.backend,
        "push_trials": a.push_trials if a.push_trials is not None else (10 if a.quick else 300),
    }
    trials: list[dict] = []
    ref = None
    makers = {
        "velocity_step": VelocityStep.make_trials,
        "tracking": Tracking.make_trials,
        "yaw": YawRate.make_trials,
        "walk": Walk.make_trials,
    }
    for e in exps:
        if e == "push":
            ref = push.reference_inertia(robot)
            trials += push.make_trials(specs, cfg, ref, start_id=len(trials))
        elif e == "video":
            for c in specs:
                trials.append(
                    {
                        "id": len(trials),
                        "experiment": "video",
                        "controller": c,
                        "seed": a.seed,
                        "params": {
                            "vx": 0.5,
                            "duration": 3.0 if a.quick else 6.0,
                            "fps": 12,
                            "path": os.path.abspath(os.path.join(a.out, _video_name(labels[c]))),
                        },
                        "robot_dir": a.robot,
                        "library": library,
                        "backend": a.backend,
                    }
                )
        else:
            trials += makers[e](specs, cfg, start_id=len(trials))
    for tr in trials:
        tr["version"] = result_version(tr["experiment"])
    return trials, cfg, ref


def _outputs(a, trials: list[dict]) -> dict[str, str]:
    """{what: path} of every file the run writes (eval.benchmark_folder.check_files)."""
    from eval.results_md import FIGURE_FILES

    out = {name: os.path.join(a.out, name) for name in (RESULTS, JOURNAL, "index.html", "rating.html")}
    out["markdown report"] = getattr(a, "results_md", None) or os.path.join(a.out, "results.md")
    out.update({f"{k} figure": os.path.join(a.out, f) for k, f in FIGURE_FILES.items()})
    for tr in trials:
        if tr["experiment"] == "video":
            out[f"video of {tr['controller']}"] = tr["params"]["path"]
    return out


def _run(a) -> dict | None:
    import tempfile
    from contextlib import ExitStack

    import numpy as np

    from eval.energy import implementation
    from eval.experiments import plan as plans
    from eval.experiments import push
    from eval.experiments.locomotion import Tracking, VelocityStep, Walk, YawRate
    from eval.experiments.runner import JournalError, TrialJournal, _jsonable, run_trials
    from eval.paper import paper_results
    from eval.rating import medians, read_ratings, write_rating_page
    from eval.report import build_html, load_results
    from eval.results_md import build_markdown, default_image_dir, today
    from gaitopt.integrity import write_sealed_json

    t0 = time.time()
    date = today()
    force = bool(getattr(a, "force", False))
    state = inspect(a.out)
    why = None if force else refusal(a.out, state, a.resume)
    if why:
        raise EvalError(why)
    finished = state.results and not state.journal  # --resume of a finished folder changes nothing
    with ExitStack() as stack:
        synthetic_dir = a.out
        if finished and not force and not os.path.isfile(os.path.join(a.out, SYNTHETIC)):
            synthetic_dir = stack.enter_context(tempfile.TemporaryDirectory(prefix="eval-benchmark-"))
        synthetic_file = os.path.join(a.out, SYNTHETIC)
        had_synthetic = os.path.exists(synthetic_file)
        try:
            robot, specs, exps, library, synthetic, labels = _validate(a, synthetic_dir)
            trials, cfg, ref = _make_trials(a, robot, specs, exps, library, labels)
            check_files(_outputs(a, trials))
        except EvalError:  # refused before the work: leave no library of a run that never started
            if not had_synthetic and os.path.isfile(synthetic_file):
                os.remove(synthetic_file)
            raise
        options = {
            "quick": a.quick,
            "seed": a.seed,
            "push_trials": cfg["push_trials"],
            "backend": a.backend,
            "robot": a.robot,
        }
        journal = TrialJournal(
            os.path.join(a.out, JOURNAL), trials, extra=_plan_extra(specs, library), root=a.out, options=options
        )
        if finished and not force:
            old = load_results(os.path.join(a.out, RESULTS)).get("meta", {}).get("plan")
            if old is not None and old.get("fingerprint") != journal.fingerprint:
                raise EvalError(
                    f"{a.out} holds a finished benchmark of another plan "
                    f"({plans.changes(old, journal.plan)}); run this plan over it with --force, "
                    "or use another --out"
                )
            what = (
                f"its {RESULTS} holds all {len(trials)} trials of this plan"
                if old is not None
                else f"its {RESULTS} predates recorded plans and cannot be compared with this one"
            )
            print(
                f"{a.out} is finished: {what}; nothing to resume, nothing changed (--force runs it again)",
                file=sys.stderr,
            )
            return None
    reused, reuse_sources = _reused(a.reuse, trials, journal.extra, robot.model_hash)
    done: dict[int, dict] = {}
    resumed = False
    if a.resume and state.journal:
        try:
            done = journal.load()
            resumed = True
        except JournalError as exc:
            if not force:
                raise EvalError(f"{exc}; discard it with --force, or use another --out") from None
            print(f"note: discarding {journal.path} (--force): {exc}", file=sys.stderr)
        for note in journal.notes:
            print(f"note: {note}", file=sys.stderr)
        if resumed:
            print(f"resuming: {len(done)} of {len(trials)} trials recorded in {journal.path}", file=sys.stderr)
    elif a.resume:
        print(f"nothing to resume in {a.out} (no {JOURNAL} there): running all {len(trials)} trials", file=sys.stderr)
    if force and not resumed:
        keep = {library} if library else set()
        keep |= {str(r["result"]["path"]) for r in reused.values() if r["experiment"] == "video"}
        gone = remove_stale(a.out, keep)
        if gone:
            print(
                f"note: --force: removed {len(gone)} file(s) of the earlier benchmark in {a.out} "
                f"({', '.join(gone[:6])}{', ...' if len(gone) > 6 else ''})",
                file=sys.stderr,
            )
    done = {i: _rebased(r, trials[i]) for i, r in done.items()}
    for i in [
        i
        for i, r in done.items()
        if trials[i]["experiment"] == "video" and not os.path.isfile(str((r.get("result") or {}).get("path")))
    ]:
        print(
            f"note: {trials[i]['params']['path']}: the video recorded in {journal.path} is missing; it is made again",
            file=sys.stderr,
        )
        del done[i]
    if a.reuse:
        print(
            f"reusing: {len(reused)} of {len(trials)} trials from "
            + ", ".join(f"{s['path']} ({s['trials']})" for s in reuse_sources),
            file=sys.stderr,
        )
    n_resumed = len(done)
    done = {**reused, **done}
    journal.open(commit=git_commit())
    try:
        results = run_trials(
            trials, jobs=a.jobs, progress=not a.no_progress, desc="benchmark", journal=journal, done=done
        )
    finally:
        journal.close()
    errors = [r for r in results if "error" in r]
    for r in errors[:5]:
        print(f"warning: trial {r['id']} ({r['experiment']}, {r['controller']}) failed: {r['error']}", file=sys.stderr)
    summary: dict = {}
    figures: dict = {}
    if "velocity_step" in exps:
        summary["velocity_step"] = VelocityStep.analyze(results)
        figures["velocity_step"] = VelocityStep.plot(results, labels, os.path.join(a.out, "velocity_step.png"))
    if "tracking" in exps:
        summary["tracking"] = Tracking.analyze(results)
    if "yaw" in exps:
        summary["yaw"] = YawRate.analyze(results)
    if "push" in exps:
        summary["push"] = push.analyze(results)
        summary["push_reference"] = ref
        figures["push"] = push.plot(results, summary["push"], labels, os.path.join(a.out, "push.png"))
    if "walk" in exps:
        summary["walk"] = Walk.analyze(results)
        figures["walk"] = Walk.plot(summary["walk"], labels, os.path.join(a.out, "cot_speed.png"))
    vids = {
        r["controller"]: r["result"]["path"]
        for r in results
        if r["experiment"] == "video" and "result" in r and r["result"]["frames"]
    }
    figures["videos"] = vids
    if vids:
        figures["rating"] = write_rating_page(
            os.path.join(a.out, "rating.html"), {labels[c]: p for c, p in vids.items()}
        )
    paper, src = paper_results()
    from eval.controllers.policy import read_metadata

    policies = {}
    for c in specs:  # what each policy was trained with (eval.tradeoff reads the swept weight here)
        if c.startswith("policy:"):
            md = read_metadata(c[len("policy:") :])
            policies[c] = {k: md.get(k) for k in ("preset", "iterations", "reward_weights", "preset_weights")}
    res = {
        "meta": {
            "controllers": specs,
            "labels": labels,
            "quick": a.quick,
            "seed": a.seed,
            "jobs": a.jobs,
            "experiments": exps,
            "config": cfg,
            "n_trials": len(trials),
            "errors": len(errors),
            "wall_s": journal.previous_wall_s + time.time() - t0,
            "resumed_trials": n_resumed,
            "reused_trials": len(reused),
            "reused_from": reuse_sources,
            "sittings": journal.sittings,
            "paper_source": src,
            "robot": robot.name,
            "robot_hash": robot.model_hash,
            "library": library,
            "library_synthetic": synthetic,
            "cot_impl": implementation(),
            "physics_hz": 1.0 / robot.timestep,
            "numpy": np.__version__,
            "command": getattr(a, "command", None),
            "date": date,
            "commit": git_commit(),
            "machine": machine(),
            "library_sha256": file_sha256(library) if library and os.path.isfile(library) else None,
            "policies": policies,
            "plan_extra": journal.extra,
            "plan": journal.plan,
        },
        "paper": paper,
        "summary": summary,
        "ratings": medians(read_ratings(a.ratings)) if a.ratings else None,
        "trials": results,
    }
    res["meta"]["wall_s"] = journal.previous_wall_s + time.time() - t0
    res = json.loads(json.dumps(_jsonable(res), allow_nan=False, default=lambda o: None))  # NaN -> null, numpy
    write_sealed_json(os.path.join(a.out, RESULTS), res)  # with its content hash, checked by every reader
    build_html(res, figures, os.path.join(a.out, "index.html"))
    md = getattr(a, "results_md", None) or os.path.join(a.out, "results.md")
    build_markdown(res, figures, md, default_image_dir(md, a.out))
    a.results_md = md
    os.remove(journal.path)  # last: a run killed before this point is resumed (and its reports rebuilt)
    return res


def _plan_extra(specs: list[str], library: str | None) -> dict:
    """What a resumed run must share with the killed one besides its trials: each policy's
    policy.json (it names the SHA-256 of every policy file) and the library's SHA-256."""
    out: dict = {"library": file_sha256(library) if library and os.path.isfile(library) else None}
    for c in specs:
        if c.startswith("policy:"):
            out[c] = file_sha256(os.path.join(c[len("policy:") :], "policy.json"))
    return out


def _identities(spec: str, extra: dict) -> list:
    """What identifies a controller's trials for ``--reuse``: a built-in controller's name; for a
    policy the SHA-256 of its ``policy.json`` and of the ``policy.json`` files it ``supersedes``
    (earlier versions of the same policy that ``python -m rl.policy_meta`` rewrote without changing
    its files or behaviour, e.g. when it added the clock table)."""
    if not spec.startswith("policy:"):
        return [spec]
    from rl.policy import read_policy_json

    out = [extra.get(spec)]
    try:
        out += [h for h in read_policy_json(spec[len("policy:") :]).get("supersedes", []) if isinstance(h, str)]
    except Exception:  # a policy that does not load is refused before the trials run
        pass
    return out


def _reused(paths: list[str], trials: list[dict], extra: dict, robot_hash: str) -> tuple[dict[int, dict], list[dict]]:
    """The trials of this plan that earlier runs' results.json hold (``--reuse``), matched by
    :func:`eval.experiments.runner.trial_key`: {trial id: its result, renumbered}, and per source
    {"path", "commit", "date", "trials": how many it gave}.  A video is taken only if its GIF exists."""
    from eval.experiments.runner import trial_key
    from eval.report import load_results

    def ident(spec: str, ex: dict):
        return ex.get(spec) if spec.startswith("policy:") else spec

    idents = {c: _identities(c, extra) for c in {tr["controller"] for tr in trials}}
    want: dict[str, list[dict]] = {}
    for tr in trials:
        for cid in idents[tr["controller"]]:
            want.setdefault(trial_key(tr, cid, extra.get("library"), robot_hash), []).append(tr)
    done: dict[int, dict] = {}
    sources: list[dict] = []
    for p in paths:
        res = load_results(p)
        meta = res["meta"]
        ex = meta.get("plan_extra")
        if not isinstance(ex, dict):
            raise EvalError(
                f"--reuse {p!r}: the run did not record its policies' and library's hashes, so its "
                "trials cannot be matched"
            )
        backend = (meta.get("config") or {}).get("backend")
        n = 0
        for r in res.get("trials") or []:
            if not isinstance(r, dict) or "result" not in r or "error" in r:
                continue
            cid = ident(str(r.get("controller")), ex)
            if cid is None:
                continue
            key = trial_key({**r, "backend": backend}, cid, ex.get("library"), meta.get("robot_hash"))
            for tr in want.get(key, []):
                if tr["id"] in done:
                    continue
                if tr["experiment"] == "video" and not os.path.isfile(str((r["result"] or {}).get("path"))):
                    continue
                done[tr["id"]] = {**r, "id": tr["id"], "controller": tr["controller"], "reused_from": len(sources)}
                n += 1
        sources.append({"path": p, "commit": meta.get("commit"), "date": meta.get("date"), "trials": n})
    return done, sources


def _video_name(label: str) -> str:
    return "video_" + _file_part(label) + ".gif"


def _rebased(r: dict, trial: dict) -> dict:
    """A journal's record of a video made in the folder before it was moved: its GIF where it lies now."""
    if trial["experiment"] != "video" or not isinstance(r.get("result"), dict):
        return r
    old, new = str(r["result"].get("path")), trial["params"]["path"]
    if old != new and os.path.basename(old) == os.path.basename(new) and os.path.isfile(new):
        return {**r, "params": trial["params"], "result": {**r["result"], "path": new}}
    return r


def _file_part(label: str) -> str:
    """A label as one file-name component (path separators and odd characters -> '_')."""
    return "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in label).strip("._") or "controller"


def main(argv=None) -> int:
    try:
        a = parse_args(argv)
    except SystemExit as exc:  # argparse already printed its one-line usage error
        return 2 if exc.code else 0
    try:
        res = run(a)
    except EvalError as exc:
        print(
            f"python -m eval.benchmark: error: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}",
            file=sys.stderr,
        )
        return 2
    if res is None:  # --resume of a finished folder: nothing to do
        return 0
    m = res["meta"]
    print(
        f"wrote {os.path.join(a.out, 'index.html')}, {a.results_md} and results.json: {m['n_trials']} trials "
        f"({m['errors']} failed) in {m['wall_s']:.0f} s"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
