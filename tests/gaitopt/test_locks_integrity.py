"""The base layer's lock and content-hash helpers (gaitopt.locks, gaitopt.integrity)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pytest

from gaitopt.integrity import IntegrityError, read_sealed_json, seal, write_sealed_json
from gaitopt.locks import LockError, holder, is_locked, lock_file_of, output_lock


def test_second_holder_is_refused_with_the_first_ones_pid(tmp_path):
    with output_lock(tmp_path, "run"):
        assert is_locked(tmp_path)
        code = (
            "import sys; from gaitopt.locks import output_lock, LockError\n"
            "try:\n    with output_lock(sys.argv[1], 'run'): pass\n"
            "except LockError as e:\n    print(e); sys.exit(3)\n"
        )
        r = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True)
        assert r.returncode == 3
        assert f"pid {os.getpid()}" in r.stdout and "in use" in r.stdout
    assert not is_locked(tmp_path)


def test_lock_of_a_killed_process_is_taken_over_with_a_message(tmp_path):
    code = (
        "import sys, time; from gaitopt.locks import output_lock\n"
        "with output_lock(sys.argv[1]):\n    print('held', flush=True); time.sleep(60)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code, str(tmp_path)], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "held"
    dead = p.pid
    p.kill()
    p.wait()
    p.stdout.close()
    assert holder(lock_file_of(tmp_path))["pid"] == dead  # the file is left behind by SIGKILL
    msgs = []
    with output_lock(tmp_path, on_stale=msgs.append):
        assert holder(lock_file_of(tmp_path))["pid"] == os.getpid()
    assert len(msgs) == 1 and f"pid {dead}" in msgs[0] and "stale" in msgs[0]


def test_file_lock_sits_beside_the_file(tmp_path):
    target = tmp_path / "lib.h5"
    assert lock_file_of(target) == tmp_path / "lib.h5.lock"
    with output_lock(target):
        with pytest.raises(LockError):
            with output_lock(target):
                pass


def test_sealed_json_refuses_any_edit(tmp_path):
    p = tmp_path / "c.json"
    write_sealed_json(p, {"a": 1, "b": [1.5, "x"], "t": time.time()})
    assert read_sealed_json(p)["a"] == 1
    obj = json.loads(p.read_text())
    obj["a"] = 2
    p.write_text(json.dumps(obj))
    with pytest.raises(IntegrityError, match="does not match its hash"):
        read_sealed_json(p)
    p.write_text(p.read_text()[:10])
    with pytest.raises(IntegrityError, match="not valid JSON"):
        read_sealed_json(p)
    p.write_text(json.dumps({"a": 1}))
    with pytest.raises(IntegrityError, match="no content hash"):
        read_sealed_json(p)
    assert read_sealed_json(p, require=False) == {"a": 1}
    assert seal({"x": (1, 2)}) == seal({"x": [1, 2]})
