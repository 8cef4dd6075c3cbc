"""The hand-written _core.pyi describes exactly what the extension module exports."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import pantors
from pantors import _core


def _stub() -> ast.Module:
    return ast.parse((Path(pantors.__file__).parent / "_core.pyi").read_text())


def test_stub_names_match_the_module() -> None:
    tree = _stub()
    stub = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    module = {n for n in dir(_core) if not n.startswith("_")}
    assert stub == module


def test_stub_signatures_match_the_module() -> None:
    for node in _stub().body:
        if isinstance(node, ast.FunctionDef):
            params = list(inspect.signature(getattr(_core, node.name)).parameters)
            assert params == [a.arg for a in node.args.args], node.name
        elif isinstance(node, ast.ClassDef):
            cls = getattr(_core, node.name)
            members = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
            assert {m for m in members if m != "__init__"} <= set(dir(cls)), node.name


def test_py_typed_is_shipped() -> None:
    assert (Path(pantors.__file__).parent / "py.typed").exists()
