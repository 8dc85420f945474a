"""gaitopt.gaits.naturalness on hand-made walks whose answers are known, and on the bundled
library (against figures read off its raw trajectories)."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from gaitopt.gaits import naturalness as N
from gaitopt.robot.rotations import euler_zyx_to_quat_wxyz

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LIBRARY = os.path.join(ROOT, "robots", "humanoid23", "library.h5")
NAMES = [
    "left_hip_yaw",
    "left_hip_roll",
    "left_hip_pitch",
    "left_knee_pitch",
    "left_ankle_pitch",
    "left_ankle_roll",
    "right_hip_yaw",
    "right_hip_roll",
    "right_hip_pitch",
    "right_knee_pitch",
    "right_ankle_pitch",
    "right_ankle_roll",
    "torso_yaw",
    "torso_pitch",
    "torso_roll",
    "left_shoulder_pitch",
    "left_shoulder_roll",
    "left_shoulder_yaw",
    "left_elbow_pitch",
    "right_shoulder_pitch",
    "right_shoulder_roll",
    "right_shoulder_yaw",
    "right_elbow_pitch",
]
J = {n: i for i, n in enumerate(NAMES)}


def walk(period=1.0, cycles=4, step=0.5, width=0.1, dt=0.005, stance=0.6, yaw0=0.0, human_legs=False):
    """A synthetic walk along the heading yaw0: left heel strike at phase 0, right at 0.5;
    each sole still in stance and moving linearly (with a 5 cm lift) in swing."""
    t = np.arange(0.0, cycles * period + 1e-9, dt)
    phase = t / period
    soles = np.zeros((len(t), 2, 3))
    contact = np.zeros((len(t), 2), bool)
    for f, offset in ((0, 0.0), (1, 0.5)):
        p = phase - offset  # this foot's cycle phase (its heel strike at integers)
        k = np.floor(p)
        s = p - k  # 0 .. 1 within its cycle
        contact[:, f] = s < stance
        x_land = 2 * step * k + offset * 2 * step  # landing spot of this cycle
        frac = np.clip((s - stance) / (1 - stance), 0, 1)
        soles[:, f, 0] = np.where(s < stance, x_land, x_land + frac * 2 * step)
        soles[:, f, 1] = width / 2 if f == 0 else -width / 2
        soles[:, f, 2] = np.where(s < stance, 0.0, 0.05 * np.sin(math.pi * frac))
    c, s_ = math.cos(yaw0), math.sin(yaw0)
    xy = soles[:, :, :2].copy()
    soles[:, :, 0] = c * xy[..., 0] - s_ * xy[..., 1]
    soles[:, :, 1] = s_ * xy[..., 0] + c * xy[..., 1]
    q = np.zeros((len(t), len(NAMES)))
    if human_legs:
        for side, offset in (("left", 0.0), ("right", 0.5)):
            pct = ((phase - offset) % 1.0) * 100.0
            for key, (joint, sign) in N.SAGITTAL.items():
                xs, mean, _ = N.normative_curve(key)
                q[:, J[f"{side}_{joint}"]] = sign * np.radians(np.interp(pct, xs, mean))
    quat = euler_zyx_to_quat_wxyz(np.stack([np.full_like(t, yaw0), 0 * t, 0 * t], axis=1))
    return t, q, quat, soles, contact


def test_human_data_file():
    data = N.load_human_data()
    for name in ("hip_flexion", "knee_flexion", "ankle_dorsiflexion"):
        pct, mean, sd = N.normative_curve(name, data)
        assert pct[0] == 0 and pct[-1] == 100 and np.all(np.diff(pct) > 0)
        assert abs(mean[0] - mean[-1]) < 1e-9 and np.all(sd > 0)
        assert data["curves"][name]["source"] in data["sources"]
    for key, fig in data["figures"].items():
        assert fig["source"] in data["sources"], key
    knee = N.normative_curve("knee_flexion", data)[1]
    assert 55 <= knee.max() <= 70  # swing-knee peak of the norm
    wr = data["figures"]["walk_ratio"]["mean"]
    for v, cad, sl in data["speed_table"]["rows"]:
        assert sl * cad / 60 == pytest.approx(v, rel=0.03)
        assert sl / cad == pytest.approx(wr, rel=0.12)


def test_step_length_cadence_width_walk_ratio():
    t, q, quat, soles, contact = walk(period=1.2, step=0.45, width=0.12)
    m = N.naturalness(t, q, NAMES, quat, soles, contact)
    assert m.step_length == pytest.approx(0.45, abs=1e-9)
    assert m.step_width == pytest.approx(0.12, abs=1e-9)
    assert m.cadence == pytest.approx(100.0, rel=1e-6)  # 2 steps per 1.2 s
    assert m.walk_ratio == pytest.approx(0.0045, rel=1e-6)
    assert m.steps == 8 and m.cycles == 6  # touchdowns every 0.6 s to 4.8 s; t = 0 is none
    # contacts inferred from the sole heights give the same events
    m2 = N.naturalness(t, q, NAMES, quat, soles)
    assert m2.step_length == pytest.approx(0.45, abs=1e-9) and m2.cadence == pytest.approx(100.0, rel=1e-6)


def test_contact_flicker_is_not_a_step():
    """A stance foot whose contact drops for one sample, and a swing foot that brushes the ground
    for one, leave the events as they were (the eval's step counts came from such flags)."""
    t, q, quat, soles, contact = walk(period=1.2, step=0.45, width=0.12)
    clean = N.naturalness(t, q, NAMES, quat, soles, contact)
    noisy = contact.copy()
    stance = np.flatnonzero(contact[:, 0])
    noisy[stance[5::40], 0] = False  # one-sample gaps in stance (every 0.2 s)
    lift, land = np.flatnonzero(np.diff(contact[:, 1].astype(int)) == -1), N.touchdowns(contact, 1)
    for a in lift:
        b = land[land > a]
        if len(b):
            noisy[(a + b[0]) // 2, 1] = True  # a one-sample blip in the middle of each swing
    assert sum(len(N.touchdowns(noisy, f)) for f in (0, 1)) > 2 * clean.steps  # raw edges: many more
    m = N.naturalness(t, q, NAMES, quat, soles, noisy)
    assert (m.steps, m.cycles) == (clean.steps, clean.cycles)
    assert m.cadence == pytest.approx(clean.cadence) and m.step_length == pytest.approx(clean.step_length)
    np.testing.assert_array_equal(N.debounce_contact(contact, t), contact)  # a clean walk is untouched


def test_heading_from_pelvis_yaw():
    t, q, quat, soles, contact = walk(step=0.4, width=0.1, yaw0=0.6)
    m = N.naturalness(t, q, NAMES, quat, soles, contact)
    assert m.step_length == pytest.approx(0.4, abs=1e-9) and m.step_width == pytest.approx(0.1, abs=1e-9)
    wrong = N.naturalness(t, q, NAMES, quat, soles, contact, heading=0.0)
    assert wrong.step_width > 0.2


def test_peak_to_peak_of_sines():
    t, q, quat, soles, contact = walk(period=1.0)
    w = 2 * math.pi * t  # one oscillation per cycle
    roll, pitch, yaw = np.radians(5) * np.sin(w), np.radians(2) * np.sin(2 * w), np.radians(4) * np.cos(w)
    turning = 0.3 * t  # a steady turn is not pelvis rotation
    quat = euler_zyx_to_quat_wxyz(np.stack([yaw + turning, pitch, roll], axis=1))
    q[:, J["torso_roll"]] = np.radians(3) * np.sin(w)
    q[:, J["torso_yaw"]] = np.radians(6) * np.sin(w)
    q[:, J["left_shoulder_roll"]] = np.radians(15)
    q[:, J["right_shoulder_roll"]] = -np.radians(25)  # right abduction is negative
    q[:, J["right_hip_yaw"]] = -np.radians(9) * (1 + np.sin(w)) / 2
    m = N.naturalness(t, q, NAMES, quat, soles, contact)
    assert m.pelvis_roll_p2p == pytest.approx(10.0, abs=0.05)
    assert m.pelvis_pitch_p2p == pytest.approx(4.0, abs=0.05)
    assert m.pelvis_yaw_p2p == pytest.approx(8.0, abs=0.1)
    assert m.torso_roll_p2p == pytest.approx(6.0, abs=0.01)
    assert m.torso_yaw_p2p == pytest.approx(12.0, abs=0.01)
    assert m.shoulder_abduction_max == pytest.approx(25.0)
    assert m.hip_yaw_max == pytest.approx(9.0, abs=1e-6)


def test_normative_legs_give_zero_rms_and_a_shift_its_rms():
    t, q, quat, soles, contact = walk(period=1.0, dt=0.005, human_legs=True)
    m = N.naturalness(t, q, NAMES, quat, soles, contact)
    assert m.hip_rms < 1e-9 and m.knee_rms < 1e-9 and m.ankle_rms < 1e-9
    pct, knee, _ = N.normative_curve("knee_flexion")
    assert np.allclose(m.curves["knee_flexion"], knee)
    # swing 60-100 %: the norm's peak (62 deg at 75 %) is sampled
    assert m.swing_knee_peak_flexion == pytest.approx(knee.max(), abs=1e-9)
    # a constant offset of 5 deg in knee flexion: RMS 5
    q2 = q.copy()
    for s in ("left", "right"):
        q2[:, J[f"{s}_knee_pitch"]] += np.radians(5)
    assert N.naturalness(t, q2, NAMES, quat, soles, contact).knee_rms == pytest.approx(5.0, abs=1e-9)
    # a delay of 5 % of the cycle: RMS of the norm against itself one sample later
    q3 = q.copy()
    lag = int(round(0.05 / 0.005))
    for s in ("left", "right"):
        j = J[f"{s}_hip_pitch"]
        q3[lag:, j] = q[:-lag, j]
        q3[:lag, j] = q[-lag - 1 : -1, j]  # periodic
    _, hip, _ = N.normative_curve("hip_flexion")
    expected = math.sqrt(np.mean((np.roll(hip[:-1], 1) - hip[:-1]) ** 2))
    assert N.naturalness(t, q3, NAMES, quat, soles, contact).hip_rms == pytest.approx(expected, rel=1e-6)


def test_arm_swing_correlation_sign():
    t, q, quat, soles, contact = walk()
    w = 2 * math.pi * t
    for s, ph in (("left", 0.0), ("right", math.pi)):
        q[:, J[f"{s}_hip_pitch"]] = 0.3 * np.sin(w + ph)
        q[:, J[f"{s}_shoulder_pitch"]] = -0.2 * np.sin(w + ph)  # human: opposite to its hip
    assert N.naturalness(t, q, NAMES, quat, soles, contact).shoulder_hip_correlation == pytest.approx(-1.0)
    for s, ph in (("left", 0.0), ("right", math.pi)):
        q[:, J[f"{s}_shoulder_pitch"]] = 0.2 * np.sin(w + ph)  # swinging with the leg
    assert N.naturalness(t, q, NAMES, quat, soles, contact).shoulder_hip_correlation == pytest.approx(1.0)
    q[:, J["left_shoulder_pitch"]] = q[:, J["right_shoulder_pitch"]] = 0.0  # arms still: undefined
    assert math.isnan(N.naturalness(t, q, NAMES, quat, soles, contact).shoulder_hip_correlation)


def test_check_targets():
    t, q, quat, soles, contact = walk(period=1.0, step=0.42, width=0.1, human_legs=True)
    w = 2 * math.pi * t
    for s, ph in (("left", 0.0), ("right", math.pi)):
        q[:, J[f"{s}_shoulder_pitch"]] = -0.2 * np.sin(w + ph)
        q[:, J[f"{s}_hip_pitch"]] += 0.2 * np.sin(w + ph)
    m = N.naturalness(t, q, NAMES, quat, soles, contact)
    # 0.42 m at 120 steps/min: walk ratio 0.0035, below the human band; all else passes
    res = {r.metric: r for r in N.check_targets(m, vx=0.5, vy=0.0)}
    assert set(res) == {tg.metric for tg in N.TARGETS}
    assert not res["walk_ratio"].passed and res["walk_ratio"].lo == 0.0045
    assert all(r.passed for k, r in res.items() if k != "walk_ratio")
    side = {r.metric: r for r in N.check_targets(m, vx=0.5, vy=0.1)}  # not a forward cell
    assert not side["walk_ratio"].applies and side["walk_ratio"].passed
    assert side["pelvis_roll_p2p"].applies
    assert N.is_forward(-0.3, 0.0) and not N.is_forward(0.2, 0.0) and not N.is_forward(0.5, 0.1)
    nan = N.NaturalnessMetrics(**{**m.as_dict(), "shoulder_abduction_max": float("nan")})
    assert not {r.metric: r for r in N.check_targets(nan)}["shoulder_abduction_max"].passed


@pytest.mark.skipif(not os.path.isfile(LIBRARY), reason="bundled library missing")
def test_bundled_library_cell_agrees_with_its_raw_trajectories():
    """The 0.5 m/s cell of the bundled library: the metrics agree with figures read directly
    off its domains (step length = vx T, cadence = 60 / T, pelvis roll and hip yaw from the
    node coordinates), its stored nat_ attributes are these metrics, and it meets the targets."""
    import h5py

    from gaitopt.gaits.reader import read_gait
    from gaitopt.robot import load_robot

    spec = load_robot()
    with h5py.File(LIBRARY, "r") as f:
        ix = int(np.argmin(np.abs(f["grid/vx"][:] - 0.5)))
        iy = int(np.argmin(np.abs(f["grid/vy"][:])))
        attrs = dict(f["cells"][f"{ix}_{iy}"].attrs)
    g = read_gait(LIBRARY, cell=f"{ix}_{iy}", spec=spec)
    m = N.gait_naturalness(g, spec=spec)
    T = float(g["domain0"]["t"][-1] - g["domain0"]["t"][0])
    assert m.step_length == pytest.approx(0.5 * T, rel=0.02)
    assert m.cadence == pytest.approx(60.0 / T, rel=1e-6)
    q = np.vstack([g["domain0"]["q"], g["domain1"]["q"]])
    assert m.pelvis_roll_p2p == pytest.approx(np.degrees(np.ptp(q[:, 5])), abs=0.5)
    hy = [6 + list(spec.joint_names).index(f"{s}_hip_yaw") for s in ("left", "right")]
    assert m.hip_yaw_max == pytest.approx(np.degrees(np.abs(q[:, hy]).max()), abs=0.5)
    assert m.steps == 5 and m.cycles == 3
    for k, v in m.as_dict().items():
        if k not in ("steps", "cycles"):
            assert attrs[N.ATTR_PREFIX + k] == pytest.approx(v, rel=1e-6, abs=1e-9), k
    assert [r.metric for r in N.check_targets(m, vx=0.5, vy=0.0) if not r.passed] == []
    assert attrs[N.ATTR_PREFIX + "targets_met"] == attrs[N.ATTR_PREFIX + "targets_judged"] == len(N.TARGETS)


@pytest.mark.skipif(not os.path.isfile(LIBRARY), reason="bundled library missing")
def test_gait_dict_without_reference_is_sampled_from_its_domains():
    """A gait dict as the solver returns it (no dense reference) is sampled with the robot
    model: the same figures as the stored reference of that cell."""
    from gaitopt.gaits.reader import read_gait
    from gaitopt.robot import load_robot

    spec = load_robot()
    gait = read_gait(LIBRARY, cell="15_4", spec=spec)
    stored = N.gait_naturalness(gait, spec=spec).as_dict()
    bare = {k: v for k, v in gait.items() if k != "reference"}
    sampled = N.gait_naturalness(bare, spec=spec).as_dict()
    for k, v in stored.items():
        assert sampled[k] == pytest.approx(v, rel=1e-2, abs=1e-3), k  # the stored reference differs by ~0.2 %


@pytest.mark.skipif(not os.path.isfile(LIBRARY), reason="bundled library missing")
def test_every_stored_cell_scores_as_it_was_built():
    """The nat_ attributes of every valid cell were computed from the solver's gait at build
    time; the same metrics read back from the library (float32 phase and frequency) agree.
    A cell whose impact falls exactly on a phase sample (equal domain durations) is the case
    that float32 rounding used to flip by one sample (knee RMS off by up to 6 %)."""
    import h5py

    from gaitopt.gaits.reader import read_gait
    from gaitopt.robot import load_robot

    spec = load_robot()
    with h5py.File(LIBRARY, "r") as f:
        attrs = {k: dict(c.attrs) for k, c in f["cells"].items() if bool(c.attrs.get("valid", False))}
    checked = on_sample = 0
    for key, a in attrs.items():
        if N.ATTR_PREFIX + "knee_rms" not in a:
            continue
        g = read_gait(LIBRARY, cell=key, spec=spec)
        d = [float(g[n]["t"][-1] - g[n]["t"][0]) for n in ("domain0", "domain1")]
        on_sample += d[0] == d[1]
        for k, v in N.gait_naturalness(g, spec=spec).as_dict().items():
            if k not in ("steps", "cycles"):
                assert a[N.ATTR_PREFIX + k] == pytest.approx(v, rel=1e-4, abs=1e-6), (key, k)
        checked += 1
    assert checked >= 100 and on_sample >= 10


def test_boundary_sample_belongs_to_domain1_under_float32_rounding():
    """The rule of gait_reference: the sample at the impact is in domain1, with either
    rounding of the phase-times-period product."""
    from gaitopt.gaits.reference import in_domain1

    phase = np.arange(100) / 100
    for d0 in (0.7071075777700201, 0.547723051458591, 0.5, 1.0 / 3.0):
        m = in_domain1(phase, (d0, d0))
        assert m.sum() == 50 and m[50] and not m[49]
        m32 = in_domain1(np.float32(phase).astype(float), (d0, d0))
        assert (m32 == m).all()
    assert in_domain1(phase, (0.6, 0.4)).sum() == 40


def test_robot_targets_scale_by_froude_and_drop_what_the_robot_lacks():
    """Lengths scale with s, the walk ratio (a length over a cadence, cadence ~ 1/sqrt(s)) with
    s^1.5, angles not at all; a target whose joints the robot lacks is not judged."""
    from types import SimpleNamespace

    from gaitopt.gaits.naturalness import TARGETS, robot_targets

    full = SimpleNamespace(
        gait_scale=0.64,
        joint_names=[
            f"{s}_{j}"
            for s in ("left", "right")
            for j in ("hip_yaw", "hip_pitch", "knee_pitch", "shoulder_roll", "shoulder_pitch")
        ]
        + ["torso_roll", "torso_yaw"],
    )
    got = {t.metric: t for t in robot_targets(full)}
    ref = {t.metric: t for t in TARGETS}
    assert set(got) == set(ref)
    assert got["step_width"].lo == pytest.approx(ref["step_width"].lo * 0.64)
    assert got["walk_ratio"].hi == pytest.approx(ref["walk_ratio"].hi * 0.64**1.5)
    assert got["pelvis_roll_p2p"].hi == ref["pelvis_roll_p2p"].hi
    no_torso_roll = SimpleNamespace(
        gait_scale=1.0, joint_names=[n for n in full.joint_names if n != "torso_roll" and "shoulder_pitch" not in n]
    )
    assert {t.metric for t in robot_targets(no_torso_roll)} == set(ref) - {"torso_roll_p2p", "shoulder_hip_correlation"}
    assert robot_targets(None) == TARGETS
