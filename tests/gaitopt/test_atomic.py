"""gaitopt.atomic's write helpers: whole files or none, the usual permissions, no temporaries left."""

import os
import stat

import pytest

from gaitopt.atomic import atomic_copy, atomic_write_bytes, atomic_write_text


def _mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


def _usual_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def test_write_bytes_and_text_replace_the_file_whole(tmp_path):
    dst = tmp_path / "out.bin"
    dst.write_bytes(b"old contents that are longer than the new ones")
    atomic_write_bytes(dst, b"\x00\x01new")
    assert dst.read_bytes() == b"\x00\x01new" and _mode(dst) == _usual_mode()
    text = tmp_path / "out.md"
    atomic_write_text(str(text), "a\r\nb\nü\n")  # no newline translation; UTF-8
    assert text.read_bytes() == "a\r\nb\nü\n".encode("utf-8")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.bin", "out.md"]


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    dst = tmp_path / "out.txt"
    dst.write_text("old")
    with pytest.raises(UnicodeEncodeError):
        atomic_write_text(dst, "caf\u00e9", encoding="ascii")
    with pytest.raises(TypeError):
        atomic_write_bytes(dst, "not bytes")  # type: ignore[arg-type]
    assert dst.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["out.txt"]
    with pytest.raises(FileNotFoundError):
        atomic_write_text(tmp_path / "missing" / "x.txt", "x")


def test_copy_gives_the_usual_permissions_and_skips_the_same_file(tmp_path):
    src = tmp_path / "src.png"
    src.write_bytes(b"\x89PNG data")
    os.chmod(src, 0o600)
    dst = tmp_path / "copy.png"
    atomic_copy(src, dst)
    assert dst.read_bytes() == b"\x89PNG data" and _mode(dst) == _usual_mode()
    atomic_copy(dst, str(dst))  # the same file: left as it is (not truncated)
    assert dst.read_bytes() == b"\x89PNG data"
    with pytest.raises(FileNotFoundError):
        atomic_copy(tmp_path / "absent.png", dst)
    assert dst.read_bytes() == b"\x89PNG data"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["copy.png", "src.png"]
