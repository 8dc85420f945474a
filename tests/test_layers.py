"""The layers of python/ import downward only, and no modules import each other in a cycle.

Every module under ``python/`` is parsed with :mod:`ast` (nothing is imported); each import
statement anywhere in a module (function-local ones included) is an edge to the project
module it names.  Layers, lowest first (``docs/architecture.md``):

0. base: ``gaitopt`` (the package ``__init__``), ``gaitopt.atomic``, ``gaitopt.arrays``,
   ``gaitopt.provenance``, ``gaitopt.locks``, ``gaitopt.integrity``,
   ``gaitopt.cliargs``;
1. robot: ``gaitopt.robot.*``;
2. gaits: ``gaitopt.gaits.*``;
3. optimizer: every other ``gaitopt`` module (``gaitopt._core``, the compiled core, included);
4. ``rl.*``;
5. ``eval.*``.

A module may import its own layer and the layers below; ``rl`` and ``eval`` import the robot
and gaits layers only (not the optimizer), ``eval`` also ``rl``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PYTHON = Path(__file__).resolve().parents[1] / "python"
#: Compiled modules (not parsed) and their layer's package.
COMPILED = ("gaitopt._core",)
LAYERS = ("base", "robot", "gaits", "optimizer", "rl", "eval")
#: Source files may have at most this many lines ("no source file over ~700 lines"); the RL
#: layer, in the shape of rsl_rl / mjlab (small files by role), at most RL_MAX_LINES.
MAX_LINES = 750
RL_MAX_LINES = 500


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PYTHON).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(PYTHON.rglob("*.py"))}


MODULES = _modules()
KNOWN = set(MODULES) | set(COMPILED)


def layer(name: str) -> str:
    if name in (
        "gaitopt",
        "gaitopt.atomic",
        "gaitopt.arrays",
        "gaitopt.provenance",
        "gaitopt.locks",
        "gaitopt.integrity",
        "gaitopt.cliargs",
    ):
        return "base"
    for pkg in ("robot", "gaits"):
        if name == f"gaitopt.{pkg}" or name.startswith(f"gaitopt.{pkg}."):
            return pkg
    top = name.split(".")[0]
    return "optimizer" if top == "gaitopt" else top


def _known_prefix(name: str) -> str | None:
    parts = name.split(".")
    for k in range(len(parts), 0, -1):
        cand = ".".join(parts[:k])
        if cand in KNOWN:
            return cand
    return None


def _imports(name: str, path: Path) -> list[tuple[str, int, bool]]:
    """(imported project module, line, function-local) of every import in module ``name``."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    local_lines = {
        n.lineno
        for f in ast.walk(tree)
        if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))
        for n in ast.walk(f)
        if isinstance(n, (ast.Import, ast.ImportFrom))
    }
    out = []
    for node in ast.walk(tree):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base_parts = package.split(".")
                base_parts = base_parts[: len(base_parts) - (node.level - 1)]
                base = ".".join(base_parts + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in KNOWN else base for a in node.names]
        for t in targets:
            mod = _known_prefix(t)
            if mod is not None and mod != name:
                out.append((mod, node.lineno, node.lineno in local_lines))
    return out


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def _allowed(src: str, dst: str) -> bool:
    a, b = layer(src), layer(dst)
    if a in ("rl", "eval"):
        return b in ("base", "robot", "gaits", "rl") or (a == "eval" and b == "eval")
    return LAYERS.index(b) <= LAYERS.index(a)


def test_the_layers_are_found():
    assert {layer(m) for m in MODULES} == set(LAYERS)
    assert layer("gaitopt.robot.spec") == "robot" and layer("gaitopt.gaits.library") == "gaits"
    assert layer("gaitopt.libbuild.tasks") == "optimizer" and layer("gaitopt._core") == "optimizer"


def test_no_layer_imports_upward():
    bad = [
        f"{src} (layer {layer(src)}) imports {dst} (layer {layer(dst)}) at line {line}"
        for src, edges in GRAPH.items()
        for dst, line, _ in edges
        if not _allowed(src, dst)
    ]
    assert not bad, "\n".join(bad)


def _cycles() -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w, _, _ in GRAPH.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycles():
    cycles = _cycles()
    assert not cycles, "import cycles: " + "; ".join(" <-> ".join(c) for c in cycles)


def test_the_checker_finds_a_cycle_and_an_upward_import():
    saved = dict(GRAPH)
    try:
        GRAPH["gaitopt.robot.spec"] = saved["gaitopt.robot.spec"] + [("gaitopt.verify", 1, False)]
        GRAPH["gaitopt.verify"] = saved["gaitopt.verify"] + [("gaitopt.robot.spec", 1, False)]
        assert _cycles()
        assert not _allowed("gaitopt.robot.spec", "gaitopt.verify")
        assert not _allowed("rl.env", "gaitopt.solve") and _allowed("eval.sim", "rl.env")
    finally:
        GRAPH.clear()
        GRAPH.update(saved)


def test_gaitopt_has_no_function_local_project_imports():
    """Function-local imports hid the old cycles; inside gaitopt only optional third-party
    dependencies (matplotlib, pybullet, torch, dask, ...) may be imported inside a function."""
    bad = [
        f"{src}:{line} imports {dst} inside a function"
        for src, edges in GRAPH.items()
        if src.split(".")[0] == "gaitopt"
        for dst, line, local in edges
        if local
    ]
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("name", sorted(MODULES))
def test_source_file_size(name):
    n = len(MODULES[name].read_text(encoding="utf-8").splitlines())
    limit = RL_MAX_LINES if layer(name) == "rl" else MAX_LINES
    assert n <= limit, f"{MODULES[name]} has {n} lines (split it by concern)"
