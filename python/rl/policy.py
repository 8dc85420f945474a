"""Policy export (TorchScript, ONNX, weights, ``policy.json``) and a safe loader.

An exported policy directory holds:

* ``policy.json`` — metadata: observation layout and scales, joint order,
  standing pose, PD gains, torque limits, action scale and clip, control rates,
  preset and final reward weights, gait-library hash, robot model hash,
  network architecture, and the SHA-256 of every file below; sealed with its own
  hash (``gaitopt.integrity``; the policies exported before sealing have none);
* ``actor.pt`` — the actor's tensors only (``torch.load(weights_only=True)``);
* ``policy.ts`` — TorchScript of the deterministic actor, (B, D) -> (B, n);
* ``policy.onnx`` — the same network in ONNX (input ``obs``, output ``actions``).

:func:`load_policy` rebuilds the network from ``policy.json`` and
``actor.pt`` with ``weights_only=True``: no code from the directory is run.
Every loader (:func:`load_policy`, :func:`load_torchscript`, :func:`onnx_path`) reads
the metadata with :func:`read_policy_json` and checks every file ``policy.json`` names
against its SHA-256 (:func:`verify_files`) before it loads one: a directory with one corrupt
export is refused whole, with a one-line :class:`PolicyError` naming the file.
"""

from __future__ import annotations

import io
import os
import warnings
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import nn

from gaitopt.atomic import atomic_write_bytes
from gaitopt.integrity import IntegrityError, check_file, read_sealed_json, sha256_file, write_sealed_json
from rl.clock import clock_spec

POLICY_FORMAT = "rl-policy"
POLICY_VERSION = 1
FILES = {"weights": "actor.pt", "torchscript": "policy.ts", "onnx": "policy.onnx"}


class PolicyError(ValueError):
    """A policy directory is missing files, has bad metadata or does not match its hashes."""


def atomic_torch_save(obj: Any, path: str) -> None:
    buf = io.BytesIO()
    torch.save(obj, buf)
    atomic_write_bytes(path, buf.getvalue())


@contextmanager
def _quiet_legacy_export():
    """Silence torch's deprecation notices while exporting/loading TorchScript and legacy ONNX.

    TorchScript is what deployment asked for; torch 2.13 marks it (and the
    TorchScript-based ONNX exporter) deprecated.  Only Deprecation/Future
    warnings are ignored, and only inside the export and load calls.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        warnings.simplefilter("ignore", FutureWarning)
        yield


class PolicyNet(nn.Module):
    """Deterministic actor: (B, D) observations -> (B, n) raw actions.

    actions = MLP((obs - mean) / (std + eps)), the MLP with ``activation``
    between layers of ``hidden_dims``.
    """

    def __init__(
        self, num_obs: int, num_actions: int, hidden_dims: list[int], activation: str = "elu", eps: float = 0.01
    ) -> None:
        super().__init__()
        acts = {"elu": nn.ELU, "relu": nn.ReLU, "tanh": nn.Tanh, "selu": nn.SELU, "lrelu": nn.LeakyReLU}
        if activation not in acts:
            raise PolicyError(f"unsupported activation {activation!r}")
        layers: list[nn.Module] = []
        dims = [num_obs] + list(hidden_dims)
        for i in range(len(hidden_dims)):
            layers += [nn.Linear(dims[i], dims[i + 1]), acts[activation]()]
        layers.append(nn.Linear(dims[-1], num_actions))
        self.mlp = nn.Sequential(*layers)
        self.register_buffer("obs_mean", torch.zeros(num_obs))
        self.register_buffer("obs_std", torch.ones(num_obs))
        self.eps = eps

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.mlp((obs - self.obs_mean) / (self.obs_std + self.eps))


def actor_tensors(actor: nn.Module) -> dict[str, torch.Tensor]:
    """The tensors of an actor needed for inference (CPU copies): an rsl-rl ``MLPModel`` or a :class:`PolicyNet`."""
    sd = {k: v.detach().cpu().clone() for k, v in actor.state_dict().items()}
    out = {k: v for k, v in sd.items() if k.startswith("mlp.")}
    if "obs_normalizer._mean" in sd:  # rsl-rl MLPModel with empirical normalisation
        out["obs_mean"] = sd["obs_normalizer._mean"].reshape(-1)
        out["obs_std"] = sd["obs_normalizer._std"].reshape(-1)
    elif "obs_mean" in sd:  # a PolicyNet
        out["obs_mean"], out["obs_std"] = sd["obs_mean"], sd["obs_std"]
    return out


def export_policy(actor: nn.Module, out_dir: str, metadata: dict) -> dict:
    """Write the policy directory (see module docstring) atomically, file by file.

    Args:
        actor: the trained rsl-rl ``MLPModel`` actor (or a :class:`PolicyNet`).
        out_dir: destination directory (created).
        metadata: JSON-able dict; must contain ``num_obs``, ``num_actions``,
            ``network`` = {hidden_dims, activation}, ``observation_layout``.

    Returns:
        The metadata as written (with ``format``, ``version``, ``files``).
    """
    os.makedirs(out_dir, exist_ok=True)
    meta = dict(metadata)
    num_obs, num_actions = int(meta["num_obs"]), int(meta["num_actions"])
    if sum(s for _, s in meta["observation_layout"]) != num_obs:
        raise PolicyError("observation_layout does not add up to num_obs")
    if "clock" not in meta:  # the gait clock's frequency as data: no library needed at run time
        clock = clock_spec(meta)
        if clock is not None:
            meta["clock"] = clock
    tensors = actor_tensors(actor)
    net = PolicyNet(num_obs, num_actions, meta["network"]["hidden_dims"], meta["network"]["activation"])
    _load_tensors(net, tensors)
    net.eval()
    atomic_torch_save(tensors, os.path.join(out_dir, FILES["weights"]))
    with _quiet_legacy_export():
        scripted = torch.jit.script(net)
        buf = io.BytesIO()
        torch.jit.save(scripted, buf)
        atomic_write_bytes(os.path.join(out_dir, FILES["torchscript"]), buf.getvalue())
        buf = io.BytesIO()
        torch.onnx.export(
            net,
            (torch.zeros(1, num_obs),),
            buf,
            input_names=["obs"],
            output_names=["actions"],
            dynamic_axes={"obs": {0: "batch"}, "actions": {0: "batch"}},
            opset_version=18,
            dynamo=False,
        )
        atomic_write_bytes(os.path.join(out_dir, FILES["onnx"]), buf.getvalue())
    meta["format"] = POLICY_FORMAT
    meta["version"] = POLICY_VERSION
    meta["files"] = {k: {"name": v, "sha256": sha256_file(os.path.join(out_dir, v))} for k, v in FILES.items()}
    meta = _json_safe(meta)
    write_sealed_json(os.path.join(out_dir, "policy.json"), meta, indent=2)
    return meta


def _json_safe(obj: Any) -> Any:
    """``obj`` with NaN / inf (e.g. the balancer's means of a diverged run) as None: strict JSON."""
    if isinstance(obj, float):
        return obj if np.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    return obj


def _load_tensors(net: PolicyNet, tensors: dict[str, torch.Tensor]) -> None:
    state = {k: v for k, v in tensors.items() if k.startswith("mlp.")}
    if "obs_mean" in tensors:
        state["obs_mean"] = tensors["obs_mean"]
        state["obs_std"] = tensors["obs_std"]
    else:
        state["obs_mean"] = torch.zeros_like(net.obs_mean)
        state["obs_std"] = torch.ones_like(net.obs_std) - net.eps  # identity normalisation
    try:
        net.load_state_dict(state, strict=True)
    except RuntimeError as exc:
        raise PolicyError(f"actor weights do not match the metadata's network: {exc}") from None


@dataclass
class Policy:
    """A loaded policy: call it on (B, D) observations (numpy or torch) to get (B, n) raw actions."""

    net: PolicyNet
    metadata: dict

    @property
    def observation_layout(self) -> list[tuple[str, int]]:
        return [(str(n), int(s)) for n, s in self.metadata["observation_layout"]]

    @property
    def joint_names(self) -> list[str]:
        return list(self.metadata["joint_names"])

    def __call__(self, obs):
        is_np = isinstance(obs, np.ndarray)
        x = torch.as_tensor(np.asarray(obs, dtype=np.float32)) if is_np else obs.float()
        with torch.no_grad():
            a = self.net(x)
        return a.numpy() if is_np else a

    def targets(self, actions: np.ndarray) -> np.ndarray:
        """Joint position targets [rad] for raw actions: standing_q + scale * clip(a)."""
        m = self.metadata["control"]
        a = np.clip(np.asarray(actions, dtype=np.float64), -m["action_clip"], m["action_clip"])
        return np.asarray(self.metadata["standing_q"]) + m["action_scale"] * a


def read_policy_json(policy_dir: str) -> dict:
    """The checked metadata of a policy directory (PolicyError, one line naming the file).

    A sealed ``policy.json`` must match its own hash; one without a hash (exported before
    sealing, e.g. the shipped policies) is accepted, its files being checked all the same.
    """
    path = os.path.join(policy_dir, "policy.json")
    if not os.path.isfile(path):
        raise PolicyError(f"{policy_dir!r} has no policy.json")
    try:
        meta = read_sealed_json(path, require=False)
    except IntegrityError as exc:
        raise PolicyError(str(exc)) from None
    if meta.get("format") != POLICY_FORMAT or meta.get("version") != POLICY_VERSION:
        raise PolicyError(f"{path}: not an {POLICY_FORMAT} v{POLICY_VERSION} policy")
    files = meta.get("files")
    if not isinstance(files, dict) or not all(
        isinstance(v, dict) and {"name", "sha256"} <= set(v) for v in files.values()
    ):
        raise PolicyError(f"{path}: no file list with sha256 (files)")
    return meta


def verify_files(policy_dir: str, meta: dict, need: str | None = None) -> None:
    """Check every file ``meta["files"]`` names against its sha256 (``need``: the kind that must
    be listed, e.g. "torchscript").  PolicyError naming the file."""
    meta_path = os.path.join(policy_dir, "policy.json")
    if need is not None and need not in meta["files"]:
        raise PolicyError(f"{meta_path}: lists no {need} file")
    for entry in meta["files"].values():
        name = str(entry["name"])
        if os.path.basename(name) != name:
            raise PolicyError(f"{meta_path}: file name {name!r} is not in the policy directory")
        try:
            check_file(os.path.join(policy_dir, name), str(entry["sha256"]), meta_path)
        except IntegrityError as exc:
            raise PolicyError(str(exc)) from None


def _checked(policy_dir: str, kind: str, verify: bool = True) -> tuple[dict, str]:
    meta = read_policy_json(policy_dir)
    if verify:
        verify_files(policy_dir, meta, need=kind)
    elif kind not in meta["files"]:
        raise PolicyError(f"{os.path.join(policy_dir, 'policy.json')}: lists no {kind} file")
    return meta, os.path.join(policy_dir, meta["files"][kind]["name"])


def load_torchscript(policy_dir: str) -> torch.jit.ScriptModule:
    """The exported TorchScript actor, after checking the directory's files against policy.json."""
    _, path = _checked(policy_dir, "torchscript")
    try:
        with _quiet_legacy_export():
            return torch.jit.load(path, map_location="cpu")
    except Exception as exc:  # anything unsafe or corrupt is refused
        raise PolicyError(f"{path}: cannot be loaded as TorchScript ({type(exc).__name__})") from None


def onnx_path(policy_dir: str) -> str:
    """The exported ONNX file, after checking the directory's files against policy.json."""
    return _checked(policy_dir, "onnx")[1]


def load_policy(policy_dir: str, verify_hashes: bool = True) -> Policy:
    """Load an exported policy directory safely (``torch.load(weights_only=True)``).

    Raises:
        PolicyError: missing ``policy.json`` / weights, unknown format or
            version, hash mismatch (of policy.json or of any file it lists), or weights
            that do not fit the metadata.
    """
    meta, wfile = _checked(policy_dir, "weights", verify_hashes)
    meta_path = os.path.join(policy_dir, "policy.json")
    if not os.path.isfile(wfile):
        raise PolicyError(f"{wfile} is missing")
    try:
        tensors = torch.load(wfile, map_location="cpu", weights_only=True)
    except Exception as exc:  # anything unsafe or corrupt is refused
        raise PolicyError(f"{wfile}: cannot be loaded as plain tensors ({exc})") from None
    if not isinstance(tensors, dict) or not all(isinstance(v, torch.Tensor) for v in tensors.values()):
        raise PolicyError(f"{wfile}: expected a dict of tensors")
    layout_size = sum(int(s) for _, s in meta["observation_layout"])
    if layout_size != int(meta["num_obs"]):
        raise PolicyError(f"{meta_path}: observation_layout adds up to {layout_size}, num_obs is {meta['num_obs']}")
    net = PolicyNet(
        int(meta["num_obs"]), int(meta["num_actions"]), meta["network"]["hidden_dims"], meta["network"]["activation"]
    )
    _load_tensors(net, tensors)
    net.eval()
    return Policy(net=net, metadata=meta)
