"""Throughput of the PyBullet harness vs plain stepSimulation of the same robot, same run.

Both loops start from the same standing state and run ``--steps`` physics steps:

* harness: :meth:`eval.sim.PyBulletSim.step` with the stand controller at 50 Hz
  and the full state extraction (base, joints, CoM, contacts, fall test) at
  every control step, as in every benchmark trial;
* plain: ``p.stepSimulation()`` replaying the torques the harness applied, one
  ``setJointMotorControlArray`` per step (the least any torque-driven loop
  does), from the same start state: PyBullet is deterministic, so both loops
  simulate the identical trajectory (same contacts, same solver work) and the
  ratio is the harness's overhead alone.

Both run in bursts of ``--burst`` steps (0.5 s) from the same settled standing state.

Prints the median steps/s over ``--repeats`` of each and the ratio (goal >= 0.7).

Output also in benchmarks/results/eval_throughput_<date>.log (--log PATH, --no-log).

    python benchmarks/eval_throughput.py [--steps 2000] [--repeats 5] [--burst 500]
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))

import results_log  # benchmarks/, the script's own folder
from eval.controllers import StandController
from eval.sim import PyBulletSim
from gaitopt.cliargs import Parser
from gaitopt.robot import load_robot


def main(argv=None) -> int:
    ap = Parser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=2000, help="simulation steps per repeat")
    ap.add_argument("--repeats", type=int, default=5, help="timed repeats (medians)")
    ap.add_argument("--burst", type=int, default=500, help="steps per burst")
    results_log.add_arguments(ap, "eval_throughput")
    a = ap.parse_args(argv)
    with results_log.tee(a, "eval_throughput"):
        return run_benchmark(a)


def run_benchmark(a) -> int:
    rb = load_robot()
    sim = PyBulletSim(rb)
    ctrl = StandController(rb)
    p, cid = sim.p, sim.cid
    sim.reset()
    for _ in range(50):  # settle 1 s
        sim.step(ctrl.act(sim.state(), np.zeros(3), sim.t))
    settled = sim.state(with_com=False)

    def from_settled():
        sim.reset()
        sim.set_state(
            settled.base_pos, settled.base_quat, settled.q, settled.dq, settled.base_lin_vel, settled.base_ang_vel
        )

    plain, harness, z_plain = [], [], []
    bursts = max(1, a.steps // a.burst)
    for _ in range(a.repeats):
        tp = th = 0.0
        for _ in range(bursts):
            from_settled()
            sim.record = True
            t0 = time.perf_counter()
            for _ in range(a.burst // sim.decimation):
                st = sim.state(with_com=True)
                sim.fallen(st)
                sim.step(ctrl.act(st, np.zeros(3), sim.t))
            th += time.perf_counter() - t0
            sim.record = False
            taus = [row.tolist() for row in sim.take_record()[0]]
            z_h = sim.base()[0][2]
            from_settled()
            t0 = time.perf_counter()
            for tau in taus:
                p.setJointMotorControlArray(sim.body, sim.joints, p.TORQUE_CONTROL, forces=tau, physicsClientId=cid)
                p.stepSimulation(physicsClientId=cid)
            tp += time.perf_counter() - t0
            z_plain.append(abs(sim.base()[0][2] - z_h))
        plain.append(bursts * a.burst / tp)
        harness.append(bursts * a.burst / th)
    mp, mh = float(np.median(plain)), float(np.median(harness))
    print(
        f"plain stepSimulation (torque replay): {mp:8.0f} steps/s (median of {a.repeats}; "
        f"max |z_plain - z_harness| at burst ends {max(z_plain):.1e} m)"
    )
    print(f"harness (PD 1 kHz, stand 50 Hz, full state): {mh:8.0f} steps/s")
    print(f"ratio harness/plain: {mh / mp:.2f} (goal >= 0.7)")
    sim.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
