"""Physical plausibility: inertias, CoM height, and standing still under PD
control in MuJoCo and PyBullet."""

from __future__ import annotations

import numpy as np
import pytest

from gaitopt.robot import expand_params, read_params

# Whole-body CoM height of an upright adult as a fraction of stature,
# ~0.55-0.57 (Winter, Biomechanics and Motor Control of Human Movement;
# de Leva 1996).  The robot's CoM should be a bit lower (heavy legs).
HUMAN_COM_FRACTION_LOW = 0.55
PLAUSIBLE_COM_FRACTION_LOW = 0.50

STAND_SECONDS = 10.0
DROP = 0.01  # m above the ground at the start
HEIGHT_TOL = 0.03  # m, pelvis height band around the nominal standing height
TILT_TOL = 0.1  # rad, pelvis tilt from vertical (upright; a fall is > 1 rad)
SETTLE = 0.5  # s allowed for the drop and first settling


def _check_inertia(I, where):
    I = 0.5 * (I + I.T)
    ev = np.linalg.eigvalsh(I)
    assert ev.min() > 0, f"{where}: inertia not positive definite {ev}"
    for k in range(3):
        others = ev.sum() - ev[k]
        assert others >= ev[k] * (1 - 1e-12), f"{where}: triangle inequality fails {ev}"


def test_inertias_physical(spec, pin_engine, mj_engine):
    desc = expand_params(read_params(spec.robot_dir))
    for b in desc.bodies:
        _check_inertia(np.diag(b.inertia), f"params {b.name}")
        assert b.mass > 0
    m = pin_engine.model
    for i in range(1, m.njoints):
        _check_inertia(m.inertias[i].inertia, f"pinocchio {m.names[i]}")
    mm = mj_engine.model
    for i in range(1, mm.nbody):
        _check_inertia(np.diag(mm.body_inertia[i]), f"mujoco {mm.body(i).name}")


def test_com_height(spec, pin_engine):
    ident = np.array([0.0, 0.0, 0.0, 1.0])
    height = 1.62
    # zero configuration, soles on the ground
    f0 = pin_engine.frames(np.zeros(3), ident, np.zeros(spec.nu), [spec.sole_frames[0]])
    z0 = pin_engine.com(np.zeros(3), ident, np.zeros(spec.nu))[2] - f0[spec.sole_frames[0]][0][2]
    # nominal standing pose (base at its nominal height)
    base = np.array([0.0, 0.0, spec.standing_base_height])
    fs = pin_engine.frames(base, ident, spec.standing_q, list(spec.sole_frames))
    for f in spec.sole_frames:
        assert fs[f][0][2] == pytest.approx(0.0, abs=1e-12)
    zs = pin_engine.com(base, ident, spec.standing_q)[2]
    print(f"\nCoM height: zero config {z0:.4f} m ({z0 / height:.3f} H), standing {zs:.4f} m ({zs / height:.3f} H)")
    for z in (z0, zs):
        assert PLAUSIBLE_COM_FRACTION_LOW * height < z < HUMAN_COM_FRACTION_LOW * height
    assert zs < z0


def _summary(name, t, z, tilt, peak, spec):
    after = t > SETTLE
    drift = np.abs(z[after] - spec.standing_base_height).max()
    print(
        f"\n{name}: pelvis height drift max {drift * 1e3:.1f} mm "
        f"(final {(z[-1] - spec.standing_base_height) * 1e3:+.1f} mm), "
        f"max tilt {tilt.max():.4f} rad, peak |tau|/limit {peak:.3f}"
    )
    assert drift < HEIGHT_TOL
    assert tilt.max() < TILT_TOL
    assert peak <= 1.0 + 1e-9


def test_standing_mujoco(spec, mj_engine):
    mj, m = mj_engine.mj, mj_engine.model
    d = mj.MjData(m)
    mj.mj_resetDataKeyframe(m, d, m.key("stand").id)
    d.qpos[2] = spec.standing_base_height + DROP
    d.ctrl[:] = spec.standing_q
    mj.mj_forward(m, d)
    soles0 = np.array([d.site(f).xpos[:2] for f in spec.sole_frames])
    steps = int(round(STAND_SECONDS / m.opt.timestep))
    z = np.empty(steps)
    tilt = np.empty(steps)
    peak = 0.0
    pelvis = m.body(spec.base_link).id
    for k in range(steps):
        mj.mj_step(m, d)
        z[k] = d.qpos[2]
        tilt[k] = np.arccos(np.clip(d.xmat[pelvis][8], -1.0, 1.0))
        peak = max(peak, np.max(np.abs(d.actuator_force) / spec.torque_limit))
    t = (np.arange(steps) + 1) * m.opt.timestep
    _summary("MuJoCo", t, z, tilt, peak, spec)
    # the feet stay where they were put down (no sliding / stepping)
    soles = np.array([d.site(f).xpos[:2] for f in spec.sole_frames])
    assert np.abs(soles - soles0).max() < 0.005


def test_standing_pybullet(spec, pb_engine):
    eng = pb_engine
    p = eng.p
    start = ([0.0, 0.0, spec.standing_base_height + DROP], [0.0, 0.0, 0.0, 1.0])
    soles0 = np.array([v[0][:2] for v in eng.frames(*start, spec.standing_q, list(spec.sole_frames)).values()])
    eng.set(*start, spec.standing_q)
    steps = int(round(STAND_SECONDS / spec.timestep))
    z = np.empty(steps)
    tilt = np.empty(steps)
    peak = 0.0
    lim = np.asarray(spec.torque_limit)
    for k in range(steps):
        q, qd = eng.joint_states()
        tau = np.clip(spec.kp * (spec.standing_q - q) - spec.kd * qd, -lim, lim)
        peak = max(peak, np.max(np.abs(tau) / lim))
        p.setJointMotorControlArray(eng.body, eng.revolute, p.TORQUE_CONTROL, forces=tau, physicsClientId=eng.cid)
        p.stepSimulation(physicsClientId=eng.cid)
        pos, orn = eng.base_pose()
        z[k] = pos[2]
        R = np.array(p.getMatrixFromQuaternion(orn))
        tilt[k] = np.arccos(np.clip(R[8], -1.0, 1.0))
    t = (np.arange(steps) + 1) * spec.timestep
    _summary("PyBullet", t, z, tilt, peak, spec)
    soles = np.array([v[0][:2] for v in eng.current_frames(list(spec.sole_frames)).values()])
    assert np.abs(soles - soles0).max() < 0.005
