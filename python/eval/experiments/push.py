"""Push recovery (paper Fig. 5): linear, angular and combined impulses on the torso.

Protocol (docs/benchmark-protocol.md, "Push recovery"):

* zero command; the robot stands/steps for ``settle`` s (2 s), then at a
  random gait phase (``settle + u / f``, u ~ U(0, 1), f the controller's gait
  frequency, 1 Hz when it has none) an impulse acts on the torso (``chest``)
  CoM for 0.1 s as a constant world-frame force / torque;
* linear: |J| ~ U(0, J_max), J_max = 60 N s, horizontal direction uniform;
* angular: direction d uniform on the sphere, |L| ~ U(0, 1) L_max(d) with
  L_max(d) = omega_ref d^T I d, I the whole-body inertia about the CoM in the
  standing pose and omega_ref = J_max r / I_yy, r the height of the torso CoM
  above the whole-body CoM (the pitch rate about the CoM that a J_max push on
  the torso gives the rigid body: the angular test matches the linear one in
  rotational severity; about 2.8 rad/s, L_max ~ 27 N m s in pitch);
* both: one severity u ~ U(0, 1) scales both, |J| = u J_max, |L| = u L_max(d);
* success: no fall (sim.fallen) until ``observe`` s (3 s) after the impulse ends; the
  trial ends there (or at the fall). The part before the push is the same episode in
  every trial of a controller: a process runs it once and starts each trial from its saved
  state (eval.experiments.common.settled_start), with the same result.

Metrics: recovery % with Wilson 95 % intervals; the 50 %-recovery magnitude of
a logistic fit (|J| in N s for linear and both, |L| in N m s for angular).
"""

from __future__ import annotations

import numpy as np

from eval import stats
from eval.experiments.common import get_controller, get_sim, run_episode, settled_start

VERSION = 1  # of what run() returns (eval.experiments.result_version)
NAME = "push"
KINDS = ("linear", "angular", "both")
J_MAX = 60.0  # N s
DURATION = 0.1  # s
SETTLE = 2.0  # s
OBSERVE = 3.0  # s


def reference_inertia(robot) -> dict:
    """Whole-body inertia about the CoM (3, 3), CoM and torso heights and omega_ref, standing pose.

    omega_ref = J_max r / I_yy: the pitch rate about the CoM that a J_max push at the torso
    CoM (r above the whole-body CoM) gives the rigid standing body, so that the angular
    test is as severe in rotation as the linear one.
    """
    from eval.sim import PyBulletSim

    sim = PyBulletSim(robot)
    sim.reset(drop=0.0)
    I = sim.whole_body_inertia()
    com, _ = sim.com_state()
    torso = sim.p.getLinkState(sim.body, sim.torso, physicsClientId=sim.cid)[0]
    sim.close()
    r = float(torso[2] - com[2])
    return {
        "inertia": I.tolist(),
        "com_height": float(com[2]),
        "torso_height": float(torso[2]),
        "lever": r,
        "omega_ref": J_MAX * r / float(I[1, 1]),
        "mass": float(robot.total_mass),
    }


def make_trials(controllers: list[str], cfg: dict, ref: dict, start_id: int = 0) -> list[dict]:
    """``cfg["push_trials"]`` trials per kind per controller; the same impulses for every controller."""
    n = int(cfg["push_trials"])
    I = np.asarray(ref["inertia"])
    trials = []
    tid = start_id
    for ki, kind in enumerate(KINDS):
        rng = np.random.default_rng([cfg["seed"], 100 + ki])
        for i in range(n):
            theta = rng.uniform(0, 2 * np.pi)
            d = rng.normal(size=3)
            d /= np.linalg.norm(d)
            u_lin, u_ang, u_phase = rng.uniform(size=3)
            if kind == "both":
                u_ang = u_lin
            Jv = (u_lin * J_MAX) * np.array([np.cos(theta), np.sin(theta), 0.0])
            Lmax = ref["omega_ref"] * float(d @ I @ d)
            Lv = (u_ang * Lmax) * d
            if kind == "linear":
                Lv = np.zeros(3)
            if kind == "angular":
                Jv = np.zeros(3)
            params = {
                "kind": kind,
                "J": Jv.tolist(),
                "L": Lv.tolist(),
                "u_phase": float(u_phase),
                "settle": cfg.get("push_settle", SETTLE),
                "observe": cfg.get("push_observe", OBSERVE),
                "duration": DURATION,
            }
            for c in controllers:
                trials.append(
                    {
                        "id": tid,
                        "experiment": NAME,
                        "controller": c,
                        "seed": int(cfg["seed"] * 100000 + ki * 1000 + i),
                        "params": params,
                        "robot_dir": cfg.get("robot_dir"),
                        "library": cfg.get("library"),
                        "backend": cfg.get("backend", "weights"),
                    }
                )
                tid += 1
    return trials


def run(trial: dict) -> dict:
    """One push trial -> {recovered, fall_time, fall_reason, t_push, phase_at_push, J, L, J_mag, L_mag}."""
    pr = trial["params"]
    sim = get_sim(trial["robot_dir"])
    ctrl = get_controller(trial["controller"], trial["robot_dir"], trial["library"], trial["backend"])
    info = {"t_push": None, "phase": float("nan")}

    def on_control(t, state):
        if info["t_push"] is None and t + 1e-9 >= info.setdefault("t_sched", _push_time(ctrl, pr)):
            sim.schedule_impulse(sim.torso, pr["J"], pr["L"], pr["duration"])
            info["t_push"] = t
            info["phase"] = ctrl.phase

    horizon = pr["settle"] + 1.0 + pr["duration"] + pr["observe"]

    def command(t):
        return np.zeros(3)

    def decided(t):  # the outcome is known once the observation window has passed without a fall
        return info["t_push"] is not None and t + 1e-9 >= info["t_push"] + pr["duration"] + pr["observe"]

    # every trial of a controller is the same episode until its push: run that part once per process
    start = settled_start(sim, ctrl, command, pr["settle"])
    log = run_episode(sim, ctrl, command, horizon, on_control=on_control, stop=decided, start=start)
    t_push = info["t_push"]
    fell = np.isfinite(log["fall_time"])
    if t_push is None:  # fell before the push: counts as not recovered, flagged
        recovered, pre_fall = False, True
    else:
        t_end = t_push + pr["duration"] + pr["observe"]
        recovered = (not fell) or log["fall_time"] > t_end
        pre_fall = False
    return {
        "recovered": bool(recovered),
        "fell_before_push": pre_fall,
        "fall_time": log["fall_time"],
        "fall_reason": log["fall_reason"],
        "t_push": t_push,
        "phase_at_push": info["phase"],
        "J": pr["J"],
        "L": pr["L"],
        "J_mag": float(np.linalg.norm(pr["J"])),
        "L_mag": float(np.linalg.norm(pr["L"])),
        "wall_s": log["wall_s"],
        "sim_steps": int(log["sim_steps"]),
    }


def _push_time(ctrl, pr) -> float:
    f = ctrl.frequency if np.isfinite(getattr(ctrl, "frequency", np.nan)) and ctrl.frequency > 0 else 1.0
    return pr["settle"] + pr["u_phase"] / f


def analyze(results: list[dict]) -> dict:
    """{controller: {kind: {n, recovered, rate, wilson95, x50 (logistic), errors}}}."""
    out: dict = {}
    for r in results:
        if r["experiment"] != NAME:
            continue
        c = out.setdefault(r["controller"], {})
        k = c.setdefault(r["params"]["kind"], {"x": [], "y": [], "errors": 0, "fell_before_push": 0})
        if "error" in r:
            k["errors"] += 1
            continue
        res = r["result"]
        k["x"].append(res["L_mag"] if r["params"]["kind"] == "angular" else res["J_mag"])
        k["y"].append(1.0 if res["recovered"] else 0.0)
        k["fell_before_push"] += int(res["fell_before_push"])
    for c in out.values():
        for kind, k in c.items():
            x, y = np.array(k.pop("x")), np.array(k.pop("y"))
            n, s = len(y), int(y.sum())
            k.update(
                n=n,
                recovered=s,
                rate=(s / n if n else float("nan")),
                wilson95=list(stats.wilson_interval(s, n)),
                x50=stats.fifty_percent_point(x, y) if n else None,
                x_unit="N m s" if kind == "angular" else "N s",
            )
    return out


def plot(results: list[dict], summary: dict, labels: dict, path: str) -> str:
    """Scatter of the impulses coloured by outcome, one row per controller, one column per kind."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ctrls = list(summary)
    fig, axes = plt.subplots(len(ctrls), 4, figsize=(16, 3.6 * len(ctrls)), squeeze=False)
    for row, c in enumerate(ctrls):
        rs = [r for r in results if r["experiment"] == NAME and r["controller"] == c and "result" in r]
        for col, kind in enumerate(KINDS):
            ax = axes[row, col]
            sel = [r for r in rs if r["params"]["kind"] == kind]
            if not sel:
                continue
            key = "L" if kind == "angular" else "J"
            P = np.array([r["result"][key] for r in sel])
            ok = np.array([r["result"]["recovered"] for r in sel])
            ax.scatter(P[~ok, 0], P[~ok, 1], c="tab:red", s=14, label="fell")
            ax.scatter(P[ok, 0], P[ok, 1], c="tab:green", s=14, label="recovered")
            s = summary[c][kind]
            ax.set_title(
                f"{labels.get(c, c)} {kind}: {100 * s['rate']:.0f}% "
                f"[{100 * s['wilson95'][0]:.0f}, {100 * s['wilson95'][1]:.0f}]",
                fontsize=9,
            )
            unit = "N m s" if kind == "angular" else "N s"
            ax.set_xlabel(f"{key}x [{unit}]")
            ax.set_ylabel(f"{key}y [{unit}]")
            ax.set_aspect("equal", "datalim")
            ax.grid(alpha=0.3)
            if col == 0:
                ax.legend(fontsize=7)
        ax = axes[row, 3]
        for kind, colr in zip(KINDS, ("tab:blue", "tab:orange", "tab:purple")):
            sel = [r for r in rs if r["params"]["kind"] == kind]
            if not sel:
                continue
            xs = np.array([r["result"]["L_mag"] if kind == "angular" else r["result"]["J_mag"] for r in sel])
            ys = np.array([r["result"]["recovered"] for r in sel], float)
            xmax = xs.max() if len(xs) else 1.0
            ax.scatter(
                xs / xmax,
                ys + np.random.default_rng(0).uniform(-0.04, 0.04, len(ys)),
                s=8,
                c=colr,
                alpha=0.6,
                label=kind,
            )
            fit = summary[c][kind]["x50"]
            if fit and np.isfinite(fit.get("a", np.nan)):
                g = np.linspace(0, xmax, 100)
                ax.plot(g / xmax, 1 / (1 + np.exp(-(fit["a"] + fit["b"] * g))), c=colr)
        ax.set_xlabel("magnitude / max of the test")
        ax.set_ylabel("recovered")
        ax.set_title("logistic fits", fontsize=9)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
