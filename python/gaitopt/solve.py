"""``gaitopt solve``: one periodic walking gait for a commanded (vx, vy).

The C++ core (:class:`gaitopt._core.GaitProblem`) builds and solves the HZD collocation
NLP; this module turns command-line options into :class:`GaitOptions`, makes the
cold-start guess (:func:`gaitopt.guess.walking_guess`) or reads a warm start, prints the
summary (paper Eq. 3-5 cost of transport included), verifies the gait independently
(:mod:`gaitopt.verify`) and writes it (:func:`gaitopt.gaits.writer.write_gait`) only if it converged.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import NamedTuple

import h5py
import numpy as np

from gaitopt.gaits.content import check_content
from gaitopt.gaits.library import GaitLibrary, bundled_library
from gaitopt.gaits.mirror import mirror_gait
from gaitopt.gaits.reader import read_gait
from gaitopt.gaits.schema import GaitFileError, LibraryError, cell_is_valid
from gaitopt.guess import walking_guess
from gaitopt.integrity import IntegrityError
from gaitopt.problem import (  # noqa: F401 - re-exported
    FORMULATION_OPTIONS,
    OPTION_DESCRIPTORS,
    OPTION_FLAGS,
    STORED_OPTIONS,
    make_options,
    make_problem,
    options_dict,
)
from gaitopt.robot.spec import RobotSpec


class LibraryStart(NamedTuple):
    """The start of a single solve from a library cell (:func:`library_start`).

    ``guess``: the cell's trajectories (None: no usable cell; ``label`` says why);
    ``warm``: the cell's primal-dual point when the library keeps it and the cell is of the
    command's NLP variant (else None); ``direct``: the cell is of the same kind (one-step or
    two-domain) as the command's variant, so its trajectories start that variant without
    pre-solves; ``label``: which cell, for the summary's ``start`` line.
    """

    guess: list | None
    warm: object | None
    direct: bool
    label: str


def check_library(path: str, spec: RobotSpec) -> None:
    """Refuse, before a solve, a ``--library`` file that cannot start it: missing, not HDF5
    (e.g. truncated), not a gait library, made for another robot model, a malformed
    ``/reference`` (:meth:`GaitLibrary.open`), content that does not match its hash
    (:func:`gaitopt.gaits.content.check_content`), or no ``/cells``.  Raises :class:`LibraryError`
    (one line)."""
    GaitLibrary.open(path, robot_hash=spec.model_hash)
    try:
        check_content(path)  # a hashless (legacy) library passes
    except IntegrityError as e:
        raise LibraryError(str(e)) from None
    try:
        with h5py.File(path, "r") as f:
            if "cells" not in f or not len(f["cells"]):
                raise LibraryError(f"{path!r} has no /cells (nothing to start a solve from)")
    except OSError as e:
        raise LibraryError(f"{path!r} is unreadable: {e}") from None


def library_start(
    core, spec: RobotSpec, opts, problem, vx: float, vy: float, path: str | None = None, strict: bool = False
) -> LibraryStart:
    """The start of a single solve from the nearest valid cell of a gait library (default: the
    robot's bundled one) made for the same robot and formulation.

    Cells of the command's NLP variant (``problem.variant_for(vx, vy)``: one-step or
    two-domain, phase, direction) come first; among them (or, if there is none, among all
    valid cells) the nearest in (vx, vy).  A cell stored with its primal-dual point starts
    Ipopt from that point (``warm``; the same command: a few iterations, a neighbour: the
    library build's continuation step); a mirrored cell (stored by reference) or a slim
    library gives its trajectories only.

    ``strict`` (an explicit ``--library``, whose content hash :func:`check_library` has
    checked): a file that cannot be read is an error (:class:`LibraryError`, one line), not a
    fall-back to the cold start; a library made with other formulation options still falls
    back (the label says why).  Not strict (the bundled library): a file whose content does
    not match its hash falls back too, the label naming it.
    """
    path = path or bundled_library(spec.robot_dir)
    if path is None:
        return LibraryStart(None, None, False, "no bundled library")
    if not strict:
        try:
            check_content(path)  # a hashless (legacy) library passes
        except IntegrityError as e:
            return LibraryStart(None, None, False, str(e))
    want = options_dict(opts)
    want_variant = problem.variant_for(vx, vy) if problem is not None else None
    variant = str(want_variant) if want_variant is not None else None
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("robot_hash") != spec.model_hash:
                return LibraryStart(None, None, False, f"{path} was made for another robot model")
            built = json.loads(f.attrs.get("build_options", "{}"))
            diff = [k for k in FORMULATION_OPTIONS if k in want and str(built.get(k)) != str(want[k])]
            if diff:
                return LibraryStart(None, None, False, f"{path} was built with other options ({', '.join(diff[:3])})")
            best, best_key = None, (True, np.inf)
            for key, c in f["cells"].items():
                a = c.attrs
                if not cell_is_valid(a):
                    continue
                d = (float(a["vx"]) - vx) ** 2 + (float(a["vy"]) - vy) ** 2
                rank = (str(a.get("variant", "")) != variant, d)
                if rank < best_key:
                    best, best_key = key, rank
    except (OSError, KeyError, ValueError) as e:
        if strict:
            raise LibraryError(f"{path!r} is unreadable: {type(e).__name__}: {' '.join(str(e).split())}") from None
        return LibraryStart(None, None, False, f"{path}: {e}")
    if best is None:
        return LibraryStart(None, None, False, f"{path} has no valid cell")
    try:
        gait = read_gait(path, cell=best, spec=spec)
    except GaitFileError as e:
        if strict:
            raise
        return LibraryStart(None, None, False, str(e))
    warm, guess = warm_from_gait(core, gait)
    if warm is not None and (variant is None or str(warm.variant) != variant):
        warm = None
    same_kind = (
        bool(gait.get("variant"))
        and want_variant is not None
        and core.Variant(str(gait["variant"])).domains == want_variant.domains
    )
    what = "primal-dual point" if warm is not None else "trajectories"
    label = f"library cell ({float(gait['vx']):+.2f}, {float(gait['vy']):+.2f}), its {what}, of {path}"
    return LibraryStart(guess, warm, same_kind, label)


def guess_step_time(opts, vx: float, step_time: float | None = None, vy: float = 0.0) -> float:
    """Step duration of a cold-start guess: ``step_time`` if given, else the middle of the
    command's window (``GaitOptions.step_time_bounds``: the walk ratio in the human style)."""
    if step_time is not None:
        return float(step_time)
    lo, hi = opts.step_time_bounds(vx, vy)
    return 0.5 * (lo + hi)


def guess_for(core, spec: RobotSpec, vx: float, vy: float, nodes: int, step_time: float):
    """Cold-start guess: the heuristic walking pattern through QP inverse kinematics."""
    # A robot without roll joints (the planar test biped) cannot sway its pelvis sideways.
    sway = 0.02 if any("roll" in n for n in spec.joint_names) else 0.0
    g = walking_guess(spec, vx, vy, step_time, max(nodes, 8), sway=sway)
    return [core.DomainGuess(g[d]["t"], g[d]["q"], g[d]["v"], g[d]["a"]) for d in ("domain0", "domain1")]


def warm_from_gait(core, gait: Mapping):
    """(warm GaitResult or None, trajectory guess) from a gait dict read from a file."""
    guess = [
        core.DomainGuess(
            np.asarray(gait[d]["t"]), np.asarray(gait[d]["q"]), np.asarray(gait[d]["v"]), np.asarray(gait[d]["a"])
        )
        for d in ("domain0", "domain1")
    ]
    warm = None
    s = gait.get("solver")
    if s and all(k in s for k in ("variant", "x", "lam_g", "lam_x")):
        warm = core.GaitResult()
        warm.variant = str(s["variant"])  # the stored text, parsed once here
        warm.x = list(np.asarray(s["x"], dtype=float))
        warm.lam_g = list(np.asarray(s["lam_g"], dtype=float))
        warm.lam_x = list(np.asarray(s["lam_x"], dtype=float))
        warm.vx, warm.vy = float(gait.get("vx", 0.0)), float(gait.get("vy", 0.0))
    return warm, guess


def result_to_gait(res, spec: RobotSpec) -> dict:
    """The gait dict of :mod:`gaitopt.gaits` from a core GaitResult."""
    doms = {}
    for name, d in zip(("domain0", "domain1"), res.domains):
        dom = {
            "t": np.asarray(d.t),
            "q": np.asarray(d.q),
            "v": np.asarray(d.v),
            "a": np.asarray(d.a),
            "u": np.asarray(d.u),
            "wrench": np.asarray(d.wrench),
            "bezier": np.asarray(d.bezier),
            "output_joints": np.asarray(d.output_joints),
            "stance": d.stance,
            "phase_type": d.phase_type,
            "phase_min": d.phase_min,
            "phase_max": d.phase_max,
            "impact": {
                "v_minus": np.asarray(d.v_minus),
                "v_plus": np.asarray(d.v_plus),
                "impulse": np.asarray(d.impulse),
            },
        }
        if len(d.t_mid):
            dom.update(
                {
                    "t_mid": np.asarray(d.t_mid),
                    "q_mid": np.asarray(d.q_mid),
                    "v_mid": np.asarray(d.v_mid),
                    "a_mid": np.asarray(d.a_mid),
                    "u_mid": np.asarray(d.u_mid),
                    "wrench_mid": np.asarray(d.wrench_mid),
                }
            )
        doms[name] = dom
    return {
        "vx": res.vx,
        "vy": res.vy,
        "status": res.status,
        "valid": bool(res.success),
        "reason": "" if res.success else f"{res.status}; worst constraint {res.worst_constraint}",
        "period": res.period,
        "iterations": res.iterations,
        "solve_time": res.solve_time,
        "eval_time": res.eval_time,
        "objective": res.objective,
        "max_violation": res.max_violation,
        "worst_constraint": res.worst_constraint,
        "two_domain": bool(res.two_domain),
        "variant": str(res.variant),
        "solver": {
            "variant": str(res.variant),
            "x": np.asarray(res.x),
            "lam_g": np.asarray(res.lam_g),
            "lam_x": np.asarray(res.lam_x),
        },
        **doms,
    }


def mirrored_result(gait: Mapping, spec: RobotSpec) -> dict:
    """The gait of (vx, -vy) from a solved gait of (vx, vy), by the robot's mirror map
    (:func:`gaitopt.gaits.mirror.mirror_gait`, as the library's vy < 0 cells), keeping the
    solve's statistics.  The solver's primal-dual point (of the unmirrored NLP) is dropped."""
    out = mirror_gait(gait, spec)
    for k in ("status", "iterations", "solve_time", "eval_time", "objective", "max_violation", "worst_constraint"):
        out[k] = gait[k]
    return out


#: How the summary names GaitResult.derivatives.
DERIVATIVES = {
    "compiled": "from compiled node kernels",
    "vm": "in CasADi's VM",
    "vm-split": "from node kernels in CasADi's VM",
}


def summary_lines(res, metrics: Mapping | None, kernel_hint: bool = False, mirrored: bool = False) -> list[str]:
    """Human-readable summary of a solve (kernel_hint: say how to compile the kernels;
    mirrored: the gait is the mirror of the solve, :func:`mirrored_result`)."""
    ev = res.eval_time / res.solve_time if res.solve_time > 0 else math.nan
    vy = -res.vy if mirrored else res.vy
    lines = [f"command      vx = {res.vx:+.3f} m/s, vy = {vy + 0.0:+.3f} m/s  (variant {res.variant})"]
    if mirrored:
        lines.append(
            f"mirror       the gait of (vx, vy) = ({res.vx:+.3f}, {res.vy:+.3f}) mirrored left-right "
            "(as the library's vy < 0 cells; --no-mirror solves the command itself)"
        )
    lines += [
        f"status       {res.status}{'' if res.success else '  (FAILED)'}",
        f"iterations   {res.iterations}"
        + ("  (warm start stalled, retried with a larger barrier parameter; both counted)" if res.retried else ""),
        f"wall time    {res.solve_time:.2f} s  (function evaluation {100 * ev:.0f}%, derivatives "
        f"{DERIVATIVES.get(res.derivatives, res.derivatives)}"
        + ("; --derivatives compiled builds faster kernels once" if kernel_hint else "")
        + ")",
        f"build        {res.build_time:.2f} s  (NLP variants, their derivatives and Ipopt instances)",
        f"objective    {res.objective:.6g}",
        f"violation    {res.max_violation:.2e}  (worst: {res.worst_constraint})",
    ]
    if metrics:
        m = metrics
        lines += [
            f"step         length {m['step_length']:.3f} m, width {m['step_width']:.3f} m,"
            f" period {m['period']:.3f} s (cycle of two steps)",
            f"CoT          C_et = {m['C_et']:.3f}, C_mt = {m['C_mt']:.3f}  (paper Eq. 3-5; human 0.2 / 0.05)",
            "peak |tau|/limit  " + ", ".join(f"{g} {v:.2f}" for g, v in m["peak_torque_ratio"].items()),
            f"friction use {m['peak_friction_use']:.2f} of mu (peak over the stance nodes)",
        ]
    return lines
