"""The content hash of a gait file or library: root attribute ``content_sha256``.

The sha256 of every stored object (groups, datasets and their attributes, in name order; the
attribute itself excluded), written by THE writer (:mod:`gaitopt.gaits.writer`,
:mod:`gaitopt.libbuild.assembly`) as the last step of a file's atomic write and checked by
``gaitopt verify`` and ``gaitopt solve --library`` (:func:`check_content`).  It catches every
edit, also of what the derived-data checks of :mod:`gaitopt.verify_derived` cannot tie to the
trajectories (cell attributes such as the metrics, solver options, primal-dual points).  A file
without it (written before it existed, e.g. the bundled ``robots/humanoid23/library.h5``) is
accepted as legacy; ``gaitopt verify --seal FILE`` adds it, only after every check passes
(:func:`seal_file`, atomic).  Hashing the 18 MB bundled library takes ~2 s, so
:meth:`gaitopt.gaits.library.GaitLibrary.open` (opened by every RL environment) does not run it;
a long-running reader may call :func:`check_content` once.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from typing import Any

import h5py
import numpy as np

from gaitopt.atomic import atomic_path
from gaitopt.integrity import IntegrityError

__all__ = ["CONTENT_HASH", "content_hash", "seal_open_file", "stored_hash", "check_content", "seal_file"]

#: The root attribute holding the hash.
CONTENT_HASH = "content_sha256"


def _value_bytes(v: Any) -> bytes:
    a = np.asarray(v)
    if a.dtype.kind in "OSU":  # text (h5py gives bytes or str)
        items = [x.decode() if isinstance(x, bytes) else str(x) for x in a.reshape(-1).tolist()]
        return b"s" + json.dumps([list(a.shape), items]).encode()
    return a.dtype.str.encode() + json.dumps(list(a.shape)).encode() + np.ascontiguousarray(a).tobytes()


def _update(h, obj: h5py.Group | h5py.Dataset, path: str) -> None:
    for k in sorted(obj.attrs):
        if path == "/" and k == CONTENT_HASH:
            continue
        h.update(f"@{path}:{k}=".encode())
        h.update(_value_bytes(obj.attrs[k]))
    if isinstance(obj, h5py.Dataset):
        h.update(f"#{path}=".encode())
        h.update(_value_bytes(obj[()]))
        return
    for k in sorted(obj):
        _update(h, obj[k], path.rstrip("/") + "/" + k)


def content_hash(f: h5py.File) -> str:
    """The sha256 (hex) of an open file's content, without its own attribute."""
    h = hashlib.sha256()
    _update(h, f, "/")
    return h.hexdigest()


def seal_open_file(f: h5py.File) -> str:
    """Store the hash of a file open for writing (the writer's last step); returns it."""
    digest = content_hash(f)
    f.attrs[CONTENT_HASH] = digest
    return digest


def stored_hash(f: h5py.File) -> str | None:
    v = f.attrs.get(CONTENT_HASH)
    return (v.decode() if isinstance(v, bytes) else str(v)) if v is not None else None


def check_content(path: str | os.PathLike) -> bool:
    """True if the file carries its hash and it matches, False for a legacy (hashless) file.

    Raises:
        IntegrityError: the content does not match the stored hash, or the file is unreadable.
    """
    path = os.fspath(path)
    try:
        with h5py.File(path, "r") as f:
            want = stored_hash(f)
            if want is None:
                return False
            have = content_hash(f)
    except OSError as e:
        raise IntegrityError(f"{path}: unreadable ({' '.join(str(e).split())})") from None
    if have != want:
        raise IntegrityError(f"{path}: content does not match its {CONTENT_HASH} (edited or corrupted)")
    return True


def seal_file(path: str | os.PathLike) -> str:
    """Add the content hash to an existing file, atomically (a sealed copy replaces it).
    The caller checks the file first (``gaitopt verify --seal``)."""
    path = os.fspath(path)
    with atomic_path(path) as tmp:
        shutil.copyfile(path, tmp)
        with h5py.File(tmp, "r+") as f:
            digest = seal_open_file(f)
    return digest
