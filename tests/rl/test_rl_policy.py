"""Policy export (TorchScript, ONNX, policy.json) and the safe loader."""

import json
import os
import shutil

import numpy as np
import pytest
import torch

from gaitopt.integrity import write_sealed_json
from rl.policy import PolicyError, load_policy, load_torchscript


def test_export_is_loadable_and_complete(tiny_run, robot, library_path):
    _, summary = tiny_run
    pol = load_policy(summary["policy"])
    meta = pol.metadata
    assert meta["num_obs"] == 84 and meta["num_actions"] == 23
    assert [n for n, _ in pol.observation_layout][0] == "clock"
    assert meta["joint_names"] == list(robot.joint_names)
    assert meta["robot"]["model_hash"] == robot.model_hash
    assert meta["library"]["synthetic"] is True and len(meta["library"]["sha256"]) == 64
    assert meta["control"]["policy_hz"] == 50 and meta["control"]["pd_hz"] == 250
    assert meta["pd_gains"]["kp"] == [float(x) for x in robot.kp]
    assert meta["preset"] == "gait2" and meta["reward_weights"].get("imitation_feet", 0.0) == 0.0
    assert meta["balancer"] is not None
    obs = np.random.default_rng(0).normal(size=(5, 84)).astype(np.float32)
    a = pol(obs)
    assert a.shape == (5, 23) and np.all(np.isfinite(a))
    # the TorchScript export computes the same function
    ts = load_torchscript(summary["policy"])
    np.testing.assert_allclose(ts(torch.from_numpy(obs)).detach().numpy(), a, atol=1e-5)
    # and so does the ONNX export (run by onnx's reference evaluator)
    import onnx
    from onnx.reference import ReferenceEvaluator

    model = onnx.load(os.path.join(summary["policy"], "policy.onnx"))
    onnx.checker.check_model(model)
    (out,) = ReferenceEvaluator(model).run(None, {"obs": obs})
    np.testing.assert_allclose(out, a, atol=1e-4)
    # targets = standing pose + action scale * clipped action
    np.testing.assert_allclose(pol.targets(np.zeros((1, 23)))[0], robot.standing_q)


def test_loader_refuses_tampered_weights(tiny_run, tmp_path):
    src = tiny_run[1]["policy"]
    dst = tmp_path / "policy"
    shutil.copytree(src, dst)
    with open(dst / "actor.pt", "ab") as f:
        f.write(b"junk")
    with pytest.raises(PolicyError, match="sha256"):
        load_policy(str(dst))
    shutil.copy2(os.path.join(src, "actor.pt"), dst / "actor.pt")
    meta = json.loads((dst / "policy.json").read_text())
    meta["version"] = 99
    (dst / "policy.json").write_text(json.dumps(meta))  # edited: no longer matches its own hash
    with pytest.raises(PolicyError, match="policy.json: content does not match its hash"):
        load_policy(str(dst))
    write_sealed_json(dst / "policy.json", meta)  # sealed again: a policy of another version
    with pytest.raises(PolicyError, match="not an rl-policy"):
        load_policy(str(dst))


def test_policynet_round_trip_keeps_normalisation(tmp_path, robot):
    from rl.observation import observation_layout, observation_size
    from rl.policy import PolicyNet, export_policy

    lay = observation_layout(robot.nu)
    d = observation_size(lay)
    torch.manual_seed(0)
    net = PolicyNet(d, robot.nu, [32, 16])
    with torch.no_grad():
        net.obs_mean.uniform_(-1, 1)
        net.obs_std.uniform_(0.5, 2)
    meta = {
        "num_obs": d,
        "num_actions": robot.nu,
        "observation_layout": [[n, s] for n, s in lay],
        "joint_names": list(robot.joint_names),
        "standing_q": [float(x) for x in robot.standing_q],
        "control": {"action_scale": 0.25, "action_clip": 10.0},
        "network": {"hidden_dims": [32, 16], "activation": "elu"},
    }
    export_policy(net, str(tmp_path / "p"), meta)
    pol = load_policy(str(tmp_path / "p"))
    obs = torch.randn(4, d)
    np.testing.assert_allclose(pol(obs.numpy()), net(obs).detach().numpy(), atol=1e-6)
    bad = dict(meta, num_obs=d + 1)
    with pytest.raises(PolicyError, match="observation_layout"):
        export_policy(net, str(tmp_path / "q"), bad)


SHIPPED = os.path.join(os.path.dirname(__file__), "..", "..", "robots", "humanoid23", "policies")


@pytest.mark.parametrize("name", sorted(os.listdir(SHIPPED)) if os.path.isdir(SHIPPED) else [])
def test_shipped_policy_is_complete_and_walked(name, robot):
    """Each policy shipped with the robot: hashes verify, the three exports agree, its records say it walks."""
    d = os.path.join(SHIPPED, name)
    pol = load_policy(d)  # verifies the sha256 of every file policy.json names
    meta = pol.metadata
    assert meta["robot"]["model_hash"] == robot.model_hash and meta["joint_names"] == list(robot.joint_names)
    assert meta["preset"] == name.split("-")[0]
    obs = np.random.default_rng(1).normal(size=(3, meta["num_obs"])).astype(np.float32)
    a = pol(obs)
    np.testing.assert_allclose(load_torchscript(d)(torch.from_numpy(obs)).detach().numpy(), a, atol=1e-5)
    import onnx
    from onnx.reference import ReferenceEvaluator

    (out,) = ReferenceEvaluator(onnx.load(os.path.join(d, "policy.onnx"))).run(None, {"obs": obs})
    np.testing.assert_allclose(out, a, atol=1e-4)
    # the card's walking tests: MuJoCo at the exported iteration, PyBullet on the exported files
    import csv

    with open(os.path.join(d, "walktest_mujoco.csv"), encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["iteration"]) for r in rows][-1] == meta["iterations"] and rows[-1]["walks"] == "True"
    with open(os.path.join(d, "walktest_pybullet.json"), encoding="utf-8") as f:
        pb = json.load(f)
    assert pb["walks"] is True and len(pb["commands"]) == 6 and all(c["passed"] for c in pb["commands"])
    for name_ in ("README.md", "config.json", "curves.png"):
        assert os.path.getsize(os.path.join(d, name_)) > 0


SHIPPED = os.path.join(
    os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "robots", "humanoid23", "policies"
)


@pytest.mark.parametrize("name", ["gait1", "gait2", "gait2-auto", "gait3"])
def test_shipped_policies_pass_every_loader(name, tmp_path):
    """The committed policies (exported before policy.json was sealed, sealed since with their clock
    table) load: their files match the sha256 in policy.json; one flipped byte in a copy is refused."""
    from rl.policy import onnx_path, read_policy_json

    d = os.path.join(SHIPPED, name)
    with open(os.path.join(d, "policy.json"), encoding="utf-8") as f:
        assert "sha256" in json.load(f)  # sealed (python -m rl.policy_meta add-clock)
    pol = load_policy(d)
    obs = np.zeros((1, pol.metadata["num_obs"]), np.float32)
    np.testing.assert_allclose(load_torchscript(d)(torch.from_numpy(obs)).detach().numpy(), pol(obs), atol=1e-5)
    assert onnx_path(d) == os.path.join(d, "policy.onnx") and read_policy_json(d)["preset"] == name.split("-")[0]
    bad = tmp_path / name
    shutil.copytree(d, bad)
    data = bytearray((bad / "policy.onnx").read_bytes())
    data[len(data) // 2] ^= 0x01
    (bad / "policy.onnx").write_bytes(bytes(data))
    with pytest.raises(PolicyError, match=f"^{bad / 'policy.onnx'}: sha256 differs from the one in "):
        load_policy(str(bad))
