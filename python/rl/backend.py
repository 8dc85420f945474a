"""Physics backends of the training environment: MuJoCo on the CPU, or MuJoCo Warp.

A backend owns N simulations of one compiled ``mujoco.MjModel`` and exposes their
state as arrays of one array library, which the environment (``rl.env``) computes on
with the same code (:mod:`gaitopt.arrays`):

=========  ==========================  =========================================
backend    physics                     arrays (``xp``, dtype, device)
=========  ==========================  =========================================
"mujoco"   ``mujoco.batch.Batch``      numpy float64, host (views of the batch)
"warp"     ``mujoco_warp`` (Warp)      torch float32 on the Warp device (``cpu``
                                       or ``cuda:K``), zero-copy views of Warp's
                                       arrays
=========  ==========================  =========================================

State views, (N, ...) and writable (writes reach the simulation): ``qpos`` (N, nq),
``qvel`` (N, nv), ``ctrl`` (N, nu), ``qacc_warmstart`` (N, nv), ``sensordata``
(N, nsensordata), ``site_xpos`` (N, nsite, 3), ``subtree_com`` (N, nbody, 3),
``actuator_force`` (N, nu).  ``step(nstep)`` advances every simulation by ``nstep``
physics steps; ``set_params`` gives each simulation its own friction, masses,
inertias and armature and recomputes the derived constants (``mj_setConst``).

Random numbers of the per-step logic come from :meth:`Backend.rng`: numpy's
``Generator`` on "mujoco", a torch ``Generator`` on the Warp device on "warp".
"""

from __future__ import annotations

import gc
from typing import Any

import mujoco
import numpy as np

from gaitopt.arrays import namespace

BACKENDS = ("mujoco", "warp")


class BackendError(RuntimeError):
    """A backend cannot be created (missing package, unknown device); one-line message."""


class NumpyRng:
    """Uniform random numbers as numpy float64 arrays (wraps ``numpy.random.Generator``)."""

    def __init__(self, gen: np.random.Generator) -> None:
        self.gen = gen

    def uniform(self, lo: Any, hi: Any, size) -> np.ndarray:
        return self.gen.uniform(lo, hi, size)

    def random(self, size) -> np.ndarray:
        return self.gen.random(size)

    def state(self) -> Any:
        return self.gen.bit_generator.state

    def set_state(self, state: Any) -> None:
        self.gen.bit_generator.state = state


class TorchRng:
    """Uniform random numbers as torch tensors on ``device`` (a seeded ``torch.Generator`` there)."""

    def __init__(self, seed: int, device, dtype) -> None:
        import torch

        self.torch = torch
        self.device, self.dtype = device, dtype
        self.gen = torch.Generator(device=device)
        self.gen.manual_seed(int(seed))

    def random(self, size):
        size = (size,) if isinstance(size, int) else tuple(size)
        return self.torch.rand(size, generator=self.gen, device=self.device, dtype=self.dtype)

    def uniform(self, lo: Any, hi: Any, size):
        return lo + (hi - lo) * self.random(size)

    def state(self) -> Any:
        return self.gen.get_state()

    def set_state(self, state: Any) -> None:
        self.gen.set_state(state)


class MujocoBackend:
    """N simulations in ``mujoco.batch.Batch`` (one C call per policy step, a thread pool)."""

    name = "mujoco"

    def __init__(self, model: mujoco.MjModel, num_envs: int, threads: int = 0, device: str | None = None) -> None:
        import mujoco.batch

        if device not in (None, "cpu"):
            raise BackendError(f"the mujoco backend runs on the CPU; device {device!r} needs --backend warp")
        self.model = model
        self.num_envs = int(num_envs)
        self.device = "cpu"
        self.xp = namespace(np.empty(0))
        self.dtype = np.float64
        self.batch = mujoco.batch.Batch(model, nsim=self.num_envs, nthread=threads)
        b = self.batch
        self.qpos, self.qvel, self.ctrl = b.bind("qpos"), b.bind("qvel"), b.bind("ctrl")
        self.qacc_warmstart = b.bind("qacc_warmstart")
        self.sensordata = b.bind("sensordata")
        self.site_xpos = b.bind("site_xpos")
        self.subtree_com = b.bind("subtree_com")
        self.actuator_force = b.bind("actuator_force")

    def asarray(self, x: Any, dtype=None) -> np.ndarray:
        """``x`` as this backend's array (numpy; float64 unless ``dtype``)."""
        return np.asarray(x, dtype=self.dtype if dtype is None else dtype)

    def to_numpy(self, x: Any) -> np.ndarray:
        return np.asarray(x)

    def rng(self, gen: np.random.Generator) -> NumpyRng:
        """The per-step random numbers: ``gen`` itself (the construction's stream continues)."""
        return NumpyRng(gen)

    def step(self, nstep: int) -> None:
        self.batch.step(nstep=int(nstep))

    def set_params(
        self, friction: np.ndarray, body_mass: np.ndarray, body_inertia: np.ndarray, dof_armature: np.ndarray | None
    ) -> None:
        """Per-simulation sliding friction of every geom (N,), body masses (N, nbody), inertias
        (N, nbody, 3) and, unless None, joint armature (N, nv); then ``mj_setConst`` each."""
        b = self.batch
        fr = b.expand("geom_friction")
        fr[:, :, 0] = friction[:, None]  # contact friction = max of the pair: every geom gets mu
        b.expand("body_mass")[:] = body_mass
        b.expand("body_inertia")[:] = body_inertia
        if dof_armature is not None:
            b.expand("dof_armature")[:] = dof_armature
        b.set_const()

    def close(self) -> None:
        self.batch = None


class WarpBackend:
    """N worlds of MuJoCo Warp on a Warp device, their state as zero-copy torch tensors.

    Args:
        model: the compiled model.
        num_envs: N worlds.
        device: Warp device ("cpu", "cuda", "cuda:K"); default "cuda" when a GPU is
            present, else "cpu".
        contacts_per_world: contact capacity per world (``naconmax`` = N x this).
        constraints_per_world: constraint-row capacity per world (``njmax``).

    On CUDA, torch is set to work on Warp's stream of the device (so the env's tensor code
    and the physics kernels are ordered without synchronising), and the ``nstep`` physics
    steps of a policy step are captured once in a CUDA graph and replayed (re-captured after
    :meth:`set_params`, which replaces model arrays); on the CPU device they are launched as
    kernels.
    """

    name = "warp"

    def __init__(
        self,
        model: mujoco.MjModel,
        num_envs: int,
        threads: int = 0,
        device: str | None = None,
        contacts_per_world: int = 48,
        constraints_per_world: int = 256,
    ) -> None:
        try:
            import torch
            import warp as wp

            wp.config.quiet = True  # no banner
            wp.config.log_level = wp.LOG_WARNING  # no per-module load lines
            import mujoco_warp as mjw
        except ImportError as e:  # pragma: no cover - depends on the installation
            raise BackendError(f"--backend warp needs mujoco-warp (pip install 'gaitopt[warp]'): {e}") from None
        wp.init()
        if device is None:
            device = "cuda" if wp.is_cuda_available() else "cpu"
        try:
            self.wp_device = wp.get_device(device)
        except (RuntimeError, ValueError) as e:
            raise BackendError(f"unknown or unavailable Warp device {device!r}: {e}") from None
        self.mjw, self.wp, self.torch = mjw, wp, torch
        self.model = model
        self.num_envs = N = int(num_envs)
        self.device = str(self.wp_device)  # torch device name: "cpu" or "cuda:K"
        self.dtype = torch.float32
        with wp.ScopedDevice(self.wp_device):
            self.m = mjw.put_model(model)
            data = mujoco.MjData(model)
            mujoco.mj_forward(model, data)
            self.d = mjw.put_data(
                model, data, nworld=N, naconmax=N * int(contacts_per_world), njmax=int(constraints_per_world)
            )
        if self.wp_device.is_cuda:
            # torch works on Warp's stream of the device: env code and physics kernels stay ordered
            torch.cuda.set_stream(wp.stream_to_torch(self.wp_device.stream))
        #: replay the physics steps of a policy step as one CUDA graph (needs Warp's memory pool)
        self.use_graph = self.wp_device.is_cuda and wp.is_mempool_enabled(self.wp_device)
        t = wp.to_torch
        d = self.d
        self.qpos, self.qvel, self.ctrl = t(d.qpos), t(d.qvel), t(d.ctrl)
        self.qacc_warmstart = t(d.qacc_warmstart)
        self.sensordata = t(d.sensordata)
        self.site_xpos = t(d.site_xpos)
        self.subtree_com = t(d.subtree_com)
        self.actuator_force = t(d.actuator_force)
        self.xp = namespace(self.qpos)
        self._graphs: dict[int, Any] = {}

    def asarray(self, x: Any, dtype=None):
        """``x`` as a torch tensor on the Warp device (float32 unless ``dtype``)."""
        if dtype is None:
            dtype = self.dtype
        elif not isinstance(dtype, self.torch.dtype):
            dtype = {
                np.dtype(np.int64): self.torch.int64,
                np.dtype(np.bool_): self.torch.bool,
                np.dtype(np.float64): self.dtype,
                np.dtype(np.float32): self.torch.float32,
            }[np.dtype(dtype)]
        if isinstance(x, self.torch.Tensor):
            return x.to(device=self.device, dtype=dtype)
        return self.torch.tensor(np.asarray(x), device=self.device).to(dtype)

    def to_numpy(self, x: Any) -> np.ndarray:
        return x.detach().cpu().numpy() if isinstance(x, self.torch.Tensor) else np.asarray(x)

    def rng(self, gen: np.random.Generator) -> TorchRng:
        """The per-step random numbers: a torch generator on the device, seeded from ``gen``."""
        return TorchRng(int(gen.integers(2**62)), self.device, self.dtype)

    def _launch(self, nstep: int) -> None:
        for _ in range(nstep):
            self.mjw.step(self.m, self.d)

    def step(self, nstep: int) -> None:
        wp = self.wp
        with wp.ScopedDevice(self.wp_device):
            if not self.use_graph:
                self._launch(nstep)
                return
            graph = self._graphs.get(nstep)
            if graph is None:
                enabled = gc.isenabled()
                gc.disable()  # a finaliser run during the capture would be recorded into the graph
                try:
                    with wp.ScopedCapture() as capture:
                        self._launch(nstep)
                finally:
                    if enabled:
                        gc.enable()
                graph = self._graphs[nstep] = capture.graph
            wp.capture_launch(graph)

    def set_params(
        self, friction: np.ndarray, body_mass: np.ndarray, body_inertia: np.ndarray, dof_armature: np.ndarray | None
    ) -> None:
        """As :meth:`MujocoBackend.set_params`: per-world copies of the model fields (Warp indexes a
        field with a leading dimension of N per world), then ``mujoco_warp.set_const``."""
        wp, m, N = self.wp, self.m, self.num_envs
        with wp.ScopedDevice(self.wp_device):
            fr = np.repeat(self.model.geom_friction[None], N, axis=0)
            fr[:, :, 0] = friction[:, None]
            m.geom_friction = wp.array(fr.astype(np.float32), dtype=wp.vec3)
            m.body_mass = wp.array(np.asarray(body_mass, np.float32), dtype=float)
            m.body_inertia = wp.array(np.asarray(body_inertia, np.float32), dtype=wp.vec3)
            if dof_armature is not None:
                m.dof_armature = wp.array(np.asarray(dof_armature, np.float32), dtype=float)
            # the constants set_const derives from them get a world dimension too
            for name in ("body_subtreemass", "dof_invweight0", "body_invweight0", "actuator_acc0", "tendon_invweight0"):
                a = getattr(m, name, None)
                if a is None or a.shape[0] == N:
                    continue
                host = a.numpy()
                setattr(m, name, wp.array(np.repeat(host[:1], N, axis=0), dtype=a.dtype))
            self.mjw.set_const(m, self.d)
        self._graphs.clear()

    def close(self) -> None:
        self._graphs.clear()
        self.d = self.m = None


def make_backend(name: str, model: mujoco.MjModel, num_envs: int, threads: int = 0, device: str | None = None):
    """The physics backend ``name`` ("mujoco" or "warp") for ``num_envs`` simulations of ``model``."""
    if name == "mujoco":
        return MujocoBackend(model, num_envs, threads, device)
    if name == "warp":
        return WarpBackend(model, num_envs, threads, device)
    raise BackendError(f"unknown backend {name!r}; choose one of {', '.join(BACKENDS)}")
