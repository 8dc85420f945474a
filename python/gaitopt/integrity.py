"""Content hashes of the artifacts the toolkit writes, checked by every reader.

Two forms:

* **A sealed JSON document** (run config, status, journal header, results): the object is
  written with a top-level ``"sha256"`` key holding the hash of the canonical JSON of the rest
  (:func:`seal`, :func:`write_sealed_json`); :func:`read_sealed_json` recomputes it and refuses
  a mismatch.  A document without the key is refused too, unless the reader allows unsealed
  (older) files with ``require=False``.
* **A file whose hash another file records** (an exported policy's ``actor.pt``, ``policy.ts``,
  ``policy.onnx`` in ``policy.json``): :func:`check_file` compares.

Every refusal is an :class:`IntegrityError` whose one-line message names the file.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

from gaitopt.atomic import atomic_path

__all__ = [
    "HASH_KEY",
    "IntegrityError",
    "sha256_bytes",
    "sha256_file",
    "canonical_json",
    "seal",
    "unseal",
    "write_sealed_json",
    "read_sealed_json",
    "check_file",
]

#: The key of a sealed JSON document's own hash.
HASH_KEY = "sha256"


class IntegrityError(ValueError):
    """An artifact is corrupt, truncated, foreign or tampered with (one line, naming the file)."""


def sha256_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def sha256_file(path: str | os.PathLike) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def canonical_json(obj: Any) -> bytes:
    """The bytes that are hashed: sorted keys, no spaces, UTF-8, NaN refused."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False).encode("utf-8")


def seal(obj: dict) -> dict:
    """A copy of ``obj`` with ``"sha256"`` = the hash of its canonical JSON (without that key)."""
    body = {k: v for k, v in obj.items() if k != HASH_KEY}
    body = json.loads(canonical_json(body))  # the stored form (tuples -> lists, ...)
    return {**body, HASH_KEY: sha256_bytes(canonical_json(body))}


def unseal(obj: Any, source: str | os.PathLike, *, require: bool = True) -> dict:
    """Check a sealed document read from ``source``; return it without its hash key."""
    if not isinstance(obj, dict):
        raise IntegrityError(f"{os.fspath(source)}: not a JSON object")
    if HASH_KEY not in obj:
        if require:
            raise IntegrityError(
                f"{os.fspath(source)}: no content hash ('{HASH_KEY}'); "
                "it was not written by this toolkit or is from an older version"
            )
        return obj
    body = {k: v for k, v in obj.items() if k != HASH_KEY}
    if sha256_bytes(canonical_json(body)) != obj[HASH_KEY]:
        raise IntegrityError(f"{os.fspath(source)}: content does not match its hash (edited or corrupted)")
    return body


def write_sealed_json(path: str | os.PathLike, obj: dict, indent: int | None = 1) -> None:
    """Write ``seal(obj)`` atomically (temporary file, then rename)."""
    sealed = seal(obj)
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8") as f:
        json.dump(sealed, f, indent=indent, sort_keys=True, ensure_ascii=False)
        f.write("\n")


def read_sealed_json(path: str | os.PathLike, *, require: bool = True) -> dict:
    """Read and check a sealed JSON document (IntegrityError: unreadable, not JSON, hash mismatch)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise IntegrityError(f"{os.fspath(path)}: missing") from None
    except (OSError, UnicodeDecodeError) as e:
        raise IntegrityError(f"{os.fspath(path)}: unreadable ({e.__class__.__name__})") from None
    try:
        obj = json.loads(text)
    except ValueError:
        raise IntegrityError(f"{os.fspath(path)}: not valid JSON (truncated or corrupted)") from None
    return unseal(obj, path, require=require)


def check_file(path: str | os.PathLike, expected: str, recorded_in: str | os.PathLike) -> None:
    """Refuse ``path`` unless its sha256 equals ``expected`` (as recorded in ``recorded_in``)."""
    p = Path(path)
    if not p.is_file():
        raise IntegrityError(f"{p}: missing (listed in {os.fspath(recorded_in)})")
    if sha256_file(p) != expected:
        raise IntegrityError(f"{p}: sha256 differs from the one in {os.fspath(recorded_in)} (corrupted or replaced)")
