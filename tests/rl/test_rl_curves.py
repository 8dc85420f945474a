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
