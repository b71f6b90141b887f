"""The type stubs describe the extension module as built: the same functions, classes and
methods, nothing missing, nothing left over."""

from __future__ import annotations

import ast
import inspect
import pathlib

from declutter import _declutter

STUB = pathlib.Path(_declutter.__file__).with_name("_declutter.pyi")
if not STUB.exists():  # an installed wheel keeps the stub beside the module; a checkout too
    STUB = pathlib.Path(__file__).resolve().parents[1] / "declutter" / "_declutter.pyi"


def stub_names():
    tree = ast.parse(STUB.read_text())
    top, classes = set(), {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            top.add(node.name)
        elif isinstance(node, ast.ClassDef):
            classes[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        elif isinstance(node, ast.AnnAssign):
            top.add(node.target.id)
    return top, classes


def public(names):
    return {n for n in names if not n.startswith("_")}


def test_the_stubs_match_the_module():
    top, classes = stub_names()
    module = public(dir(_declutter)) - {"declutter"}
    built_classes = {n for n in module if inspect.isclass(getattr(_declutter, n))}
    assert set(classes) == built_classes
    assert top | {"__version__"} == (module - built_classes) | {"__version__"}
    for name, methods in classes.items():
        built = public(vars(getattr(_declutter, name)))
        assert public(methods) == built, name
