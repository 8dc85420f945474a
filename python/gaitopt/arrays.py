"""Array-library agnostic helpers: the same numerical code on numpy arrays and torch tensors.

The per-step functions shared by the CPU environment (numpy), the MuJoCo Warp
environment (torch tensors on the simulation's device) and the PyBullet benchmark
(numpy) are written once against the Python array API standard; this module picks the
namespace from the inputs (``array_api_compat``).

* :func:`namespace` -> the namespace of the inputs: ``array_api_compat.torch`` when any
  input is a torch tensor, else ``array_api_compat.numpy``.
* :func:`as_float` converts inputs to that namespace's floating arrays: float64 numpy
  arrays (lists and scalars included) on numpy; on torch, tensors keep their floating
  dtype and device, and non-tensor inputs (numpy constants, Python numbers) are moved to
  the first tensor's dtype and device.
"""

from __future__ import annotations

from typing import Any

import array_api_compat
import numpy as np

__all__ = ["namespace", "as_float", "float_dtype", "is_torch"]


def is_torch(x: Any) -> bool:
    """Whether ``x`` is a torch tensor (without importing torch)."""
    return array_api_compat.is_torch_array(x)


def namespace(*xs: Any):
    """``array_api_compat.torch`` if any of ``xs`` is a torch tensor, else ``array_api_compat.numpy``."""
    for x in xs:
        if is_torch(x):
            return array_api_compat.array_namespace(x)
    return array_api_compat.array_namespace(np.empty(0))


def float_dtype(xp, like: Any = None):
    """The floating dtype of namespace ``xp``: ``like``'s if it is a floating array, else float64 on
    numpy and torch's default dtype (float32) on torch."""
    if like is not None and hasattr(like, "dtype") and xp.isdtype(like.dtype, "real floating"):
        return like.dtype
    if xp is array_api_compat.array_namespace(np.empty(0)):
        return np.float64
    import torch

    return torch.get_default_dtype()


def as_float(*xs: Any):
    """(xp, *arrays): the namespace of ``xs`` and each of ``xs`` as a floating array in it."""
    xp = namespace(*xs)
    if xp is array_api_compat.array_namespace(np.empty(0)):
        return (xp, *(np.asarray(x, dtype=np.float64) for x in xs))
    ref = next(x for x in xs if is_torch(x))
    dtype = ref.dtype if ref.is_floating_point() else float_dtype(xp)
    out = []
    for x in xs:
        if is_torch(x):
            out.append(x if x.is_floating_point() else x.to(dtype))
        else:
            out.append(xp.asarray(np.asarray(x, dtype=np.float64), dtype=dtype, device=ref.device))
    return (xp, *out)
