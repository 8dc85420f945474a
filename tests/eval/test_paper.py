"""eval.paper: the paper's tables, one copy, shipped as package data of eval."""

import inspect
from importlib import resources
from pathlib import Path

import pytest
import yaml

import eval.paper as paper

REPO = Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared" / "paper" / "tables.yaml"  # the paper's source folder, where present


def test_tables_are_package_data_of_eval():
    res, src = paper.paper_results()
    assert src == paper.SOURCE == "python/eval/data/paper_tables.yaml" and (REPO / src).is_file()
    shipped = resources.files("eval").joinpath("data", "paper_tables.yaml")
    assert yaml.safe_load(shipped.read_text(encoding="utf-8"))["results"] == res
    assert res["push_recovery_percent"]["gait3"] == [58, 22, 52]
    assert res["cost_of_transport_J_per_kg_m"]["C_et"]["gait2"] == 0.54
    assert paper.paper_tables()["robot"]["dof_actuated"] == 23


def test_one_copy_no_machine_paths():
    code = inspect.getsource(paper)
    assert "/work/" not in code and 'shared/paper/tables.yaml")' not in code
    assert "0.91" not in code and "[58, 22, 52]" not in code  # no transcription of the tables in code


def test_results_are_copies():
    a, _ = paper.paper_results()
    a["push_recovery_percent"]["gait1"][0] = -1
    assert paper.paper_results()[0]["push_recovery_percent"]["gait1"][0] == 25


@pytest.mark.skipif(not SHARED.is_file(), reason="the paper's source folder is not beside this checkout")
def test_same_numbers_as_the_papers_source_folder():
    ours = yaml.safe_load((REPO / paper.SOURCE).read_text(encoding="utf-8"))
    assert ours == yaml.safe_load(SHARED.read_text(encoding="utf-8"))
