"""``gaitopt library``: solve a whole grid of commands into one gait library file.

Modules by concern: :mod:`~gaitopt.libbuild.grid` (the ``--vx``/``--vy`` grid, cell names),
:mod:`~gaitopt.libbuild.plan` (the continuation tree), :mod:`~gaitopt.libbuild.tasks` (one
cell in a worker: solve or mirror, verify, store), :mod:`~gaitopt.libbuild.engines` (local,
process, dask, ray), :mod:`~gaitopt.libbuild.store` (the resumable cell store),
:mod:`~gaitopt.libbuild.scheduler` (the build loop), :mod:`~gaitopt.libbuild.progress`,
:mod:`~gaitopt.libbuild.assembly` (the library file from the store) and
:mod:`~gaitopt.libbuild.coverage` (the report).  The names below are re-exported.

Design (docs/gait-format.md, section "Library build"):

* **Grid.** ``--vx A:B:STEP`` / ``--vy A:B:STEP`` (inclusive; or a single value, or a comma
  list); the default is the paper's grid, vx -1.0..1.0 and vy -0.4..0.4 in 0.1 m/s steps
  (21 x 9 = 189 commands).
* **Continuation.** Only the vy >= 0 half is solved (the vy < 0 half is the mirror image,
  :func:`gaitopt.gaits.mirror.mirror_gait`, when the grid holds -vy).  The solved cells form a shortest-path tree
  from the cell nearest (0, 0) (in-place stepping) over the 4-neighbour grid (Dijkstra):
  an edge between cells of the same NLP variant costs 1 (primal-dual warm start, cheap), as
  does an edge from a one-step cell to a two-domain cell of the same phase (the one-step
  gait's lift is a primal-dual point of the two-domain problem); any other edge across
  variants (time <-> state phase) costs :data:`~gaitopt.libbuild.plan.CROSS_VARIANT_COST` (only the neighbour's
  trajectories can serve as the initial guess).  A cell is solved
  once its tree parent has finished; it starts from its best converged neighbour (the tree
  parent, else a same-variant neighbour, else any neighbour's trajectories) or, with none,
  from the cold heuristic guess.  A failed start is retried once from the cold guess.
* **Parallel.** The scheduler (this process) dispatches ready cells to ``--jobs`` workers;
  each worker process keeps its ``GaitProblem`` (all variants it has built, their Ipopt
  instances) alive across cells.  Engines: ``local`` (in this process; ``--jobs 1``),
  ``process`` (``concurrent.futures``, spawn), ``dask`` (``distributed.LocalCluster``, or a
  running scheduler with ``--scheduler ADDR``) and ``ray`` (if importable; untested here).
* **Resumable store.** Every finished cell is written atomically (temp + ``os.replace``,
  :func:`gaitopt.gaits.writer.write_gait`) to ``<output>.cells/<name>.h5``; a failed cell to
  ``<name>.failed.json``.  The store's ``manifest.json`` pins the robot hash and the solver
  options; a restart skips every stored cell, removes stray temp files, and a lock file
  keeps two builds off one store.  The library file is assembled from the store at the end,
  atomically (:func:`~gaitopt.libbuild.assembly.assemble_library`): mirrored cells by reference to their source cell,
  the solver's primal-dual points optional (``--slim`` leaves them out; the store keeps them).
* **Verified.** A cell is stored as ``ok`` only if :func:`gaitopt.verify.verify_gait`
  passes; otherwise it is recorded as failed with the reason.
"""

from gaitopt.libbuild.assembly import assemble_library
from gaitopt.libbuild.coverage import coverage_table
from gaitopt.libbuild.engines import available_engines
from gaitopt.libbuild.grid import DEFAULT_VX, DEFAULT_VY, GridError, cell_name, parse_grid
from gaitopt.libbuild.plan import CROSS_VARIANT_COST, plan_tree
from gaitopt.libbuild.scheduler import BuildConfig, BuildResult, build_library
from gaitopt.libbuild.store import LOCK, MANIFEST, BuildError, store_dir
from gaitopt.libbuild.tasks import mirror_cell_task, solve_cell_task

__all__ = [
    "parse_grid",
    "GridError",
    "cell_name",
    "plan_tree",
    "BuildConfig",
    "BuildResult",
    "BuildError",
    "build_library",
    "assemble_library",
    "solve_cell_task",
    "mirror_cell_task",
    "available_engines",
    "coverage_table",
    "store_dir",
    "CROSS_VARIANT_COST",
    "DEFAULT_VX",
    "DEFAULT_VY",
    "LOCK",
    "MANIFEST",
]
