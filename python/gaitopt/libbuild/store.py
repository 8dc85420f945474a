"""The resumable cell store ``<output>.cells/``: manifest, lock, stored cell files.

Every finished cell is written atomically to ``<name>.h5`` (a gait file) or
``<name>.failed.json``; ``manifest.json`` pins the robot hash and the solver options; a
lock (:func:`gaitopt.locks.output_lock`, ``<store>/.lock``) keeps two builds off one store.
"""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path
from typing import Any, Mapping

import h5py

from gaitopt.atomic import atomic_path
from gaitopt.gaits.content import check_content
from gaitopt.gaits.schema import CELL
from gaitopt.locks import LOCK_NAME, LockError, output_lock

__all__ = [
    "MANIFEST",
    "LOCK",
    "BUILD_VERSION",
    "BuildError",
    "store_dir",
    "locked",
    "manifest",
    "prepare_store",
    "clean_temps",
    "valid_cell_file",
    "write_json_atomic",
]

MANIFEST = "manifest.json"
LOCK = LOCK_NAME  #: the lock file in the store, ``.lock`` (gaitopt.locks)
BUILD_VERSION = 1


class BuildError(ValueError):
    """Unusable build setup (options differ from the store's, store locked, ...); one line."""


def write_json_atomic(path: Path, obj: Any) -> None:
    with atomic_path(path) as tmp, open(tmp, "w") as f:
        json.dump(obj, f, indent=1, sort_keys=True)


def store_dir(output: str | os.PathLike) -> Path:
    return Path(os.fspath(output) + ".cells")


@contextlib.contextmanager
def locked(store: Path):
    """Hold the cell store's lock (:func:`gaitopt.locks.output_lock` on ``<store>/.lock``) for
    the block: a second build of the same store is refused with :class:`BuildError` naming the
    holder (pid, host, command, since); the lock of a build that died is taken over with a
    message."""
    try:
        with output_lock(store, "the library cell store"):
            yield
    except LockError as e:
        raise BuildError(str(e)) from None


def manifest(spec, opts_dict: Mapping, step_time: float, num_samples: int) -> dict:
    return {
        "format": "gaitopt-library-cells",
        "version": BUILD_VERSION,
        "robot_name": spec.name,
        "robot_hash": spec.model_hash,
        "options": {k: opts_dict[k] for k in sorted(opts_dict)},
        "step_time": step_time,
        "num_samples": num_samples,
    }


def prepare_store(output: str | os.PathLike, spec, opts_dict: Mapping, step_time: float, num_samples: int) -> Path:
    """The cell store of ``output``, created or checked against its manifest (BuildError)."""
    store = store_dir(output)
    out_dir = store.parent
    if not out_dir.is_dir():
        raise BuildError(f"output directory {out_dir} does not exist")
    if store.exists() and not store.is_dir():
        raise BuildError(f"the cell store {store} exists and is not a directory; use another --output or remove it")
    try:
        store.mkdir(exist_ok=True)
    except OSError as e:
        raise BuildError(f"cannot create the cell store {store}: {e.strerror or e}") from None
    want = json.loads(json.dumps(manifest(spec, opts_dict, step_time, num_samples), default=str))
    mpath = store / MANIFEST
    if mpath.exists():
        try:
            have = json.loads(mpath.read_text())
        except (OSError, ValueError):
            raise BuildError(f"{mpath} is unreadable; remove the cell store {store} to start afresh") from None
        if have != want:
            diff = sorted(
                k
                for k in set(have.get("options", {})) | set(want["options"])
                if have.get("options", {}).get(k) != want["options"].get(k)
            )
            what = (
                "for another robot model"
                if have.get("robot_hash") != want["robot_hash"]
                else f"with other solver options ({', '.join(diff)} differ)"
                if diff
                else "with other build settings"
            )
            raise BuildError(f"the cell store {store} was made {what}; use another --output or remove the store")
    else:
        write_json_atomic(mpath, want)
    return store


def clean_temps(store: Path) -> int:
    n = 0
    for p in store.iterdir():
        if p.name.endswith(".tmp") or ".tmp." in p.name:
            with contextlib.suppress(OSError):
                p.unlink()
                n += 1
    return n


def valid_cell_file(path: Path) -> bool:
    """True for a readable, valid store cell whose content matches its hash (a hashless
    cell of an older build is accepted); anything else is solved again."""
    try:
        with h5py.File(path, "r") as f:
            ok = bool(f[CELL].attrs.get("valid", False)) and "reference/q" in f
        return ok and (check_content(path) or True)
    except Exception:  # unreadable, or IntegrityError: edited / corrupted
        return False
