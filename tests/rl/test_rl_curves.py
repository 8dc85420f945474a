"""rl.curves: TensorBoard scalars back, resumed steps replace old ones, CSV and PNG written."""

import csv
import json
import os
import time

import numpy as np
import pytest

from rl import curves


def _write(run, steps, value, tag="train/mean_step_reward"):
    from torch.utils.tensorboard import SummaryWriter

    w = SummaryWriter(os.path.join(run, "tb"))
    for s in steps:
        w.add_scalar(tag, value(s), s)
        w.add_scalar("episode/length_s", 0.1 * s, s)
    w.close()


def test_read_plot_csv(tmp_path):
    run = tmp_path / "gaitX"
    _write(str(run), range(10), lambda s: float(s))
    time.sleep(0.05)  # a resumed run: a newer event file rewrites steps 5..11
    _write(str(run), range(5, 12), lambda s: 100.0 + s)
    (run / "config.json").write_text(json.dumps({"env": {"num_envs": 8}, "ppo": {"num_steps_per_env": 24}}))
    series = curves.read_scalars(run)
    x, y = series["train/mean_step_reward"]
    assert x.tolist() == list(range(12))
    assert y[:5].tolist() == [0.0, 1.0, 2.0, 3.0, 4.0]
    assert y[5:].tolist() == [100.0 + s for s in range(5, 12)]
    assert curves.steps_per_iteration(run) == 192
    first, last = curves.summary(series, "train/mean_step_reward", frac=0.1)
    assert first == 0.0 and last == 111.0
    png = curves.plot_run(run, tmp_path / "out" / "gaitX.png", series)
    assert png.stat().st_size > 1000 and png.read_bytes()[:4] == b"\x89PNG"
    with open(curves.write_csv(series, tmp_path / "out" / "gaitX.csv"), newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["iteration", "episode/length_s", "train/mean_step_reward"]
    assert len(rows) == 13 and float(rows[12][2]) == 111.0


def test_smooth_is_trailing_mean():
    y = np.array([1.0, 3.0, 5.0, 7.0])
    assert np.allclose(curves.smooth(y, 2), [1.0, 2.0, 4.0, 6.0])
    assert np.allclose(curves.smooth(y, 1), y)


def test_missing_run_is_a_clear_error(tmp_path, capsys):
    assert curves.main([str(tmp_path / "nope"), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "no TensorBoard logs" in err and "Traceback" not in err
    with pytest.raises(curves.CurvesError):
        curves.read_scalars(tmp_path)


def test_steps_per_iteration_checks_a_sealed_config(tmp_path):
    from gaitopt.integrity import write_sealed_json

    assert curves.steps_per_iteration(tmp_path) is None  # no config.json: iterations only
    cfg = tmp_path / "config.json"
    write_sealed_json(cfg, {"env": {"num_envs": 8}, "ppo": {"num_steps_per_env": 24}})
    assert curves.steps_per_iteration(tmp_path) == 192
    cfg.write_text(cfg.read_text().replace('"num_envs": 8', '"num_envs": 80'))  # edited by hand
    with pytest.raises(curves.CurvesError) as ei:
        curves.steps_per_iteration(tmp_path)
    assert str(ei.value) == f"{cfg}: content does not match its hash (edited or corrupted)"


def test_outputs_that_two_runs_share_or_that_are_folders_are_refused_first(tmp_path, capsys):
    """Two runs of one name would write one figure (the second silently replacing the first):
    refused before anything is written, as a figure path that is a folder and an -o that is a file."""
    a, b = tmp_path / "a" / "seed1", tmp_path / "b" / "seed1"
    for run in (a, b):
        _write(str(run), range(3), float)
    out = tmp_path / "out"
    assert curves.main([str(a), str(b), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert (
        err == f"python -m rl.curves: error: runs {a} and {b} are both named seed1: both would write "
        f"{out / 'seed1.png'}; plot them into separate -o folders"
    )
    assert not out.exists()
    (out / "seed1.csv").mkdir(parents=True)
    assert curves.main([str(a), "--out", str(out), "--csv"]) == 2
    assert (
        capsys.readouterr().err.strip() == f"python -m rl.curves: error: {out / 'seed1.csv'} is a folder, "
        f"where the output of {a} goes"
    )
    assert sorted(p.name for p in out.iterdir()) == ["seed1.csv"]  # no figure written before the refusal
    (tmp_path / "file").write_text("x")
    assert curves.main([str(a), "--out", str(tmp_path / "file")]) == 2
    assert (
        capsys.readouterr().err.strip()
        == f"python -m rl.curves: error: -o {tmp_path / 'file'}: exists and is not a folder"
    )
    assert curves.main([str(a), "--out", str(out)]) == 0 and (out / "seed1.png").read_bytes()[:4] == b"\x89PNG"
    assert sorted(p.name for p in out.iterdir()) == ["seed1.csv", "seed1.png"]  # no temporary file left
