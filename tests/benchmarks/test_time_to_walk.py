"""benchmarks/time_to_walk.py on a run folder (rl.rundir.RunDir), without training: the report
from walktest.csv and pybullet.csv, the checks of the run folder before the rates are measured,
and a resume's PyBullet confirmations trimmed to the checkpoint, as rl.train trims walktest.csv."""

import datetime
import importlib.util
import os
from pathlib import Path

import pytest

from rl.checkpoint import save_checkpoint
from rl.rundir import RunDir, RunFolderError

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "time_to_walk.py"


@pytest.fixture(scope="module")
def ttw():
    spec = importlib.util.spec_from_file_location("time_to_walk", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _log(path, rows):
    with open(path, "w", encoding="utf-8", newline="") as f:
        f.write("iteration,samples,wall_s,pass_fraction,walks\r\n")
        f.writelines(f"{i},{s},{w},{p},{k}\r\n" for i, s, w, p, k in rows)


def test_report_only_reads_the_run_folder(ttw, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(ttw, "RESULTS", str(tmp_path / "results"))
    rd = RunDir(tmp_path / "run")
    os.makedirs(rd.path)
    argv = ["--preset", "gait3", "--out", rd.path, "--report-only", "--name", "t"]
    assert ttw.main(argv) == 2
    assert capsys.readouterr().err.strip() == f"python benchmarks/time_to_walk.py: error: no {rd.walktest}"
    _log(rd.walktest, [(25, 4800, 60.0, 0.5, False), (50, 9600, 120.0, 1.0, True)])
    _log(ttw.pybullet_csv(rd.path), [(50, 9600, 120.0, 1.0, True)])
    assert ttw.main(argv) == 0  # walks in both
    out = capsys.readouterr().out
    assert "WALKS in MuJoCo at iteration 50: 0.0 M samples, 2.0 min of training" in out
    assert "WALKS in MuJoCo and PyBullet at iteration 50" in out
    stem = f"time_to_walk_t_{datetime.date.today().isoformat()}"
    got = sorted(os.listdir(tmp_path / "results"))
    assert got == [f"{stem}.csv", f"{stem}.log", f"{stem}.png", f"{stem}_pybullet.csv"]
    assert (tmp_path / "results" / f"{stem}.csv").read_bytes() == Path(rd.walktest).read_bytes()  # copied


def test_the_run_folder_is_checked_before_the_rates_are_measured(ttw, tmp_path, capsys):
    rd = RunDir(tmp_path / "run")
    os.makedirs(ttw.pybullet_csv(rd.path))  # a folder where the benchmark writes a file
    with pytest.raises(RunFolderError) as ei:
        ttw.prepare_run_folder(rd, resume=False)
    assert str(ei.value) == f"--out {rd.path}: {ttw.pybullet_csv(rd.path)} is a folder, where the run writes a file"
    assert ttw.main(["--preset", "gait3", "--out", rd.path, "--minutes", "0.01"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"python benchmarks/time_to_walk.py: error: {ei.value}"
    os.rmdir(ttw.pybullet_csv(rd.path))
    os.makedirs(rd.checkpoints)
    save_checkpoint(rd.checkpoint, {"x": 1}, {"seed": 1}, iteration=49, wall_s=100.0)
    with pytest.raises(RunFolderError, match="already holds a run"):
        ttw.prepare_run_folder(rd, resume=False)


def test_resume_trims_the_pybullet_confirmations_past_the_checkpoint(ttw, tmp_path):
    rd = RunDir(tmp_path / "run")
    os.makedirs(rd.checkpoints)
    pb = ttw.pybullet_csv(rd.path)
    _log(pb, [(25, 4800, 60.0, 0.5, False), (75, 14400, 180.0, 1.0, True)])  # 75: a killed sitting's
    ttw.prepare_run_folder(rd, resume=True)  # no checkpoint yet: rl.train refuses the resume, nothing trimmed
    assert [r["iteration"] for r in ttw.read_csv_rows(pb)] == ["25", "75"]
    save_checkpoint(rd.checkpoint, {"x": 1}, {"seed": 1}, iteration=49, wall_s=100.0)  # 50 iterations done
    ttw.prepare_run_folder(rd, resume=True)
    assert [r["iteration"] for r in ttw.read_csv_rows(pb)] == ["25"]
