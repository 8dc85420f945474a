"""`gaitopt inspect`: table, plots, GIF and HTML of a (synthetic) library; bad input exits 2."""

from __future__ import annotations

import base64
import re

import h5py
import numpy as np
import pytest
from PIL import Image

from gaitopt.cli import main
from gaitopt.gaits.synthetic import write_synthetic_library
from gaitopt.robot import load_robot


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    spec = load_robot()
    path = tmp_path_factory.mktemp("insp") / "synth.h5"
    write_synthetic_library(
        str(path),
        spec.joint_names,
        spec.standing_q,
        robot_name=spec.name,
        robot_hash=spec.model_hash,
        base_height=float(spec.standing_base_height),
        grid_vx=(-0.2, 0.0, 0.2, 0.4),
        grid_vy=(-0.1, 0.0, 0.1),
        num_samples=32,
        failed_cells=[(3, 2)],
    )
    return path


def test_table(lib, capsys):
    assert main(["inspect", str(lib)]) == 0
    out = capsys.readouterr().out
    assert "(SYNTHETIC)" in out
    rows = [ln for ln in out.splitlines() if re.match(r"^\s*[+-]\d\.\d\d\s+[+-]\d\.\d\d\s", ln)]
    assert len(rows) == 12
    assert sum(" failed " in r for r in rows) == 1
    assert "synthetic failure for tests" in out
    assert "12 cells: 11 solved, 0 mirrored, 1 failed" in out
    for col in ("period", "step L", "step W", "C_et", "C_mt", "tau/lim", "solve s", "iter"):
        assert col in out


def test_plots_video_html(lib, tmp_path, capsys):
    plots, html_dir, gif = tmp_path / "plots", tmp_path / "html", tmp_path / "gait.gif"
    rc = main(
        [
            "inspect",
            str(lib),
            "--plot",
            str(plots),
            "--video",
            str(gif),
            "--vx",
            "0.19",
            "--vy",
            "0.04",
            "--html",
            str(html_dir),
            "--fps",
            "8",
            "--cycles",
            "1",
            "--size",
            "96x72",
        ]
    )
    assert rc == 0
    names = sorted(p.name for p in plots.glob("*.png"))
    assert names == [
        "contact_vx+0.20_vy+0.00.png",
        "heatmap_convergence.png",
        "heatmap_cot.png",
        "heatmap_period.png",
        "heatmap_torque.png",
        "joints_vx+0.20_vy+0.00.png",
    ]
    for p in plots.glob("*.png"):
        with Image.open(p) as im:
            assert im.size[0] > 200
    frames = []
    with Image.open(gif) as im:
        assert im.size == (96, 72) and getattr(im, "n_frames", 1) >= 5
        for k in (0, im.n_frames // 2):
            im.seek(k)
            frames.append(np.asarray(im.convert("RGB"), dtype=float))
    assert frames[0].std() > 5  # not a blank image
    page = (html_dir / "index.html").read_text()
    assert page.count("data:image/png;base64,") == 6 and page.count("data:image/gif;base64,") == 1
    assert "<table>" in page and page.count("<tr") == 13
    assert 'src="http' not in page and 'src="file' not in page  # self-contained
    b64 = page.split("data:image/gif;base64,")[1].split('"')[0]
    assert base64.b64decode(b64)[:6] in (b"GIF89a", b"GIF87a")


@pytest.mark.parametrize(
    "make,extra,needle",
    [
        (None, [], "does not exist"),
        ("text", [], "not an HDF5 file"),
        ("h5", [], "not a gait library"),
        ("wronghash", [], "robot model hash"),
        ("lib", ["--video", "x.mp4"], "only animated GIF"),
        ("lib", ["--size", "big"], "expected WxH"),
        ("lib", ["--bogus"], "unrecognized arguments"),
    ],
)
def test_bad_input_is_one_line_exit_2(make, extra, needle, lib, tmp_path, capfd):
    path = tmp_path / "in.h5"
    if make == "text":
        path.write_text("not hdf5")
    elif make == "h5":
        with h5py.File(path, "w") as f:
            f.attrs["format"] = "something-else"
    elif make == "wronghash":
        spec = load_robot()
        write_synthetic_library(
            str(path), spec.joint_names, spec.standing_q, grid_vx=(0.0, 0.1), grid_vy=(0.0,), num_samples=8
        )
    elif make == "lib":
        path = lib
    rc = main(["inspect", str(path), *extra])
    err = capfd.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and err[0].startswith("gaitopt inspect: error:") and needle in err[0], err
