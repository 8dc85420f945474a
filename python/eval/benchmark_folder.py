"""The output folder of ``python -m eval.benchmark``: what a run writes there, what an
earlier run left there, and the checks of every output path before any work.

A folder holds at most one benchmark.  :func:`inspect` says what an earlier run left: its
journal (``trials.jsonl``: unfinished), its ``results.json`` (finished; the journal is removed
last, once the reports are written) or only some of its other files.  :func:`remove_stale`
removes those files before a run that replaces them (``--force``), so that no video, figure or
page of the old run stays beside the new ones.
"""

from __future__ import annotations

import fnmatch
import os
from dataclasses import dataclass, field

from eval import EvalError

JOURNAL = "trials.jsonl"  #: the finished trials of a run in progress (eval.experiments.runner.TrialJournal)
RESULTS = "results.json"
SYNTHETIC = "synthetic_library.h5"  #: the library written for the qp controller when none is given
VIDEOS = "video_*.gif"


def fixed_files() -> tuple[str, ...]:
    """The names a run writes in its folder whatever its controllers (videos aside)."""
    from eval.results_md import FIGURE_FILES

    return (RESULTS, JOURNAL, "index.html", "results.md", "rating.html", SYNTHETIC, *FIGURE_FILES.values())


@dataclass
class FolderState:
    journal: bool = False  #: an unfinished run's trials.jsonl
    results: bool = False  #: a results.json
    files: list[str] = field(default_factory=list)  #: every file of a benchmark run found there

    @property
    def clean(self) -> bool:
        return not self.files


def inspect(out: str) -> FolderState:
    """What an earlier benchmark left in ``out`` (an existing folder or none)."""
    if not os.path.isdir(out):
        return FolderState()
    names = set(fixed_files())
    found = sorted(n for n in os.listdir(out) if n in names or fnmatch.fnmatch(n, VIDEOS))
    return FolderState(journal=JOURNAL in found, results=RESULTS in found, files=found)


def _listing(names: list[str], n: int = 4) -> str:
    return ", ".join(names[:n]) + (f" and {len(names) - n} more" if len(names) > n else "")


def refusal(out: str, st: FolderState, resume: bool) -> str | None:
    """Why a run without --force may not start in ``out`` (None: it may): a fresh run never
    writes over an earlier run's files; --resume needs its journal or its results.json."""
    if st.clean:
        return None
    if st.journal:
        return (
            None
            if resume
            else (
                f"{out} holds an unfinished benchmark ({JOURNAL}); continue it with --resume, "
                "discard it and start over with --force, or use another --out"
            )
        )
    if st.results:
        return (
            None
            if resume
            else (
                f"{out} holds a finished benchmark ({RESULTS}); run again over it with --force "
                "(its files are replaced), or use another --out"
            )
        )
    return (
        f"{out} holds files of an earlier benchmark ({_listing(st.files)}) but no {RESULTS} or {JOURNAL}; "
        "replace them with --force, or use another --out"
    )


def check_dir(path: str, what: str) -> None:
    """EvalError unless ``path`` is a writable folder or can be made one."""
    p = os.path.abspath(path)
    probe = p
    while not os.path.exists(probe):
        parent = os.path.dirname(probe)
        if parent == probe:
            break
        probe = parent
    if not os.path.isdir(probe):
        raise EvalError(f"{what} {path!r}: {probe} is a file, not a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise EvalError(f"{what} {path!r}: {probe} is not writable")


def check_out(out: str, results_md: str | None) -> None:
    """The checks of --out and --results-md that need no plan (before the folder is locked)."""
    from eval.results_md import default_image_dir

    if os.path.exists(out) and not os.path.isdir(out):
        raise EvalError(f"--out {out!r}: is a file, not a folder")
    check_dir(out, "--out")
    if results_md:
        if os.path.isdir(results_md):
            raise EvalError(f"--results-md {results_md!r}: is a directory (give the markdown file's path)")
        check_dir(os.path.dirname(os.path.abspath(results_md)), "--results-md")
        check_dir(default_image_dir(results_md, out), "--results-md images")


def check_files(paths: dict[str, str]) -> None:
    """Every output file of the plan ({what: path}): a free name (no folder or other non-file
    there) and one path per output."""
    seen: dict[str, str] = {}
    for what, p in paths.items():
        key = os.path.normcase(os.path.abspath(p))
        if key in seen:
            raise EvalError(f"{what} and {seen[key]} would both be written to {p}")
        seen[key] = what
        if os.path.lexists(p) and not os.path.isfile(p):
            raise EvalError(
                f"{p}: {'is a directory' if os.path.isdir(p) else 'is not a regular file'}; "
                f"the benchmark writes its {what} there"
            )


def remove_stale(out: str, keep: set[str]) -> list[str]:
    """Remove the files of an earlier benchmark in ``out`` (:func:`inspect`), but those in
    ``keep`` (absolute paths: a reused video, the library this run uses); returns the names removed."""
    kept = {os.path.abspath(k) for k in keep}
    gone = []
    names = inspect(out).files  # results.json first: a folder half cleaned never looks finished
    for name in sorted(names, key=lambda n: (n != RESULTS, n != JOURNAL, n)):
        p = os.path.join(out, name)
        if os.path.abspath(p) in kept or not os.path.isfile(p):
            continue
        os.remove(p)
        gone.append(name)
    return gone
