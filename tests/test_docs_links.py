"""Every relative link and image of the tracked Markdown files points at something that exists.

Walks the Markdown files git tracks (``git ls-files '*.md'``) and checks each inline link or
image (``[x](path)``, ``![x](path)``), reference definition (``[x]: path``) and HTML
``<img src=...>`` / ``<a href=...>`` outside code: a relative target must exist (relative to
the file, ``/`` = the repository root), and an anchor (``#name``, ``file.md#name``) must be
one of the target file's headings, slugged as GitHub slugs them.  External links (a scheme
such as ``https:``) are not checked.  A file the prose cites as code (```python/rl/env.py```,
```robots/humanoid23/params.yaml:12```) must exist too, unless it is a pattern (``<name>``,
``{a,b}``, ``*``) or named as it was "at the run's commit".  ``python tests/test_docs_links.py``
prints every broken link.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import unicodedata
from functools import lru_cache
from pathlib import Path
from urllib.parse import unquote

import pytest

REPO = Path(__file__).resolve().parents[1]

_FENCE = re.compile(r"^\s{0,3}(`{3,}|~{3,})")
_CODE_SPAN = re.compile(r"(`+)(?:(?!\1).)+?\1")
_INLINE = re.compile(
    r"!?\[(?:[^\[\]]|\[[^\[\]]*\])*\]\(\s*(<[^>]*>|[^\s()]*(?:\([^\s()]*\)[^\s()]*)*)(?:\s+[\"'(][^)]*)?\s*\)"
)
_REFDEF = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*(<[^>]*>|\S+)")
_HTML = re.compile(r"<(?:img|a|source)\b[^>]*?\b(?:src|href)\s*=\s*[\"']([^\"']*)[\"']", re.I)
_SCHEME = re.compile(r"^[a-zA-Z][a-zA-Z0-9+.-]*:")
_HEADING = re.compile(r"^\s{0,3}(#{1,6})\s+(.*?)\s*#*\s*$")


def tracked_markdown() -> list[Path]:
    out = subprocess.run(
        ["git", "ls-files", "-z", "--", "*.md"], cwd=REPO, capture_output=True, check=True
    ).stdout.decode()
    return [REPO / p for p in out.split("\0") if p and (REPO / p).is_file()]


def _prose_lines(text: str):
    """(line number, line with code spans blanked, line) for the lines outside fenced code blocks."""
    fence = None
    for no, line in enumerate(text.splitlines(), 1):
        m = _FENCE.match(line)
        if m:
            mark = m.group(1)
            if fence is None:
                fence = mark[0] * len(mark)
            elif mark.startswith(fence):
                fence = None
            continue
        if fence is None:
            yield no, _CODE_SPAN.sub(lambda c: " " * len(c.group(0)), line), line


def links(path: Path) -> list[tuple[int, str]]:
    """(line, target) of every link, image and reference definition of a Markdown file."""
    out = []
    for no, line, _ in _prose_lines(path.read_text(encoding="utf-8")):
        for rx in (_INLINE, _REFDEF, _HTML):
            for m in rx.finditer(line):
                t = m.group(1).strip()
                if t.startswith("<") and t.endswith(">"):
                    t = t[1:-1]
                out.append((no, t))
    return out


_CITED = re.compile(r"`((?:python|cpp|robots|benchmarks|tests|docs|cmake)/[^`\s]+)`(?! at the run's commit)")
_PATTERN = re.compile(r"[<>{}*…]")


def cited(path: Path) -> list[tuple[int, str]]:
    """(line, path) of every repository file a Markdown file cites in a code span."""
    out = []
    for no, _, line in _prose_lines(path.read_text(encoding="utf-8")):
        for m in _CITED.finditer(line):
            target = re.split(r"[:#]", m.group(1), maxsplit=1)[0]
            if not _PATTERN.search(target):
                out.append((no, target))
    return out


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: the text without markup, lower case, punctuation dropped
    (hyphens and underscores kept), each space a hyphen."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # links and images: their text
    text = re.sub(r"<[^>]+>", "", text)  # inline HTML
    text = unicodedata.normalize("NFC", text).lower()
    text = "".join(ch for ch in text if ch in "-_ " or unicodedata.category(ch)[0] in "LNM")
    return text.replace(" ", "-")


@lru_cache(maxsize=None)
def anchors(path: Path) -> frozenset[str]:
    """The heading anchors of a Markdown file (repeated headings get -1, -2, ... as on GitHub),
    plus explicit ``<a name=...>`` / ``id=...`` anchors."""
    seen: dict[str, int] = {}
    out = set()
    text = path.read_text(encoding="utf-8")
    for _, _, line in _prose_lines(text):
        m = _HEADING.match(line)
        if m:
            s = slug(m.group(2))
            n = seen.get(s, 0)
            seen[s] = n + 1
            out.add(s if n == 0 else f"{s}-{n}")
    out.update(re.findall(r"<a\s+(?:name|id)\s*=\s*[\"']([^\"']+)[\"']", text, re.I))
    return frozenset(out)


def broken(path: Path) -> list[str]:
    """'file:line: target (why)' for each broken relative link of a Markdown file."""
    bad = []
    rel = path.relative_to(REPO).as_posix()
    for no, target in links(path):
        if not target or _SCHEME.match(target) or target.startswith("//"):
            continue
        file_part, _, anchor = target.partition("#")
        file_part = unquote(file_part.split("?", 1)[0])
        if file_part:
            dest = (REPO / file_part.lstrip("/")) if file_part.startswith("/") else (path.parent / file_part)
            dest = Path(dest).resolve()
            if not dest.exists():
                bad.append(f"{rel}:{no}: {target} (no such file)")
                continue
            if not dest.is_relative_to(REPO):
                bad.append(f"{rel}:{no}: {target} (outside the repository)")
                continue
        else:
            dest = path
        if anchor and dest.suffix == ".md" and dest.is_file() and unquote(anchor) not in anchors(dest):
            bad.append(f"{rel}:{no}: {target} (no heading #{anchor} in {dest.relative_to(REPO).as_posix()})")
    for no, target in cited(path):
        if not (REPO / target).exists():
            bad.append(f"{rel}:{no}: `{target}` (cited, no such file)")
    return bad


needs_git = pytest.mark.skipif(
    shutil.which("git") is None or not (REPO / ".git").exists(), reason="needs a git checkout"
)


def test_slug_is_githubs():
    assert slug("`gaitopt solve` as a user runs it (whole command)") == "gaitopt-solve-as-a-user-runs-it-whole-command"
    assert (
        slug("The imitation trade-off (`python -m eval.tradeoff`)") == "the-imitation-trade-off-python--m-evaltradeoff"
    )
    assert slug("Sweeps: [rl.sweep](x.md) & more") == "sweeps-rlsweep--more"


def test_the_checker_finds_broken_links(tmp_path, monkeypatch):
    monkeypatch.setattr(sys.modules[__name__], "REPO", tmp_path)
    (tmp_path / "img").mkdir()
    (tmp_path / "img" / "a.png").write_bytes(b"")
    doc = tmp_path / "doc.md"
    doc.write_text(
        "# Top\n\n## A `b` c\n\n[ok](img/a.png) ![ok](./img/a.png) [ok](#a-b-c) [ok](doc.md#top)\n"
        "[ext](https://example.org/x.png) `[not a link](nowhere.png)`\n"
        "```\n![in code](nowhere.png)\n```\n"
        '![bad](img/b.png) [bad](#nope) <img src="img/c.png"> [bad](doc.md#nope)\n'
        "[ref]: missing.md\n"
        "`docs/doc.md` `docs/gone.py:3` `robots/<name>/x.h5` `docs/old.yaml` at the run's commit\n",
        encoding="utf-8",
    )
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "doc.md").write_text("", encoding="utf-8")
    anchors.cache_clear()
    found = broken(doc)
    assert [b.split(": ", 1)[1] for b in found] == [
        "img/b.png (no such file)",
        "#nope (no heading #nope in doc.md)",
        "doc.md#nope (no heading #nope in doc.md)",
        "img/c.png (no such file)",
        "missing.md (no such file)",
        "`docs/gone.py` (cited, no such file)",
    ]


@needs_git
def test_every_relative_link_and_image_resolves():
    files = tracked_markdown()
    assert any(p.name == "README.md" and p.parent == REPO for p in files)
    bad = [b for p in files for b in broken(p)]
    assert not bad, "broken links in tracked Markdown:\n" + "\n".join(bad)


if __name__ == "__main__":
    found = [b for p in tracked_markdown() for b in broken(p)]
    print("\n".join(found) or "no broken links")
    sys.exit(1 if found else 0)
