"""The checkpoint of a training run: one self-checking file that a later sitting trusts.

A **checkpoint** (``<run>/checkpoints/last.pt``) is one self-checking file::

    GAITOPT-RL-CHECKPOINT\\n          magic line
    <8 bytes, big endian>              length of the header
    <header>                           sealed JSON (gaitopt.integrity.seal): format, version,
                                       payload_bytes, payload_sha256, iteration, wall_s,
                                       config (the rl.config.TrainConfig it was made with, as a dict)
    <payload>                          torch.save of the training state (tensors and numbers only)

:func:`load_checkpoint` checks the header's own hash, the payload's length and sha256 before it
unpickles anything (``weights_only=True``), and refuses a flipped byte, a truncated, empty or
foreign file (an unsealed ``torch.save`` of an older rl.train included) with an
:class:`~gaitopt.integrity.IntegrityError` whose one-line message names the file.
:func:`read_checkpoint_header` checks the same and returns the header only (what rl.sweep needs).

``--resume`` compares the command line with the checkpoint's config (:func:`config_differences`,
used by :meth:`rl.rundir.RunDir.check_resume`).  The run folder's layout is :mod:`rl.rundir`'s.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import struct
from typing import Any

from gaitopt.atomic import atomic_path
from gaitopt.integrity import IntegrityError, canonical_json, seal, sha256_bytes, unseal

__all__ = [
    "FORMAT",
    "VERSION",
    "IDENTITY",
    "save_checkpoint",
    "load_checkpoint",
    "read_checkpoint_header",
    "config_differences",
]

MAGIC = b"GAITOPT-RL-CHECKPOINT\n"
FORMAT = "rl-checkpoint"
VERSION = 1
_LEN = struct.Struct(">Q")


#: fields of the run config that a ``--resume`` may not change (dotted paths into the config dict),
#: with the option that sets each; everything else (weights, learning rate, iterations, threads,
#: device, backend, output folder, ...) may change between sittings.
IDENTITY = {
    "env.rewards.preset": "--preset",
    "recipe": "--recipe",
    "env.num_envs": "--envs",
    "seed": "--seed",
    "env.control.pd_hz": "--pd-hz",
    "env.control.policy_hz": "policy rate",
    "ppo.actor_hidden_dims": "actor network",
    "ppo.critic_hidden_dims": "critic network",
    "ppo.activation": "activation",
    "ppo.symmetry": "--symmetry",
    "env.library": "--library",
    "env.robot_dir": "--robot",  # another gait library / robot model: another run
}


def save_checkpoint(path: str | os.PathLike, state: dict, config: dict, *, iteration: int, wall_s: float) -> None:
    """Write ``state`` (tensors, numbers, strings) with ``config`` as one sealed checkpoint, atomically."""
    import torch

    buf = io.BytesIO()
    torch.save(state, buf)
    payload = buf.getvalue()
    header = canonical_json(
        seal(
            {
                "format": FORMAT,
                "version": VERSION,
                "payload_bytes": len(payload),
                "payload_sha256": sha256_bytes(payload),
                "iteration": int(iteration),
                "wall_s": float(wall_s),
                "config": config,
            }
        )
    )
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        f.write(MAGIC + _LEN.pack(len(header)) + header + payload)
        f.flush()
        os.fsync(f.fileno())


def _read(path: str | os.PathLike, with_payload: bool) -> tuple[dict, bytes | None]:
    p = os.fspath(path)
    try:
        with open(p, "rb") as f:
            head = f.read(len(MAGIC) + _LEN.size)
            if not head:
                raise IntegrityError(f"{p}: empty file (0 bytes), not a checkpoint")
            if not head.startswith(MAGIC):
                if head.startswith(b"PK"):  # torch.save's zip: a checkpoint of rl.train before sealing
                    raise IntegrityError(
                        f"{p}: an unsealed checkpoint of an older rl.train (no content hash); "
                        "it cannot be verified: start a new run"
                    )
                raise IntegrityError(f"{p}: not an rl.train checkpoint")
            if len(head) < len(MAGIC) + _LEN.size:
                raise IntegrityError(f"{p}: truncated checkpoint")
            (n,) = _LEN.unpack(head[len(MAGIC) :])
            raw = f.read(n) if n < (1 << 26) else b""
            if len(raw) != n:
                raise IntegrityError(f"{p}: truncated checkpoint (header incomplete)")
            try:
                obj = json.loads(raw.decode("utf-8"))
            except (ValueError, UnicodeDecodeError):
                raise IntegrityError(f"{p}: checkpoint header is not valid JSON (corrupted)") from None
            header = unseal(obj, p)  # IntegrityError naming the file if its hash does not match
            if header.get("format") != FORMAT or header.get("version") != VERSION:
                raise IntegrityError(f"{p}: not an {FORMAT} v{VERSION} checkpoint")
            if not with_payload:  # still check the payload's length and hash: nothing unverified is reported
                h, size = hashlib.sha256(), 0
                for chunk in iter(lambda: f.read(1 << 20), b""):
                    h.update(chunk)
                    size += len(chunk)
                payload, digest = None, h.hexdigest()
            else:
                payload = f.read()
                size, digest = len(payload), sha256_bytes(payload)
    except FileNotFoundError:
        raise IntegrityError(f"{p}: missing") from None
    except IsADirectoryError:
        raise IntegrityError(f"{p}: a folder, not a checkpoint") from None
    except OSError as exc:
        raise IntegrityError(f"{p}: unreadable ({exc.strerror or type(exc).__name__})") from None
    if size != header["payload_bytes"]:
        raise IntegrityError(
            f"{p}: truncated checkpoint ({size} of {header['payload_bytes']} payload bytes)"
            if size < header["payload_bytes"]
            else f"{p}: checkpoint has trailing bytes (corrupted)"
        )
    if digest != header["payload_sha256"]:
        raise IntegrityError(f"{p}: checkpoint payload does not match its sha256 (corrupted)")
    return header, payload


def read_checkpoint_header(path: str | os.PathLike) -> dict:
    """The verified header of a checkpoint: ``iteration``, ``wall_s``, ``config`` (IntegrityError if bad)."""
    return _read(path, with_payload=False)[0]


def load_checkpoint(path: str | os.PathLike, map_location: Any = "cpu") -> tuple[dict, dict]:
    """``(state, header)`` of a verified checkpoint (IntegrityError, one line naming the file, if bad)."""
    import torch

    header, payload = _read(path, with_payload=True)
    try:
        state = torch.load(io.BytesIO(payload), map_location=map_location, weights_only=True)
    except Exception as exc:  # a sealed payload that does not load is foreign
        raise IntegrityError(f"{os.fspath(path)}: checkpoint payload cannot be loaded ({type(exc).__name__})") from None
    if not isinstance(state, dict):
        raise IntegrityError(f"{os.fspath(path)}: checkpoint payload is not a training state")
    return state, header


def _get(d: Any, dotted: str) -> Any:
    for k in dotted.split("."):
        d = d.get(k) if isinstance(d, dict) else None
    return d


def config_differences(saved: dict, now: dict) -> list[str]:
    """``"--envs: the run used 8, this command 16"`` for each :data:`IDENTITY` field that differs."""
    saved, now = json.loads(canonical_json(saved)), json.loads(canonical_json(now))  # tuples -> lists
    return [
        f"{opt} ({key}): the run used {_get(saved, key)!r}, this command {_get(now, key)!r}"
        for key, opt in IDENTITY.items()
        if _get(saved, key) != _get(now, key)
    ]
