"""gaitopt.provenance: the commit a result is recorded with."""

import re
import shutil
import subprocess

import pytest

from gaitopt.provenance import REPO_ROOT, describe_commit, git_commit, machine


def test_outside_a_checkout_is_none(tmp_path):
    assert git_commit(tmp_path) is None


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
def test_a_checkout_gives_its_head_and_changes(tmp_path):
    def git(*args):
        subprocess.run(
            ["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=tmp_path, check=True, capture_output=True
        )

    git("init", "-q")
    (tmp_path / "a.txt").write_text("1\n")
    git("add", "a.txt")
    git("commit", "-qm", "one")
    head = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=tmp_path, capture_output=True, text=True, check=True
    ).stdout.strip()
    assert git_commit(tmp_path) == head
    (tmp_path / "b.txt").write_text("untracked files do not count\n")
    assert git_commit(tmp_path) == head
    (tmp_path / "a.txt").write_text("2\n")
    assert git_commit(tmp_path) == head + "+changes"
    # what logs and reports print names a commit that exists, and says the tree differed from it
    assert describe_commit(git_commit(tmp_path)) == f"{head} with uncommitted changes"
    git("cat-file", "-e", describe_commit(git_commit(tmp_path)).split()[0] + "^{commit}")


def test_describe_commit():
    assert describe_commit("cdb1e2a+changes") == "cdb1e2a with uncommitted changes"
    assert describe_commit("cdb1e2a") == "cdb1e2a"
    assert describe_commit(None) == describe_commit("") == "not recorded"
    assert describe_commit("cdb1e2a+changes", quote="`") == "`cdb1e2a` with uncommitted changes"
    assert describe_commit("cdb1e2a", quote="`") == "`cdb1e2a`" and describe_commit(None, quote="`") == "not recorded"


def test_default_root_is_this_repository():
    assert (REPO_ROOT / "python" / "gaitopt" / "provenance.py").is_file()
    c = git_commit()
    assert c is None or re.fullmatch(r"[0-9a-f]{4,40}(\+changes)?", c)


def test_machine_names_the_cpu_count_and_model():
    import os

    text = machine()
    assert re.fullmatch(rf"{os.cpu_count()} CPUs( \(.+\))?", text)
    if os.path.isfile("/proc/cpuinfo"):
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            if "model name" in f.read():
                assert "(" in text
