"""The Gait Profile Score (gaitopt.gaits.gps; Baker et al. 2009) on walks whose answers are
known: the normative legs score 0, a known offset of d degrees in one of the N Gait Variable
Scores gives d / sqrt(N), and cycles of any length are time-normalised to the cycle."""

from __future__ import annotations

import math
import os
import sys

import numpy as np
import pytest

from gaitopt.gaits import gps as G
from gaitopt.gaits import naturalness as N

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_naturalness import NAMES, J, walk

VARS = tuple(N.SAGITTAL)  # the curves of robots/human_walking.yaml


def _norms():
    out = {}
    for v in VARS:
        pct, mean, _ = N.normative_curve(v)
        out[v] = mean[pct < 100]
    return out


def test_the_variables_are_the_human_data_curves():
    data = N.load_human_data()
    assert set(VARS) == {k for k in data["curves"] if k != "percent"}
    assert G.MCID_DEG == 1.6


def test_gvs_and_gps_definitions():
    norms = _norms()
    P = len(norms["knee_flexion"])
    same = {s: {v: norms[v][None] for v in VARS} for s in G.SIDES}
    p = G.gait_profile_score(same, norms)
    assert p.gps == 0 and p.gps_left == 0 and p.gps_right == 0 and len(p.gvs) == 6
    # GVS is an RMS over the cycle: +d on half the points, -d on the others gives d
    d = 4.0
    x = norms["hip_flexion"] + d * np.where(np.arange(P) % 2 == 0, 1.0, -1.0)
    assert G.gait_variable_score(x, norms["hip_flexion"]) == pytest.approx(d)
    # a linear ramp 0..a over the P points: RMS sqrt(mean(ramp^2))
    ramp = np.linspace(0, 6.0, P)
    assert G.gait_variable_score(norms["knee_flexion"] + ramp, norms["knee_flexion"]) == pytest.approx(
        math.sqrt(np.mean(ramp**2))
    )
    # several cycles pool their points: the RMS of the per-cycle GVSs
    two = np.stack([norms["knee_flexion"] + 3.0, norms["knee_flexion"] - 4.0])
    assert G.gait_variable_score(two, norms["knee_flexion"]) == pytest.approx(math.sqrt((9 + 16) / 2))
    with pytest.raises(ValueError):
        G.gait_variable_score(np.zeros(P + 1), norms["knee_flexion"])
    # GPS = sqrt(mean GVS^2): GVSs 3 and 4 on two variables of one side, the rest 0
    curves = {s: {v: norms[v].copy() for v in VARS} for s in G.SIDES}
    curves["left"]["hip_flexion"] = norms["hip_flexion"] + 3.0
    curves["left"]["ankle_dorsiflexion"] = norms["ankle_dorsiflexion"] - 4.0
    p = G.gait_profile_score(curves, norms)
    assert p.gvs["left_hip_flexion"] == pytest.approx(3.0)
    assert p.gvs["left_ankle_dorsiflexion"] == pytest.approx(4.0)
    assert p.gps == pytest.approx(math.sqrt(25 / 6))
    assert p.gps_left == pytest.approx(math.sqrt(25 / 3)) and p.gps_right == 0
    # a missing side is left out; nothing at all: NaN
    p = G.gait_profile_score({"left": curves["left"]}, norms)
    assert p.gps == pytest.approx(p.gps_left) and math.isnan(p.gps_right)
    assert math.isnan(G.gait_profile_score({}, norms).gps)


def test_normative_walk_scores_zero():
    t, q, quat, soles, contact = walk(period=1.0, dt=0.005, human_legs=True)
    m = N.naturalness(t, q, NAMES, quat, soles, contact)
    assert m.gps < 1e-9 and m.profile.cycles == {"left": 3, "right": 3}
    assert set(m.gps_dict()) == {"gps", "gps_left", "gps_right"} | {f"gvs_{s}_{v}" for s in G.SIDES for v in VARS}
    assert "GPS 0.0 deg" in N.summary_line(m, 0.5, 0.0)
    assert N.naturalness_attrs(m, 0.5, 0.0)["nat_gps"] == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("d", [2.0, 5.0])
def test_offset_of_d_degrees_on_one_of_k_gvs_gives_d_over_sqrt_k(d):
    t, q, quat, soles, contact = walk(period=1.0, dt=0.005, human_legs=True)
    # one variable of one leg: 1 of 6 GVSs
    q1 = q.copy()
    q1[:, J["left_knee_pitch"]] += np.radians(d)  # knee flexion positive = robot knee pitch positive
    m = N.naturalness(t, q1, NAMES, quat, soles, contact)
    assert m.profile.gvs["left_knee_flexion"] == pytest.approx(d, abs=1e-9)
    assert m.gps == pytest.approx(d / math.sqrt(6), abs=1e-9)
    assert m.profile.gps_left == pytest.approx(d / math.sqrt(3), abs=1e-9) and m.profile.gps_right < 1e-9
    # one variable of both legs: 2 of 6, d / sqrt(3); the hip's sign convention is flipped
    q2 = q.copy()
    for s in ("left", "right"):
        q2[:, J[f"{s}_hip_pitch"]] -= np.radians(d)  # robot hip pitch < 0 is flexion
    m2 = N.naturalness(t, q2, NAMES, quat, soles, contact)
    assert m2.gps == pytest.approx(d / math.sqrt(3), abs=1e-9)
    assert m2.profile.gvs["right_hip_flexion"] == pytest.approx(d, abs=1e-9)
    # every variable: d; and the GPS is the RMS of the per-variable RMS figures
    q3 = q.copy()
    for s in ("left", "right"):
        for joint, sgn in N.SAGITTAL.values():
            q3[:, J[f"{s}_{joint}"]] += sgn * np.radians(d)
    m3 = N.naturalness(t, q3, NAMES, quat, soles, contact)
    assert m3.gps == pytest.approx(d, abs=1e-9)
    assert m3.gps == pytest.approx(math.sqrt((m3.hip_rms**2 + m3.knee_rms**2 + m3.ankle_rms**2) / 3), abs=1e-9)
    assert (m3.gps > G.MCID_DEG) == (d > G.MCID_DEG)


@pytest.mark.parametrize("period,dt", [(1.3, 0.005), (0.8, 0.004), (1.234, 0.001)])
def test_cycles_of_any_duration_are_time_normalised(period, dt):
    """A walk on the norm at another cadence still scores ~0: each cycle is resampled to the
    percent points of its own duration.  What is left is the touchdown's timing error of up
    to one sample (the norm's steepest slope, ~3 deg per % of the cycle, times one sample's
    share of the cycle: <= 0.4 % here), plus linear interpolation between samples."""
    t, q, quat, soles, contact = walk(period=period, dt=dt, human_legs=True)
    m = N.naturalness(t, q, NAMES, quat, soles, contact)
    assert m.profile.cycles["left"] >= 3
    assert m.gps < 0.3, m.gps
    # the same walk with the legs' curves 10 % late scores far more: the 0 is not an accident
    shifted = walk(period=period, dt=dt, human_legs=True)[1]
    lag = int(round(0.1 * period / dt))
    shifted[lag:] = shifted[:-lag].copy()
    assert N.naturalness(t, shifted[: len(t)], NAMES, quat, soles, contact).gps > 5.0
    # a cycle 1.5x as long, resampled: the same curve
    x = np.sin(2 * np.pi * t / period)
    pct = np.arange(0, 100, 5.0)
    a = 0
    b = int(round(period / dt))
    c1 = G.normalise_cycle(t, x, a, b, pct)
    t2 = t * 1.5
    c2 = G.normalise_cycle(t2, x, a, b, pct)
    assert np.allclose(c1, c2) and np.allclose(c1, np.sin(2 * np.pi * pct / 100), atol=1e-3)
    with pytest.raises(ValueError):
        G.normalise_cycle(t, x, b, a, pct)


def test_a_time_shift_changes_the_gps_as_its_rms_says():
    """A delay of 5 % of the cycle in the hip of both legs: the hip GVSs are the norm's RMS
    against itself one point later; GPS = that / sqrt(3)."""
    dt = 0.005
    t, q, quat, soles, contact = walk(period=1.0, dt=dt, human_legs=True)
    lag = int(round(0.05 / dt))
    q3 = q.copy()
    for s in ("left", "right"):
        j = J[f"{s}_hip_pitch"]
        q3[lag:, j] = q[:-lag, j]
        q3[:lag, j] = q[-lag - 1 : -1, j]
    hip = _norms()["hip_flexion"]
    expected = math.sqrt(np.mean((np.roll(hip, 1) - hip) ** 2))
    m = N.naturalness(t, q3, NAMES, quat, soles, contact)
    assert m.profile.gvs["left_hip_flexion"] == pytest.approx(expected, rel=1e-6)
    assert m.gps == pytest.approx(expected / math.sqrt(3), rel=1e-6)
