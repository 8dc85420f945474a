"""Naturalness metrics of a steady walk (computed on the measurement window of a Walk trial).

* ``ref_rmse``: RMSE [rad] of the joints against the gait library reference at
  the controller's phase and the command (NaN without a library or a phase);
* ``ref_dtw``: DTW distance [rad] between the measured and the reference joint
  trajectories (phase-free alignment; the reference is sampled over the same
  number of cycles at the library frequency from phase 0);
* ``symmetry_rmse``: RMSE [rad] between q(t) and the mirrored q(t + T/2)
  (left/right swapped, roll/yaw negated): 0 for a perfectly symmetric gait;
* ``arm_leg_phase_deg``: phase of the left shoulder pitch relative to the right
  hip pitch at the gait frequency (human: ~0 deg, the arm swings forward with
  the opposite leg; both joints are pitch about +y, negative forward), and the
  shoulder swing amplitude ``arm_swing_amp`` [rad];
* ``sparc``: spectral arc length of the horizontal CoM speed (> -2 is smooth);
  ``ldlj``: log dimensionless jerk of the joint velocities;
* ``hf_share``: share of the joint velocities' power at >= 10 Hz (:func:`eval.stats.high_frequency_share`):
  chatter, targets that alternate between control steps, which the smoothness figures above miss;
* ``steps`` (touchdowns: rising edges of the contact flags without phases under 0.1 s) and
  ``gait_period`` [s] = 2 / step rate;
* the figures of :mod:`gaitopt.gaits.naturalness` (the same code and human data as the gait
  library's): ``pelvis_roll_p2p``, ``pelvis_yaw_p2p``, ``pelvis_pitch_p2p``, ``torso_*``,
  ``shoulder_abduction_max``, ``hip_yaw_max``, ``swing_knee_peak_flexion``, ``step_length``,
  ``cadence``, ``walk_ratio``, ``step_width``, ``shoulder_hip_correlation``, ``hip_rms``,
  ``knee_rms``, ``ankle_rms``, the Gait Profile Score ``gps`` with ``gps_left`` /
  ``gps_right`` and the per-variable ``gvs_<side>_<variable>`` [deg] (:mod:`gaitopt.gaits.gps`;
  MCID 1.6 deg), and ``targets_met`` / ``targets_judged`` (its ``TARGETS`` at the walk's
  command).
"""

from __future__ import annotations

import numpy as np

from eval import stats
from gaitopt.gaits import naturalness as N


def touchdowns(contact: np.ndarray, fs: float) -> int:
    """Number of touchdowns of (K, 2) contact flags sampled at ``fs`` [Hz], both feet, on the
    debounced flags of :func:`gaitopt.gaits.naturalness.debounce_contact` (the figures' events)."""
    c = N.debounce_contact(np.asarray(contact) > 0.5, np.arange(len(contact)) / fs)
    return int(sum(len(N.touchdowns(c, f)) for f in (0, 1)))


def human_figures(robot, log: dict, fs: float, vx: float) -> dict:
    """The gaitopt.gaits.naturalness figures of a walk window (None where not measurable)."""
    q = np.asarray(log["q"], float)
    t = np.arange(len(q)) / fs if "t" not in log else np.asarray(log["t"], float)
    soles = np.asarray(log.get("soles", np.full((len(q), 2, 3), np.nan)), float)
    if not np.all(np.isfinite(soles)):
        return {}
    m = N.naturalness(
        t,
        q,
        list(robot.joint_names),
        np.asarray(log["base_quat"], float),
        soles,
        np.asarray(log["contact"], float) > 0.5,
    )
    res = [r for r in N.check_targets(m, vx, 0.0, N.robot_targets(robot)) if r.applies]
    figures = {**m.as_dict(), **m.gps_dict()}
    out = {k: (float(v) if np.isfinite(v) else None) for k, v in figures.items() if k not in ("steps", "cycles")}
    out["targets_met"] = int(sum(r.passed for r in res))
    out["targets_judged"] = len(res)
    return out


def metrics(robot, log: dict, ctrl, library: str | None, fs: float, distance: float, vx: float) -> dict:
    """Naturalness metrics of a window ``log`` (arrays as from run_episode); see the module docstring."""
    from eval.experiments.common import get_library

    q = np.asarray(log["q"], float)
    K = len(q)
    dur = K / fs
    out: dict = {}
    steps = touchdowns(log["contact"], fs)
    out["steps"] = steps
    out.update(human_figures(robot, log, fs, vx))
    freq = float(getattr(ctrl, "frequency", np.nan))
    if not np.isfinite(freq) and steps >= 2:
        freq = steps / dur / 2.0
    out["gait_period"] = 1.0 / freq if np.isfinite(freq) and freq > 0 else None
    lib = get_library(library)
    names = list(robot.joint_names)
    if lib is not None:
        cols = np.array([list(lib.joint_names).index(n) for n in names])
        phase = np.asarray(log["phase"], float)
        if np.all(np.isfinite(phase)):
            ref = lib.reference(phase, np.full(K, vx), np.zeros(K))
            out["ref_rmse"] = float(stats.rmse(q, np.asarray(ref.q)[:, cols]))
        else:
            out["ref_rmse"] = None
        f_lib = float(lib.frequency(np.array([vx]), np.array([0.0]))[0])
        t = np.arange(K) / fs
        ref2 = lib.reference(np.mod(t * f_lib, 1.0), np.full(K, vx), np.zeros(K))
        stride = max(1, K // 150)
        out["ref_dtw"] = stats.dtw_distance(q[::stride], np.asarray(ref2.q)[::stride, cols])
    else:
        out["ref_rmse"] = out["ref_dtw"] = None
    if out["gait_period"] is not None:
        shift = int(round(out["gait_period"] / 2 * fs))
        if 0 < shift < K - 2:
            qm = np.array([robot.mirror(x) for x in q[shift:]])
            out["symmetry_rmse"] = float(stats.rmse(q[:-shift], qm))
        else:
            out["symmetry_rmse"] = None
        ls = names.index("left_shoulder_pitch")
        rh = names.index("right_hip_pitch")
        ph_s, amp_s = stats.fundamental_phase(q[:, ls], fs, freq)
        ph_h, _ = stats.fundamental_phase(q[:, rh], fs, freq)
        out["arm_leg_phase_deg"] = float(np.degrees(stats.wrap_angle(ph_s - ph_h)))
        out["arm_swing_amp"] = amp_s
    else:
        out["symmetry_rmse"] = out["arm_leg_phase_deg"] = out["arm_swing_amp"] = None
    speed = np.linalg.norm(np.asarray(log["com_vel"])[:, :2], axis=1)
    out["sparc"] = stats.sparc(speed, fs)
    out["ldlj"] = stats.log_dimensionless_jerk(np.asarray(log["dq"]), fs)
    out["hf_share"] = stats.high_frequency_share(np.asarray(log["dq"]), fs)
    return out
