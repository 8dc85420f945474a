"""The gait layer: the gait / gait-library HDF5 format and its query (imports only gaitopt.robot).

Modules:

* :mod:`~gaitopt.gaits.schema` -- format names, versions, fields, errors, attribute coding;
* :mod:`~gaitopt.gaits.writer` -- THE writer (:func:`~gaitopt.gaits.writer.write_gait`,
  :func:`~gaitopt.gaits.writer.write_library`, the parts a library assembly uses);
* :mod:`~gaitopt.gaits.reader` -- THE reader of a cell (:func:`~gaitopt.gaits.reader.read_gait`);
* :mod:`~gaitopt.gaits.library` -- :class:`~gaitopt.gaits.library.GaitLibrary`, the
  validated library with the vectorised reference query (RL, evaluation);
* :mod:`~gaitopt.gaits.reference` -- the dense phase-sampled reference of a gait;
* :mod:`~gaitopt.gaits.mirror` -- the gait for (vx, -vy) from the gait for (vx, vy);
* :mod:`~gaitopt.gaits.metrics` -- energy, cost of transport (C_et, C_mt), gait metrics;
* :mod:`~gaitopt.gaits.synthetic` -- analytic test libraries (``python -m gaitopt.gaits.synthetic``).

This ``__init__`` imports nothing: import the module you need.

A single gait (``gaitopt solve``) is a 1x1 library: root attributes, ``/joint_names``, ``/grid/vx``,
``/grid/vy``, the dense ``/reference`` arrays, plus the full solution under
``/cells/0_0`` (section "Cell contents" of ``docs/gait-format.md``).

The in-memory gait dict (argument of :func:`~gaitopt.gaits.writer.write_gait`, result of
:func:`~gaitopt.gaits.reader.read_gait`; nq = nv = 6 + n, n = number of joints, N nodes per domain):

* cell scalars: ``vx``, ``vy`` [m/s] (command), ``status`` (str; written as
  the library format's ``"ok"``/``"failed"`` from ``valid``, the given
  solver status, e.g. Ipopt's, is kept as ``solver_status``), ``reason``
  (str), ``period`` [s], ``iterations``, ``solve_time`` [s], ``objective``,
  ``max_violation``; optional ``eval_time``, ``worst_constraint``,
  ``two_domain`` (bool), ``variant``, ``valid`` (bool, default: ``status`` in
  :data:`~gaitopt.gaits.schema.SUCCESS_STATUS`) and any other scalar in ``extra`` (a dict);
* ``domain0`` (right stance), ``domain1`` (left stance), each a dict with
  ``t (N,)`` [s], ``q (N, nq)``, ``v (N, nv)``, ``a (N, nv)``, ``u (N, n)`` [N m],
  ``wrench (N, 6)`` (stance-sole contact wrench fx fy fz [N] mx my mz [N m]
  in the sole's LOCAL frame), optional Hermite-Simpson mid-points
  ``t_mid (N-1,)``, ``q_mid``, ``v_mid``, ``a_mid``, ``u_mid``, ``wrench_mid``,
  optional ``bezier (n_out, M+1)`` and ``output_joints (n_out,)`` (int
  indices into the n joints), attributes ``stance`` ("right"/"left"),
  ``phase_type`` ("state"/"time"), ``phase_min``, ``phase_max``, and
  ``impact``: ``{"v_minus" (nv,), "v_plus" (nv,), "impulse" (6,)}`` -- the
  impact that ENDS this domain, impulse at the NEW stance sole, LOCAL frame;
* optional ``solver``: the optimizer's primal/dual point for warm starts
  (``variant`` str, ``x``, ``lam_g``, ``lam_x`` 1-D arrays), under
  ``/cells/0_0/solver``;
* ``options``: solver options (``mu``, ``min_normal_force``, ``clearance``,
  ``collocation``, ``nodes``, ``degree``, ...); on write they are passed
  separately.

Times: each domain's ``t`` may start anywhere (absolute cycle time or 0); the
cycle is domain0 then domain1 with durations ``t[-1] - t[0]``, and the
period must equal their sum.
"""
