"""The policy controller: the observation is engine independent, bad metadata is refused."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from eval import EvalError
from eval.controllers.policy import PolicyController, observation_from_state
from eval.sim import RobotState
from gaitopt.integrity import write_sealed_json


def test_observation_pybullet_equals_mujoco(sim, robot):
    """Same physical state set in PyBullet and MuJoCo -> the same rl.observation vector (1e-6)."""
    import mujoco

    from rl.observation import ObservationScales, build_observation

    m = mujoco.MjModel.from_xml_path(str(robot.mjcf_path))
    d = mujoco.MjData(m)
    jadr = [m.joint(n).qposadr[0] for n in robot.joint_names]
    vadr = [m.joint(n).dofadr[0] for n in robot.joint_names]
    free = next(i for i in range(m.njnt) if m.jnt_type[i] == mujoco.mjtJoint.mjJNT_FREE)
    qa, va = m.jnt_qposadr[free], m.jnt_dofadr[free]
    rng = np.random.default_rng(7)
    scales = ObservationScales()
    for _ in range(3):
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        pos, v, w = rng.normal(size=3) + [0, 0, 1.5], rng.normal(size=3), rng.normal(size=3)
        q = rng.uniform(robot.q_min, robot.q_max)
        dq = rng.normal(size=robot.nu)
        cmd, phase, prev = rng.normal(size=3), rng.uniform(), rng.normal(size=robot.nu)
        # PyBullet: set, read back through the harness's state extraction
        sim.set_state(pos, quat, q, dq, v, w)
        obs_pb = observation_from_state(sim.state(with_com=False), cmd, phase, prev, robot.standing_q, scales)
        # MuJoCo: freejoint qpos [pos, quat wxyz], qvel [lin vel world, ang vel body]
        d.qpos[qa : qa + 7] = np.concatenate([pos, quat])
        d.qvel[va : va + 6] = np.concatenate([v, w])
        d.qpos[jadr], d.qvel[vadr] = q, dq
        mujoco.mj_forward(m, d)
        obs_mj = build_observation(
            d.qpos[None, qa + 3 : qa + 7],
            d.qvel[None, va : va + 3],
            d.qvel[None, va + 3 : va + 6],
            d.qpos[jadr][None],
            d.qvel[vadr][None],
            cmd[None],
            np.array([phase]),
            prev[None],
            robot.standing_q,
            scales,
        )[0]
        np.testing.assert_allclose(obs_pb, obs_mj, atol=1e-6, rtol=0)


def _mutated(src, tmp_path, name, fn):
    dst = tmp_path / name
    shutil.copytree(src, dst)
    meta = json.loads((dst / "policy.json").read_text())
    fn(meta)
    write_sealed_json(dst / "policy.json", meta)  # a policy made so, not a corrupted one
    return str(dst)


@pytest.mark.parametrize(
    "name,fn,msg",
    [
        ("hash", lambda m: m["robot"].update(model_hash="0" * 64), "robot hash mismatch"),
        ("order", lambda m: m["joint_names"].reverse(), "joint order mismatch"),
        (
            "obs",
            lambda m: (m.update(num_obs=m["num_obs"] + 1), m["observation_layout"].append(["extra", 1])),
            "observation size/layout mismatch",
        ),
        ("pd", lambda m: m["control"].update(pd_hz=0), "PD rate mismatch"),
        ("rate", lambda m: m["control"].update(policy_hz=33), "does not divide"),
    ],
)
def test_metadata_mismatch_refused(zero_policy, robot, tmp_path, name, fn, msg):
    bad = _mutated(zero_policy, tmp_path, name, fn)
    with pytest.raises(EvalError) as ei:
        PolicyController(bad, robot)
    assert msg in str(ei.value) and "\n" not in str(ei.value)


def test_zero_policy_holds_stance(zero_policy, robot, sim):
    """A policy with zero actions behaves like the PD stand controller (TorchScript and weights agree)."""
    from eval.experiments.common import run_episode

    for backend in ("weights", "torchscript"):
        ctrl = PolicyController(zero_policy, robot, backend=backend)
        log = run_episode(sim, ctrl, lambda t: np.zeros(3), 1.0)
        assert not np.isfinite(log["fall_time"])
        assert np.allclose(log["phase"][:3], [0.0, 0.02, 0.04])  # 1 Hz clock at 50 Hz
    st = RobotState(
        0.0, np.zeros(3), np.array([1.0, 0, 0, 0]), np.zeros(3), np.zeros(3), robot.standing_q, np.zeros(robot.nu)
    )
    assert ctrl.observe(st, np.zeros(3)).shape == (ctrl.meta["num_obs"],)


def _cli(*args):
    env = dict(os.environ, PYTHONPATH=os.path.join(os.path.dirname(__file__), "..", "..", "python"))
    return subprocess.run(
        [sys.executable, "-m", "eval.benchmark", *args], capture_output=True, text=True, env=env, timeout=120
    )


def test_cli_bad_input_exit_2(tmp_path, zero_policy):
    r = _cli("--policy", str(tmp_path / "missing"), "--out", str(tmp_path / "rep"))
    assert r.returncode == 2 and r.stderr.strip().count("\n") == 0 and "error:" in r.stderr
    r = _cli("--out", str(tmp_path / "rep"))
    assert r.returncode == 2 and "nothing to run" in r.stderr
    bad = _mutated(zero_policy, tmp_path, "badhash", lambda m: m["robot"].update(model_hash="f" * 64))
    r = _cli("--policy", bad, "--out", str(tmp_path / "rep"))
    assert r.returncode == 2 and "robot hash mismatch" in r.stderr and r.stderr.strip().count("\n") == 0


def test_cli_tiny_run(tmp_path):
    out = tmp_path / "rep"
    r = _cli(
        "--controller",
        "stand",
        "--quick",
        "--experiments",
        "push,walk",
        "--push-trials",
        "1",
        "--jobs",
        "1",
        "--no-progress",
        "--out",
        str(out),
    )
    assert r.returncode == 0, r.stderr
    res = json.loads((out / "results.json").read_text())
    assert res["summary"]["push"]["stand"]["linear"]["n"] == 1
    assert (out / "index.html").stat().st_size > 1000


def test_backends_agree_on_a_random_network(robot, tmp_path, metadata_for):
    """weights, TorchScript and ONNX (when onnxruntime is installed) give the same actions."""
    import torch

    from rl.policy import PolicyNet, export_policy

    meta = metadata_for(robot)
    torch.manual_seed(3)
    net = PolicyNet(meta["num_obs"], robot.nu, meta["network"]["hidden_dims"])
    with torch.no_grad():  # normalisation is part of every backend
        net.obs_mean.normal_()
        net.obs_std.uniform_(0.5, 2.0)
    d = tmp_path / "rand"
    export_policy(net, str(d), meta)
    backends = ["weights", "torchscript"]
    try:
        import onnxruntime  # noqa: F401

        backends.append("onnx")
    except ImportError:
        pass
    obs = np.random.default_rng(0).normal(size=(5, meta["num_obs"])).astype(np.float32)
    outs = {b: np.stack([PolicyController(str(d), robot, backend=b)._infer(o) for o in obs]) for b in backends}
    assert np.std(outs["weights"]) > 1e-3  # a network that does something
    for b in backends[1:]:
        np.testing.assert_allclose(outs[b], outs["weights"], atol=1e-5, rtol=1e-5)


def test_labels_and_video_file_names(tmp_path):
    """A run directory's policy/ is labelled by the run; labels become safe file names."""
    from eval.benchmark import _file_part
    from eval.controllers import controller_label

    assert controller_label("policy:runs/gait2/policy") == "gait2"
    assert controller_label("policy:runs/gait2/policy/") == "gait2"
    assert controller_label("policy:/x/exported_gait1") == "exported_gait1"
    assert controller_label("stand") == "stand"
    assert _file_part("runs/gait1/policy") == "runs_gait1_policy"
    assert "/" not in _file_part("../a b/c") and _file_part("") == "controller"


def _flipped(src, tmp_path, name):
    """A copy of the policy directory ``src`` with 64 bytes of ``name`` flipped."""
    dst = tmp_path / f"flip_{name}"
    shutil.copytree(src, dst)
    data = bytearray((dst / name).read_bytes())
    for i in range(len(data) // 2, min(len(data) // 2 + 64, len(data))):
        data[i] ^= 0x5A
    (dst / name).write_bytes(bytes(data))
    return dst


@pytest.mark.parametrize("name", ["policy.ts", "policy.onnx", "actor.pt"])
def test_corrupt_policy_file_is_refused_by_every_backend(zero_policy, robot, tmp_path, name):
    """One corrupt file in a policy directory: every backend refuses it, naming the file (the
    walking tests and the benchmark's torchscript / onnx trials never run on it)."""
    d = _flipped(zero_policy, tmp_path, name)
    want = f"policy {str(d)!r}: {d / name}: sha256 differs from the one in {d / 'policy.json'} (corrupted or replaced)"
    for backend in ("weights", "torchscript", "onnx"):
        with pytest.raises(EvalError) as ei:
            PolicyController(str(d), robot, backend=backend)
        assert str(ei.value) == want


def test_corrupt_policy_ts_refused_by_eval_walktest_and_benchmark(zero_policy, tmp_path):
    d = _flipped(zero_policy, tmp_path, "policy.ts")
    env = dict(os.environ, PYTHONPATH=os.path.join(os.path.dirname(__file__), "..", "..", "python"))
    r = subprocess.run(
        [sys.executable, "-m", "eval.walktest", "--policy", str(d)],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert r.returncode == 2 and r.stdout == "" and len(r.stderr.strip().splitlines()) == 1
    assert f"{d / 'policy.ts'}: sha256 differs from the one in {d / 'policy.json'}" in r.stderr
    r = _cli(
        "--policy",
        str(d),
        "--runtime",
        "torchscript",
        "--quick",
        "--experiments",
        "walk",
        "--no-progress",
        "--out",
        str(tmp_path / "rep"),
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert f"{d / 'policy.ts'}: sha256 differs" in r.stderr
    assert not (tmp_path / "rep" / "results.json").exists()


def test_a_run_folder_means_its_exported_policy(zero_policy, tmp_path, capsys):
    """``--policy RUN`` (an rl.train --out) is the run's policy/ (rl.rundir.RunDir.policy) for
    eval.walktest and eval.benchmark: a corrupt file in it is refused, naming the file there."""
    from eval.benchmark import main as benchmark_main
    from eval.walktest import main as walktest_main
    from rl.rundir import RunDir

    rd = RunDir(tmp_path / "run")
    os.makedirs(rd.path)
    shutil.move(_flipped(zero_policy, tmp_path, "actor.pt"), rd.policy)
    pol = Path(rd.policy)
    want = f"{pol / 'actor.pt'}: sha256 differs from the one in {pol / 'policy.json'}"
    assert walktest_main(["--policy", rd.path]) == 2
    err = capsys.readouterr().err.strip()
    assert want in err and len(err.splitlines()) == 1
    out = tmp_path / "rep"
    args = ["--policy", rd.path, "--quick", "--experiments", "walk", "--no-progress", "--out", str(out)]
    assert benchmark_main(args) == 2
    err = capsys.readouterr().err.strip()
    assert want in err and len(err.splitlines()) == 1
    assert not (out / "results.json").exists()


def test_edited_policy_json_is_refused(zero_policy, robot, tmp_path):
    from eval.controllers.policy import read_metadata

    dst = tmp_path / "edited"
    shutil.copytree(zero_policy, dst)
    meta = json.loads((dst / "policy.json").read_text())
    meta["control"]["action_scale"] = 2.5  # by hand, without resealing
    (dst / "policy.json").write_text(json.dumps(meta))
    for load in (read_metadata, lambda d: PolicyController(d, robot)):
        with pytest.raises(EvalError) as ei:
            load(str(dst))
        assert (
            str(ei.value) == f"policy {str(dst)!r}: {dst / 'policy.json'}: content does not match its hash "
            "(edited or corrupted)"
        )


def test_eval_walktest_output_is_checked_before_the_test_runs(zero_policy, tmp_path, capsys):
    from eval.walktest import main as walktest_main

    assert walktest_main(["--policy", zero_policy, "--json", str(tmp_path)]) == 2
    cap = capsys.readouterr()
    assert (
        cap.out == ""
        and cap.err.strip() == f"python -m eval.walktest: error: --json {tmp_path} is a directory; give a file name"
    )


def test_reuse_identities_include_the_policy_json_files_a_policy_supersedes(tmp_path):
    """A policy rewritten by rl.policy_meta (same files, same behaviour) is matched by --reuse
    under its current policy.json hash and those of the files it supersedes, nothing else."""
    import shutil

    from eval.benchmark import _identities, _plan_extra
    from gaitopt.gaits.library import file_sha256

    d = tmp_path / "gait3"
    repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    shutil.copytree(os.path.join(repo, "robots", "humanoid23", "policies", "gait3"), d)
    spec = f"policy:{d}"
    extra = _plan_extra([spec, "qp"], None)
    ids = _identities(spec, extra)
    assert ids[0] == file_sha256(d / "policy.json") and len(ids) == 2 and ids[1] != ids[0]
    assert _identities("qp", extra) == ["qp"]
