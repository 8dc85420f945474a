"""The gait library query: :class:`GaitLibrary` (format v2, reads v1 too), validated on open.

A gait library is one HDF5 file holding gaits solved on a grid of commanded
CoM velocities (vx, vy), plus a dense, uniformly phase-sampled copy of every
solved gait under ``/reference`` for fast lookup during RL training.  The full
format is specified in ``docs/gait-format.md`` (names in :mod:`gaitopt.gaits.schema`); a single gait from
``gaitopt solve`` is a library with a 1x1 grid.

Query conventions (``GaitLibrary.reference``):

* ``phase`` is the *normalised* cycle phase in [0, 1) (any real value is
  wrapped); one cycle is two steps: right stance (domain0) then left stance
  (domain1).  Because the phase is normalised, two neighbouring cells with
  different periods are interpolated at the same point of their cycles.
* interpolation is bilinear in (vx, vy) and linear in phase, with wrap-around
  from the last phase sample back to the first.
* commands outside the grid are clamped to it, and ``clamped`` is set for
  those environments.
* everything is vectorised over the N environments: no Python loop over envs.
"""

from __future__ import annotations

import functools
import hashlib
import os
import warnings
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
from array_api_compat import device as array_device

from gaitopt.arrays import is_torch, namespace
from gaitopt.gaits.content import check_content
from gaitopt.gaits.schema import (
    FORMAT_NAME,
    REFERENCE_FIELDS,
    SUPPORTED_VERSIONS,
    LibraryError,
    attr_bool,
    attr_str,
    open_file,
    reference_shape,
)
from gaitopt.integrity import IntegrityError
from gaitopt.robot.spec import default_robot_dir

__all__ = [
    "GaitLibrary",
    "Reference",
    "LibraryError",
    "file_sha256",
    "BUNDLED_LIBRARY",
    "bundled_library",
    "recorded_library",
    "com_velocity",
    "DERIVED_FIELDS",
]

#: File name of a robot's bundled gait library, ``robots/<name>/library.h5``.
BUNDLED_LIBRARY = "library.h5"


@functools.lru_cache(maxsize=64)
def _content_checked(real_path: str, mtime_ns: int, size: int) -> bool:
    """:func:`gaitopt.gaits.content.check_content` of one version of a file (cached: an RL run or a
    benchmark opens its library in every environment and worker; an edit changes mtime or size)."""
    return check_content(real_path)


def bundled_library(robot_dir: str | os.PathLike) -> str | None:
    """Path of the gait library bundled with a robot directory, or None if it ships none."""
    p = os.path.join(os.fspath(robot_dir), BUNDLED_LIBRARY)
    return p if os.path.isfile(p) else None


#: Fields computed from the stored ones when a library is opened (not in the file).
DERIVED_FIELDS = ("com_vel",)
_ALL_FIELDS = tuple(REFERENCE_FIELDS) + DERIVED_FIELDS


def com_velocity(feet_rel_com: np.ndarray, frequency: np.ndarray) -> np.ndarray:
    """The reference CoM velocity [m/s], world-aligned axes, from the stance sole's motion.

    Args:
        feet_rel_com: (..., n_s, 2, 3) sole positions relative to the CoM over one cycle
            (uniform phase samples).
        frequency: (...) cycle frequency [Hz].

    Returns:
        (..., n_s, 3): minus the time derivative (central difference in phase, periodic) of
        the position of the stance sole (the lower one) relative to the CoM: a gait's stance
        sole does not move, so this is the CoM's velocity, and its mean over a cycle is the
        gait's average velocity (the command of a library cell). At the samples next to a
        change of the lower sole (the difference would mix a sole in swing) it is
        interpolated in phase from the samples around them.
    """
    x = np.asarray(feet_rel_com, np.float64)
    lead, n_s = x.shape[:-3], x.shape[-3]
    x = x.reshape((-1, n_s, 2, 3))
    f = np.broadcast_to(np.asarray(frequency, np.float64), lead).reshape(-1)
    out = np.empty((x.shape[0], n_s, 3))
    k = np.arange(n_s)
    for c in range(x.shape[0]):
        stance = np.argmin(x[c, :, :, 2], axis=1)  # (n_s,) the lower sole
        s_prev, s_next = np.roll(stance, 1), np.roll(stance, -1)
        dx = x[c, (k + 1) % n_s, stance] - x[c, (k - 1) % n_s, stance]
        v = -dx * (n_s / 2.0) * f[c]
        ok = (s_prev == stance) & (s_next == stance)
        if ok.any() and not ok.all():
            kk = k[ok]
            for j in range(3):
                v[:, j] = np.interp(k, kk, v[ok, j], period=n_s)
        out[c] = v
    return out.reshape(lead + (n_s, 3)).astype(np.float32)


@dataclass(frozen=True)
class Reference:
    """Result of a vectorised reference query for N environments.

    Arrays are numpy (float32 / bool) or torch tensors on the caller's device,
    matching what was passed to :meth:`GaitLibrary.reference`.

    Attributes:
        q: (N, n_joints) reference joint positions [rad], library joint order.
        dq: (N, n_joints) reference joint velocities [rad/s].
        feet_rel_com: (N, 2, 3) left (index 0) and right (index 1) sole
            positions relative to the CoM, world-aligned axes [m].
        base_height: (N,) base (pelvis) height above the ground [m].
        base_quat: (N, 4) base orientation, wxyz, normalised after interpolation.
        com_vel: (N, 3) reference CoM velocity, world-aligned axes [m/s]
            (derived, :func:`com_velocity`).
        frequency: (N,) gait-cycle frequency [Hz] = 1 / period, bilinear in command.
        clamped: (N,) bool, True where the command was outside the grid.
        valid: (N,) bool, False where an interpolation corner with non-zero
            weight is a failed/unsolved cell (its data was filled from the
            nearest valid cell).
    """

    q: Any
    dq: Any
    feet_rel_com: Any
    base_height: Any
    base_quat: Any
    frequency: Any
    clamped: Any
    valid: Any
    com_vel: Any = None


def recorded_library(record: dict | None, robot_dir: str | os.PathLike | None = None) -> str | None:
    """The file of a library recorded as ``{"path": ..., "sha256": ...}`` (a policy's metadata).

    The recorded path when that file exists; else the bundled library of ``robot_dir`` (default:
    the bundled robot) when its SHA-256 is the recorded one: a policy shipped with its robot and
    used from another checkout; else None.
    """
    if not record:
        return None
    path = record.get("path")
    if path and os.path.isfile(path):
        return path
    if robot_dir is None:
        robot_dir = default_robot_dir()
    bundled = bundled_library(robot_dir)
    if bundled and record.get("sha256") and file_sha256(bundled) == record["sha256"]:
        return bundled
    return None


def file_sha256(path: str | os.PathLike) -> str:
    """SHA-256 hex digest of a file's bytes (the "library hash" in policy metadata)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


class GaitLibrary:
    """A validated, in-memory gait library (format v1 or v2) with a vectorised query.

    Use :meth:`open`; the constructor takes already-validated arrays.
    """

    def __init__(
        self,
        *,
        path: str,
        attrs: dict[str, str],
        joint_names: tuple[str, ...],
        grid_vx: np.ndarray,
        grid_vy: np.ndarray,
        phase: np.ndarray,
        fields: dict[str, np.ndarray],
        frequency: np.ndarray,
        valid: np.ndarray,
        sha256: str,
    ) -> None:
        self.path = path
        self.attrs = attrs
        self.joint_names = joint_names
        self.grid_vx = grid_vx
        self.grid_vy = grid_vy
        self.phase = phase
        self.frequency_grid = frequency
        self.valid_grid = valid
        self.sha256 = sha256
        self.num_joints = len(joint_names)
        self.num_samples = int(phase.shape[0])
        n_vx, n_vy, n_s = len(grid_vx), len(grid_vy), self.num_samples
        # Fill failed cells from the nearest valid cell (grid-index distance),
        # so that interpolation never reads garbage; `valid` reports it.
        fields = {k: v.copy() for k, v in fields.items()}
        frequency = frequency.astype(np.float64).copy()
        if not valid.all():
            ok = np.argwhere(valid)
            for ix, iy in np.argwhere(~valid):
                d = (ok[:, 0] - ix) ** 2 + (ok[:, 1] - iy) ** 2
                jx, jy = ok[int(np.argmin(d))]
                for v in fields.values():
                    v[ix, iy] = v[jx, jy]
                frequency[ix, iy] = frequency[jx, jy]
        fields["com_vel"] = com_velocity(fields["feet_rel_com"], frequency)
        self._fields = fields
        # Per field, a (n_vx * n_vy * n_s, width) float32 table with rows ordered
        # (ix, iy, k); plus a table of (frequency, "invalid cell" indicator).  A
        # query builds one sparse (N x rows) weight matrix with 8 entries per env
        # (4 command corners x 2 phase samples) and multiplies it with the
        # tables of the requested fields, in C, without a gathered copy.
        rows_total = n_vx * n_vy * n_s
        self._tables: dict[str, tuple[np.ndarray, tuple]] = {}
        for name in _ALL_FIELDS:
            arr = fields[name]
            shape = arr.shape[3:]
            width = int(np.prod(shape)) if shape else 1
            self._tables[name] = (np.ascontiguousarray(arr.reshape(rows_total, width), dtype=np.float32), shape)
        self._cell_table = np.ascontiguousarray(
            np.stack(
                [np.repeat(frequency.reshape(-1), n_s), np.repeat((~valid).reshape(-1).astype(np.float64), n_s)], axis=1
            ),
            dtype=np.float32,
        )
        self._freq_flat = frequency.reshape(-1)
        self._packs: dict[frozenset, tuple[np.ndarray, dict]] = {}
        self._device_tables: dict[tuple, Any] = {}
        self._step_vx, self._step_vy = self._uniform_step(grid_vx), self._uniform_step(grid_vy)

    # ------------------------------------------------------------------ I/O
    @classmethod
    def open(cls, path: str | os.PathLike, robot_hash: str | None = None) -> "GaitLibrary":
        """Read and validate a library file.

        Args:
            path: the HDF5 file.
            robot_hash: the ``RobotSpec.model_hash`` of the robot that will use
                the library; if given, a library made for another model is refused.

        Raises:
            LibraryError: missing file, not a gait library, unsupported version,
                inconsistent shapes, non-ascending grid, non-uniform phase, no
                valid cell, or a robot-hash mismatch.
        """
        path = os.fspath(path)
        with open_file(path, "gait library", LibraryError) as f:
            attrs = {k: attr_str(v) for k, v in f.attrs.items()}
            fmt = attrs.get("format")
            if fmt != FORMAT_NAME:
                raise LibraryError(f"{path!r} is not a gait library (format={fmt!r}, expected {FORMAT_NAME!r})")
            try:
                version = int(f.attrs["version"])
            except (KeyError, TypeError, ValueError):
                raise LibraryError(f"{path!r} has no integer 'version' attribute") from None
            if version not in SUPPORTED_VERSIONS:
                raise LibraryError(
                    f"{path!r} is gait-library format version {version}; this reader supports versions "
                    f"{', '.join(str(v) for v in SUPPORTED_VERSIONS)}"
                )
            lib_hash = attrs.get("robot_hash", "")
            if robot_hash is not None and lib_hash != robot_hash:
                raise LibraryError(
                    f"{path!r} was made for robot model hash {lib_hash[:16] or '<none>'}..., "
                    f"but the robot in use has hash {robot_hash[:16]}...; re-solve the library for this robot"
                )
            for key in (
                "joint_names",
                "grid/vx",
                "grid/vy",
                "reference/phase",
                "reference/frequency",
                "reference/valid",
            ):
                if key not in f:
                    raise LibraryError(f"{path!r} lacks dataset /{key}")
            joint_names = tuple(attr_str(n) for n in f["joint_names"][()])
            grid_vx = np.asarray(f["grid/vx"][()], dtype=np.float64).reshape(-1)
            grid_vy = np.asarray(f["grid/vy"][()], dtype=np.float64).reshape(-1)
            phase = np.asarray(f["reference/phase"][()], dtype=np.float64).reshape(-1)
            frequency = np.asarray(f["reference/frequency"][()], dtype=np.float64)
            valid = np.asarray(f["reference/valid"][()]).astype(bool)
            fields = {}
            for name in REFERENCE_FIELDS:
                if f"reference/{name}" not in f:
                    raise LibraryError(f"{path!r} lacks dataset /reference/{name}")
                fields[name] = np.asarray(f[f"reference/{name}"][()], dtype=np.float32)
        n_j = len(joint_names)
        n_vx, n_vy, n_s = len(grid_vx), len(grid_vy), len(phase)
        if n_j == 0 or n_vx == 0 or n_vy == 0 or n_s < 2:
            raise LibraryError(f"{path!r}: empty joint list, grid or phase samples")
        for gname, g in (("vx", grid_vx), ("vy", grid_vy)):
            if np.any(np.diff(g) <= 0):
                raise LibraryError(f"{path!r}: /grid/{gname} is not strictly ascending")
        if not np.allclose(phase, np.arange(n_s) / n_s, atol=1e-6):
            raise LibraryError(f"{path!r}: /reference/phase must be uniform k/n_s in [0, 1)")
        for name in REFERENCE_FIELDS:
            expect = reference_shape(name, n_vx, n_vy, n_s, n_j)
            if fields[name].shape != expect:
                raise LibraryError(f"{path!r}: /reference/{name} has shape {fields[name].shape}, expected {expect}")
        for name, arr in (("frequency", frequency), ("valid", valid)):
            if arr.shape != (n_vx, n_vy):
                raise LibraryError(f"{path!r}: /reference/{name} has shape {arr.shape}, expected {(n_vx, n_vy)}")
        if not valid.any():
            raise LibraryError(f"{path!r}: no valid (solved) cell")
        if np.any(~np.isfinite(frequency[valid])) or np.any(frequency[valid] <= 0):
            raise LibraryError(f"{path!r}: /reference/frequency must be positive on valid cells")
        for name, arr in fields.items():
            if not np.all(np.isfinite(arr[valid])):
                raise LibraryError(f"{path!r}: /reference/{name} has non-finite values on valid cells")
        st = os.stat(path)
        try:  # last, its content hash: once per process and file version (a legacy file has none)
            _content_checked(os.path.realpath(path), st.st_mtime_ns, st.st_size)
        except IntegrityError as e:
            raise LibraryError(str(e)) from None
        return cls(
            path=path,
            attrs=attrs,
            joint_names=joint_names,
            grid_vx=grid_vx,
            grid_vy=grid_vy,
            phase=phase,
            fields=fields,
            frequency=frequency,
            valid=valid,
            sha256=file_sha256(path),
        )

    @property
    def robot_hash(self) -> str:
        return self.attrs.get("robot_hash", "")

    @property
    def synthetic(self) -> bool:
        """True for libraries written by :mod:`gaitopt.gaits.synthetic` (not optimised gaits)."""
        return attr_bool(self.attrs.get("synthetic", "false"))

    # ---------------------------------------------------------------- query
    @staticmethod
    def _uniform_step(grid: np.ndarray) -> float | None:
        """Spacing of a uniform grid with >= 2 points, else None."""
        if len(grid) < 2:
            return None
        step = (grid[-1] - grid[0]) / (len(grid) - 1)
        return float(step) if np.allclose(np.diff(grid), step, rtol=1e-9, atol=1e-12) else None

    @staticmethod
    def _axis(grid: np.ndarray, step: float | None, x):
        """Lower index (N,), upper weight (N,) and clamped flag (N,) along one grid axis (vectorised;
        numpy arrays or torch tensors, :mod:`gaitopt.arrays`)."""
        xp = namespace(x)
        n = len(grid)
        lo, hi = float(grid[0]), float(grid[-1])
        if n == 1:
            return xp.astype(xp.zeros_like(x), xp.int64), xp.zeros_like(x), (x < lo - 1e-9) | (x > hi + 1e-9)
        if step is not None:  # uniform grid: arithmetic index
            u = (x - lo) * (1.0 / step)
            clamped = (u < -1e-9) | (u > n - 1 + 1e-9)
            u = xp.clip(u, 0.0, float(n - 1))
            i = xp.clip(xp.astype(u, xp.int64), max=n - 2)
            return i, u - xp.astype(i, u.dtype), clamped
        clamped = (x < lo - 1e-9) | (x > hi + 1e-9)
        xc = xp.clip(x, lo, hi)
        g = xp.asarray(grid, dtype=x.dtype, device=array_device(x))
        i = xp.clip(xp.searchsorted(g, xc, side="right") - 1, 0, n - 2)
        return i, (xc - xp.take(g, i)) / (xp.take(g, i + 1) - xp.take(g, i)), clamped

    def _command_corners(self, vx, vy):
        """Lower-corner cell (N,), corner offsets (4,) as a list, bilinear weights (N, 4), clamped flags (N,)."""
        xp = namespace(vx, vy)
        ix, wx, cx = self._axis(self.grid_vx, self._step_vx, vx)
        iy, wy, cy = self._axis(self.grid_vy, self._step_vy, vy)
        n_vy = len(self.grid_vy)
        dx = n_vy if len(self.grid_vx) > 1 else 0
        dy = 1 if n_vy > 1 else 0
        ax = 1.0 - wx
        weights = xp.stack([ax * (1.0 - wy), ax * wy, wx * (1.0 - wy), wx * wy], axis=1)
        return ix * n_vy + iy, [0, dy, dx, dx + dy], weights, cx | cy

    def frequency(self, vx: Any, vy: Any) -> Any:
        """Gait-cycle frequency [Hz] for commands (N,), bilinear in (vx, vy), clamped to the grid
        (numpy float32, or float32 tensors on the device of torch inputs)."""
        xp, vx, vy = _query_arrays(vx, vy)
        c00, offsets, weights, _ = self._command_corners(vx, vy)
        freq = self._device_table("frequency", self._freq_flat, array_device(vx)) if is_torch(vx) else self._freq_flat
        out = xp.sum(xp.stack([xp.take(freq, c00 + o) for o in offsets], axis=1) * weights, axis=1)
        return xp.astype(out, xp.float32)

    def reference(self, phase: Any, vx: Any, vy: Any, fields: Sequence[str] | None = None) -> Reference:
        """Reference state for N environments.

        Args:
            phase: (N,) normalised cycle phase (wrapped into [0, 1)).
            vx: (N,) commanded forward CoM velocity [m/s].
            vy: (N,) commanded lateral CoM velocity [m/s].
            (numpy arrays, or torch tensors; scalars broadcast.)
            fields: names of ``REFERENCE_FIELDS`` or ``DERIVED_FIELDS`` to compute (default all);
                the others are None in the result.  ``frequency``, ``clamped``
                and ``valid`` are always computed.

        Returns:
            :class:`Reference`; torch tensors on the input's device if any input
            was a torch tensor (computed there: the tables are copied to the device
            once), else numpy arrays.
        """
        xp, ph, vx, vy = _query_arrays(phase, vx, vy)
        n = ph.shape[0]
        n_s = self.num_samples
        c00, offsets, wc, clamped = self._command_corners(vx, vy)
        s = xp.remainder(ph, 1.0) * n_s
        k0 = xp.astype(s, xp.int64)  # floor, s >= 0
        a = s - xp.astype(k0, s.dtype)
        k0 = xp.remainder(k0, n_s)  # s may round up to n_s
        dk = xp.where(k0 == n_s - 1, 1 - n_s, 1)  # k1 - k0 with wrap-around
        base = xp.stack([c00 * n_s + k0 + o * n_s for o in offsets], axis=1)
        rows = xp.concat([base, base + dk[:, None]], axis=1)  # (N, 8)
        w = xp.astype(xp.concat([wc * (1.0 - a)[:, None], wc * a[:, None]], axis=1), xp.float32)
        wanted = _ALL_FIELDS if fields is None else tuple(fields)
        table, slices = self._pack(wanted)
        if is_torch(ph):  # gather the 8 rows of each env from the table on the device
            table = self._device_table(frozenset(wanted), table, array_device(ph))
            packed = xp.sum(table[rows] * w[:, :, None], axis=1)
        else:
            packed = _SparseWeights(w, xp.astype(rows, np.int32), self._cell_table.shape[0]).apply(table)
        out: dict[str, Any] = {name: None for name in _ALL_FIELDS}
        for name, (sl, shape) in slices.items():
            value = xp.reshape(packed[:, sl], (n,) + tuple(shape))
            if name == "base_quat":
                value = value / xp.clip(xp.linalg.vector_norm(value, axis=1), min=1e-9)[:, None]
            out[name] = value
        cell = packed[:, -2:]
        return Reference(
            q=out["q"],
            dq=out["dq"],
            feet_rel_com=out["feet_rel_com"],
            base_height=out["base_height"],
            base_quat=out["base_quat"],
            com_vel=out["com_vel"],
            frequency=cell[:, 0],
            clamped=clamped,
            valid=cell[:, 1] < 1e-6,
        )

    def _device_table(self, key, table: np.ndarray, device):
        """``table`` as a torch tensor on ``device``, copied once and cached under (key, device)."""
        import torch

        k = (key, str(device))
        if k not in self._device_tables:
            self._device_tables[k] = torch.as_tensor(np.ascontiguousarray(table), device=device)
        return self._device_tables[k]

    def _pack(self, wanted: tuple[str, ...]):
        """(rows, F) float32 table of the wanted fields + (frequency, invalid), cached per field set."""
        key = frozenset(wanted)
        if key not in self._packs:
            cols, slices, start = [], {}, 0
            for name in _ALL_FIELDS:  # fixed column order
                if name not in key:
                    continue
                table, shape = self._tables[name]
                slices[name] = (slice(start, start + table.shape[1]), shape)
                cols.append(table)
                start += table.shape[1]
            unknown = key - set(_ALL_FIELDS)
            if unknown:
                raise KeyError(f"unknown reference field(s) {sorted(unknown)}; known: {list(_ALL_FIELDS)}")
            self._packs[key] = (np.ascontiguousarray(np.concatenate(cols + [self._cell_table], axis=1)), slices)
        return self._packs[key]

    def cell(self, ix: int, iy: int) -> dict[str, np.ndarray]:
        """Dense reference arrays of one grid cell (after failed-cell filling), for tests and plots."""
        return {k: v[ix, iy] for k, v in self._fields.items()}


class _SparseWeights:
    """An (N x rows) sparse matrix with 8 weights per row, applied to dense (rows, F) float32 tables.

    Uses torch's CSR matmul (multi-threaded) when torch is importable, else
    scipy's; both run in C and read only the 8 table rows each env needs.
    """

    def __init__(self, w: np.ndarray, rows: np.ndarray, num_rows: int) -> None:
        n = w.shape[0]
        self._torch = _torch()
        indptr = np.arange(0, 8 * n + 1, 8, dtype=np.int64 if self._torch else np.int32)
        if self._torch is not None:
            t = self._torch
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", message=".*Sparse CSR tensor support is in beta.*")
                self._m = t.sparse_csr_tensor(
                    t.from_numpy(indptr),
                    t.from_numpy(rows.reshape(-1).astype(np.int64)),
                    t.from_numpy(w.reshape(-1)),
                    size=(n, num_rows),
                    check_invariants=False,
                )
        else:
            from scipy.sparse import csr_matrix

            self._m = csr_matrix((w.reshape(-1), rows.reshape(-1), indptr), shape=(n, num_rows))

    def apply(self, table: np.ndarray) -> np.ndarray:
        if self._torch is not None:
            return (self._m @ self._torch.from_numpy(table)).numpy()
        return np.asarray(self._m @ table)


@functools.lru_cache(maxsize=1)
def _torch():
    try:
        import torch
    except ImportError:  # pragma: no cover - torch is a project dependency
        return None
    return torch


def _query_arrays(*xs: Any):
    """(xp, *flat arrays broadcast to one length): float64 numpy arrays, or, if any input is a
    torch tensor, tensors on its device (float64 on the CPU, float32 elsewhere)."""
    if any(is_torch(x) for x in xs):
        import torch

        dev = next(x.device for x in xs if is_torch(x))
        dtype = torch.float64 if dev.type == "cpu" else torch.float32
        ts = [torch.as_tensor(x, device=dev).detach().to(dtype).reshape(-1) for x in xs]
        return (namespace(ts[0]), *torch.broadcast_tensors(*ts))
    arrays = np.broadcast_arrays(*(np.asarray(x, dtype=np.float64).reshape(-1) for x in xs))
    return (namespace(arrays[0]), *arrays)
