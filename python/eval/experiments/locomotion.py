"""Walking experiments: velocity step (Fig. 4), command tracking, max yaw rate, and the
steady walks at fixed speeds used for the cost of transport (Table IV) and naturalness.

Every trial starts from the standing pose plus seeded U(-0.01, 0.01) rad joint
noise; the command is in the heading frame; velocities are of the whole-body
CoM (``v_heading``: forward / left components in the yaw frame).  See
docs/benchmark-protocol.md for the protocols and success criteria.
"""

from __future__ import annotations

import numpy as np

from eval import stats
from eval.experiments.common import _robot, get_controller, get_sim, initial_joints, run_episode

# ----------------------------------------------------------------------------- helpers


def _trial(tid, exp, ctrl, seed, params, cfg):
    return {
        "id": tid,
        "experiment": exp,
        "controller": ctrl,
        "seed": int(seed),
        "params": params,
        "robot_dir": cfg.get("robot_dir"),
        "library": cfg.get("library"),
        "backend": cfg.get("backend", "weights"),
    }


def _episode(trial, command_fn, duration, record=False):
    sim = get_sim(trial["robot_dir"], record=record)
    ctrl = get_controller(trial["controller"], trial["robot_dir"], trial["library"], trial["backend"])
    q0 = initial_joints(sim.robot, trial["seed"])
    log = run_episode(sim, ctrl, command_fn, duration, q0=q0)
    return sim, ctrl, log


def _ds(x, k=2):
    """Downsample a (K, ...) series by k for plots."""
    return np.asarray(x)[::k]


# ----------------------------------------------------------------------------- velocity step


class VelocityStep:
    """0 -> v_target forward step at t_step; rise time, steady-state error, oscillation."""

    NAME = "velocity_step"

    @staticmethod
    def make_trials(controllers, cfg, start_id=0):
        quick = cfg["quick"]
        p = {"t_step": 2.0, "v_target": 1.0, "duration": 6.0 if quick else 10.0, "settle_window": 3.0}
        out, tid = [], start_id
        for s in range(1 if quick else 3):
            for c in controllers:
                out.append(_trial(tid, VelocityStep.NAME, c, cfg["seed"] * 1000 + 10 + s, p, cfg))
                tid += 1
        return out

    @staticmethod
    def run(trial):
        p = trial["params"]
        target = np.array([p["v_target"], 0.0, 0.0])
        _, _, log = _episode(trial, lambda t: target if t >= p["t_step"] else np.zeros(3), p["duration"])
        fell = bool(np.isfinite(log["fall_time"]))
        m = (
            stats.step_response(log["t"], log["v_heading"][:, 0], p["t_step"], p["v_target"], p["settle_window"])
            if not fell
            else {}
        )
        return {
            "fell": fell,
            "fall_time": log["fall_time"],
            "metrics": m,
            "t": _ds(log["t"]),
            "vx": _ds(log["v_heading"][:, 0]),
            "cmd": _ds(log["command"][:, 0]),
        }

    @staticmethod
    def analyze(results):
        out = {}
        for r in results:
            if r["experiment"] != VelocityStep.NAME:
                continue
            c = out.setdefault(r["controller"], {"n": 0, "falls": 0, "errors": 0, "_m": []})
            if "error" in r:
                c["errors"] += 1
                continue
            c["n"] += 1
            c["falls"] += int(r["result"]["fell"])
            if not r["result"]["fell"]:
                c["_m"].append(r["result"]["metrics"])
        for c in out.values():
            ms = c.pop("_m")
            for key in ("rise_time", "t90", "steady_state_error", "oscillation_amplitude", "steady_state_mean"):
                vals = np.array([m[key] for m in ms if m.get(key) is not None], float)
                c[key] = float(np.nanmean(vals)) if len(vals) and np.isfinite(vals).any() else None
        return out

    @staticmethod
    def plot(results, labels, path):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(8, 4))
        runs = [r for r in results if r["experiment"] == VelocityStep.NAME and "result" in r]
        ctrls = list(dict.fromkeys(r["controller"] for r in runs))
        colors = {c: f"C{i % 10}" for i, c in enumerate(ctrls)}  # one colour per controller, all its trials
        seen = set()
        for r in runs:
            c, res = r["controller"], r["result"]
            ax.plot(res["t"], res["vx"], color=colors[c], label=None if c in seen else labels.get(c, c), alpha=0.7)
            seen.add(c)
        if runs:  # the command of the longest trial (a fall ends a trial early)
            longest = max(runs, key=lambda r: len(r["result"]["t"]))["result"]
            ax.plot(longest["t"], longest["cmd"], "k--", lw=1, label="command")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("CoM forward velocity [m/s]")
        ax.set_title("Velocity step 0 -> 1 m/s (paper Fig. 4)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(path, dpi=90)
        plt.close(fig)
        return path


# ----------------------------------------------------------------------------- tracking grid


class Tracking:
    """Constant commands over a (vx, vy, yaw rate) grid; RMSE of each after a transient; falls."""

    NAME = "tracking"

    @staticmethod
    def grid(quick):
        if quick:
            return [(0.5, 0.0, 0.0), (0.0, 0.2, 0.0), (0.0, 0.0, 0.5)]
        return [(vx, vy, w) for vx in (-0.5, 0.0, 0.5, 1.0) for vy in (-0.3, 0.0, 0.3) for w in (-1.0, 0.0, 1.0)]

    @staticmethod
    def make_trials(controllers, cfg, start_id=0):
        quick = cfg["quick"]
        out, tid = [], start_id
        for i, cmd in enumerate(Tracking.grid(quick)):
            p = {"command": list(cmd), "duration": 5.0 if quick else 8.0, "transient": 2.0 if quick else 3.0}
            for c in controllers:
                out.append(_trial(tid, Tracking.NAME, c, cfg["seed"] * 1000 + 100 + i, p, cfg))
                tid += 1
        return out

    @staticmethod
    def run(trial):
        p = trial["params"]
        cmd = np.asarray(p["command"], float)
        _, _, log = _episode(trial, lambda t: cmd, p["duration"])
        fell = bool(np.isfinite(log["fall_time"]))
        w = log["t"] >= p["transient"]
        if fell or w.sum() < 2:
            return {"fell": fell, "fall_time": log["fall_time"], "rmse": None, "mean": None}
        meas = np.column_stack([log["v_heading"][w], log["yaw_rate"][w]])
        return {
            "fell": False,
            "fall_time": None,
            "rmse": stats.rmse(meas - cmd, axis=0).tolist(),
            "mean": meas.mean(0).tolist(),
        }

    @staticmethod
    def analyze(results):
        out = {}
        for r in results:
            if r["experiment"] != Tracking.NAME:
                continue
            c = out.setdefault(r["controller"], {"n": 0, "falls": 0, "errors": 0, "cells": []})
            if "error" in r:
                c["errors"] += 1
                continue
            c["n"] += 1
            res = r["result"]
            c["falls"] += int(res["fell"])
            c["cells"].append(
                {"command": r["params"]["command"], "fell": res["fell"], "rmse": res["rmse"], "mean": res["mean"]}
            )
        for c in out.values():
            R = np.array([cell["rmse"] for cell in c["cells"] if cell["rmse"] is not None], float)
            c["rmse_vx"], c["rmse_vy"], c["rmse_yaw"] = R.mean(0).tolist() if len(R) else [None] * 3
        return out


# ----------------------------------------------------------------------------- max yaw rate


class YawRate:
    """Ramp the yaw-rate command; the highest yaw rate held 2 s (1 s moving average) before any fall."""

    NAME = "yaw"

    @staticmethod
    def make_trials(controllers, cfg, start_id=0):
        quick = cfg["quick"]
        out, tid = [], start_id
        for sgn in (1.0,) if quick else (1.0, -1.0):
            p = {"sign": sgn, "t0": 2.0, "ramp": 1.0 if quick else 0.5, "max": 4.0, "hold": 2.0, "avg": 1.0}
            p["duration"] = p["t0"] + p["max"] / p["ramp"] + 2.0
            for c in controllers:
                out.append(_trial(tid, YawRate.NAME, c, cfg["seed"] * 1000 + 200 + int(sgn > 0), p, cfg))
                tid += 1
        return out

    @staticmethod
    def run(trial):
        p = trial["params"]

        def command(t):
            return np.array([0.0, 0.0, p["sign"] * min(p["max"], max(0.0, t - p["t0"]) * p["ramp"])])

        sim, ctrl, log = _episode(trial, command, p["duration"])
        y = p["sign"] * log["yaw_rate"]
        k = max(1, int(round(p["avg"] * ctrl.rate_hz)))
        ya = stats.moving_average(y, k)
        held = stats.sustained_max(log["t"], ya, p["hold"])
        return {
            "fell": bool(np.isfinite(log["fall_time"])),
            "fall_time": log["fall_time"],
            "max_yaw_rate": max(0.0, held) if np.isfinite(held) else None,
            "t": _ds(log["t"], 5),
            "yaw_rate": _ds(y, 5),
            "cmd": _ds(p["sign"] * log["command"][:, 2], 5),
        }

    @staticmethod
    def analyze(results):
        out = {}
        for r in results:
            if r["experiment"] != YawRate.NAME:
                continue
            c = out.setdefault(r["controller"], {"n": 0, "errors": 0, "per_direction": {}})
            if "error" in r:
                c["errors"] += 1
                continue
            c["n"] += 1
            c["per_direction"]["left" if r["params"]["sign"] > 0 else "right"] = r["result"]["max_yaw_rate"]
        for c in out.values():
            v = [x for x in c["per_direction"].values() if x is not None]
            c["max_yaw_rate"] = float(np.mean(v)) if v else None
        return out


# ----------------------------------------------------------------------------- steady walks


class Walk:
    """Constant forward speed: cost of transport over the window, naturalness, steps."""

    NAME = "walk"
    VERSION = 3  # 2: naturalness hf_share; touchdowns of debounced contacts; 3: GPS

    @staticmethod
    def speeds(quick):
        return (0.5,) if quick else (0.25, 0.5, 0.75, 1.0)

    @staticmethod
    def make_trials(controllers, cfg, start_id=0):
        quick = cfg["quick"]
        out, tid = [], start_id
        for vx in Walk.speeds(quick):
            p = {"vx": vx, "settle": 2.0 if quick else 3.0, "window": 3.0 if quick else 6.0}
            for s in range(cfg.get("cot_samples", 1 if quick else 3)):
                for c in controllers:
                    out.append(_trial(tid, Walk.NAME, c, cfg["seed"] * 1000 + 300 + int(vx * 100) * 10 + s, p, cfg))
                    tid += 1
        return out

    @staticmethod
    def run(trial):
        from eval.energy import cost_of_transport, energy_ref
        from eval.experiments import naturalness

        p = trial["params"]
        cmd = np.array([p["vx"], 0.0, 0.0])
        sim, ctrl, log = _episode(trial, lambda t: cmd, p["settle"] + p["window"], record=True)
        tau, dq = sim.take_record()
        sim.record = False
        fell = bool(np.isfinite(log["fall_time"]))
        res = {"fell": fell, "fall_time": log["fall_time"], "vx_cmd": p["vx"]}
        if fell:
            return res
        k0 = int(round(p["settle"] / sim.dt))
        tau, dq = tau[k0:], dq[k0:]
        t = (k0 + np.arange(len(tau))) * sim.dt
        w = log["t"] >= p["settle"] - 1e-9
        com = log["com"][w]
        com_end, _ = sim.com_state()
        distance = float(np.linalg.norm(com_end[:2] - com[0, :2]))
        c_et, c_mt = cost_of_transport(tau, dq, t, distance, sim.total_mass)
        if distance < 0.25 * p["vx"] * p["window"]:  # not walking: CoT undefined
            c_et = c_mt = None
            res["note"] = "travelled < 25% of the commanded distance: cost of transport undefined"
        e_abs, e_pos = energy_ref(tau, dq, t)
        res.update(
            {
                "distance": distance,
                "duration": float(len(tau) * sim.dt),
                "C_et": c_et,
                "C_mt": c_mt,
                "E_m": e_abs,
                "E_m_pos": e_pos,
                "mean_vx": float(np.mean(log["v_heading"][w, 0])),
            }
        )
        res["naturalness"] = naturalness.metrics(
            _robot(trial["robot_dir"]),
            {
                k: (v[w] if isinstance(v, np.ndarray) and v.ndim >= 1 and len(v) == len(w) else v)
                for k, v in log.items()
            },
            ctrl,
            trial["library"],
            ctrl.rate_hz,
            distance,
            p["vx"],
        )
        return res

    @staticmethod
    def analyze(results):
        out = {}
        for r in results:
            if r["experiment"] != Walk.NAME:
                continue
            c = out.setdefault(r["controller"], {"errors": 0, "by_speed": {}})
            if "error" in r:
                c["errors"] += 1
                continue
            s = c["by_speed"].setdefault(f"{r['params']['vx']:.2f}", {"n": 0, "falls": 0, "_r": []})
            s["n"] += 1
            s["falls"] += int(r["result"]["fell"])
            if not r["result"]["fell"]:
                s["_r"].append(r["result"])
        keys_nat = None
        for c in out.values():
            for s in c["by_speed"].values():
                rs = s.pop("_r")
                for key in ("C_et", "C_mt", "distance", "mean_vx", "E_m", "E_m_pos"):
                    v = np.array([x[key] for x in rs if x.get(key) is not None], float)
                    s[key] = float(np.mean(v)) if len(v) else None
                    if key in ("C_et", "C_mt"):
                        s[key + "_std"] = float(np.std(v)) if len(v) else None
                nat = [x["naturalness"] for x in rs if x.get("naturalness")]
                if nat:
                    keys_nat = list(nat[0])
                    s["naturalness"] = {k: _mean_or_none([d.get(k) for d in nat]) for k in keys_nat}
            half = c["by_speed"].get("0.50")
            c["C_et"] = half["C_et"] if half else None
            c["C_mt"] = half["C_mt"] if half else None
        return out

    @staticmethod
    def plot(summary, labels, path):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
        for c, s in summary.items():
            sp = sorted(s["by_speed"], key=float)
            x = [float(v) for v in sp]
            cet = [s["by_speed"][v]["C_et"] if s["by_speed"][v]["C_et"] is not None else np.nan for v in sp]
            axes[0].plot(x, cet, "o-", label=labels.get(c, c))
            for ax, key in ((axes[1], "step_length"), (axes[2], "cadence")):
                y = [(s["by_speed"][v].get("naturalness") or {}).get(key) for v in sp]
                ax.plot(x, [np.nan if v is None else v for v in y], "o-", label=labels.get(c, c))
        axes[0].axhline(0.2, color="k", ls="--", lw=1, label="human C_et 0.2")
        axes[0].set_ylabel("C_et [J/(kg m)]")
        axes[1].set_ylabel("step length [m]")
        axes[2].set_ylabel("cadence [steps/min]")
        for ax in axes:
            ax.set_xlabel("commanded vx [m/s]")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(path, dpi=90)
        plt.close(fig)
        return path


def _mean_or_none(vals):
    v = np.array([x for x in vals if x is not None], float)
    v = v[np.isfinite(v)]
    return float(v.mean()) if len(v) else None
