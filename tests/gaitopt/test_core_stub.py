"""python/gaitopt/_core.pyi (type stub of the compiled core) names exactly what the module
exports: every public function, class and class member, so a binding change without a
regenerated stub fails here (regenerate: ``pybind11-stubgen gaitopt._core -o python``)."""

from __future__ import annotations

import ast
from pathlib import Path

from gaitopt import _core

STUB = Path(__file__).resolve().parents[2] / "python" / "gaitopt" / "_core.pyi"


def _stub_names() -> dict[str, set[str]]:
    tree = ast.parse(STUB.read_text())
    out: dict[str, set[str]] = {"": set()}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            out[""].add(node.name)
            out[node.name] = {n.name for n in node.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
            out[node.name] |= {
                t.id for n in node.body if isinstance(n, ast.AnnAssign) for t in [n.target] if isinstance(t, ast.Name)
            }
        elif isinstance(node, ast.FunctionDef):
            out[""].add(node.name)
    return out


def _public(obj) -> set[str]:
    return {n for n in vars(obj) if not n.startswith("_")}


def test_stub_lists_every_export_and_member():
    stub = _stub_names()
    exports = {n for n in dir(_core) if not n.startswith("_")}
    assert stub[""] == exports
    for name in exports:
        obj = getattr(_core, name)
        if isinstance(obj, type) and not issubclass(obj, Exception):
            assert {n for n in stub[name] if not n.startswith("_")} == _public(obj), name
