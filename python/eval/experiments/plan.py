"""A benchmark's plan of trials as recorded data: what a resumed run must share with the
killed one, and, when it does not, what changed.

:func:`describe` turns a list of trials (and the extra data the caller names: the policies'
``policy.json`` and the library's SHA-256) into a small JSON-able record, kept in a trial
journal's header and in ``results.json`` (``meta.plan``)::

    {"fingerprint": sha256, "controllers": [...], "experiments": [...], "options": {...},
     "extra": {...}, "trials": [[experiment, controller, seed, digest], ...]}

Paths under the output folder (``root``: a video's GIF, a synthetic library written there)
enter as ``$OUT/<relative path>``, so that a journal moved with its folder still names
the same plan.  :func:`changes` says in one line how two such records differ ("controllers
differ: added runs/gait3, removed qp", "options differ: seed 0 -> 1", the first differing
trial).  The inputs are canonical JSON data (``eval.experiments.runner._canonical``).
"""

from __future__ import annotations

import hashlib
import json
import os

__all__ = ["OUT", "rooted", "fingerprint", "describe", "changes"]

#: how a path under the output folder is written in a plan
OUT = "$OUT"


def rooted(x, root: str | None):
    """``x`` with every string that is an absolute path inside ``root`` as ``$OUT/<relative>``."""
    if root is None:
        return x
    base = os.path.abspath(root)

    def walk(v):
        if isinstance(v, dict):
            return {k: walk(w) for k, w in v.items()}
        if isinstance(v, list):
            return [walk(w) for w in v]
        if isinstance(v, str) and os.path.isabs(v):
            p = os.path.normpath(v)
            if p == base or p.startswith(base + os.sep):
                return OUT + "/" + os.path.relpath(p, base) if p != base else OUT
        return v

    return walk(x)


def fingerprint(trials: list, extra) -> str:
    """The SHA-256 of a plan: its (canonical, rooted) trials and extra data."""
    blob = json.dumps({"trials": trials, "extra": extra}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()


def _digest(trial: dict) -> str:
    return hashlib.sha256(json.dumps(trial, sort_keys=True).encode()).hexdigest()[:16]


def describe(trials: list[dict], extra, options: dict | None = None) -> dict:
    """The record of a plan (module doc); ``trials`` and ``extra`` canonical and rooted."""
    return {
        "fingerprint": fingerprint(trials, extra),
        "controllers": list(dict.fromkeys(str(t.get("controller")) for t in trials)),
        "experiments": list(dict.fromkeys(str(t.get("experiment")) for t in trials)),
        "options": dict(options or {}),
        "extra": extra,
        "trials": [[t.get("experiment"), t.get("controller"), t.get("seed"), _digest(t)] for t in trials],
    }


def _name(spec) -> str:
    s = str(spec)
    return s[len("policy:") :] if s.startswith("policy:") else s


def _added_removed(what: str, old: list, new: list) -> str | None:
    added = [x for x in new if x not in old]
    removed = [x for x in old if x not in new]
    if not added and not removed:
        return None
    parts = ([f"added {', '.join(map(_name, added))}"] if added else []) + (
        [f"removed {', '.join(map(_name, removed))}"] if removed else []
    )
    return f"{what} differ: " + ", ".join(parts)


def _trial(t) -> str:
    return f"{t[0]} of {_name(t[1])}, seed {t[2]}"


def changes(old: dict | None, new: dict) -> str:
    """How plan record ``new`` differs from ``old``, in one line ("" when they are the same plan)."""
    if not isinstance(old, dict):
        return "the recorded plan is missing"
    if old.get("fingerprint") == new.get("fingerprint"):
        return ""
    out = []
    for what, key in (("controllers", "controllers"), ("experiments", "experiments")):
        d = _added_removed(what, list(old.get(key) or []), list(new.get(key) or []))
        if d:
            out.append(d)
    oo, no = old.get("options") or {}, new.get("options") or {}
    opts = [f"{k} {oo.get(k)!r} -> {no.get(k)!r}" for k in sorted(set(oo) | set(no)) if oo.get(k) != no.get(k)]
    if opts:
        out.append("options differ: " + ", ".join(opts))
    oe, ne = old.get("extra") or {}, new.get("extra") or {}
    both = set(old.get("controllers") or []) & set(new.get("controllers") or [])
    files, other = [], []
    for k in sorted(set(oe) | set(ne)):
        if oe.get(k) == ne.get(k) or k == "library":
            continue
        if k in both and str(k).startswith("policy:"):
            files.append(_name(k))
        elif k not in (old.get("controllers") or []) and k not in (new.get("controllers") or []):
            other.append(str(k))
    if files:
        out.append("policy files changed: " + ", ".join(files))
    if oe.get("library") != ne.get("library"):
        out.append("the gait library changed")
    if other:
        out.append("changed: " + ", ".join(other))
    if not out:  # the same controllers, options and files: the trials themselves
        ot, nt = list(old.get("trials") or []), list(new.get("trials") or [])
        if len(ot) != len(nt):
            out.append(f"{len(nt)} trials now, {len(ot)} before")
        for i, (a, b) in enumerate(zip(ot, nt)):
            if list(a) != list(b):
                same = list(a[:3]) == list(b[:3])
                out.append(
                    f"first differing trial: #{i}, {_trial(b)}"
                    + (" (other parameters)" if same else f" (was {_trial(a)})")
                )
                break
    return "; ".join(out) or "the trials' parameters differ"
