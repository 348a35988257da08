# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""The type stubs name exactly what the compiled module has: every public function, class and
member, and the keyword arguments of every function."""
import ast
import inspect
import re
from pathlib import Path

import surfgrasp
import surfgrasp._core as core

STUBS = Path(surfgrasp.__file__).with_name("_core.pyi")


def stub_tree():
    tree = ast.parse(STUBS.read_text())
    top = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            members = set()
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    members.add(item.name)
                elif isinstance(item, ast.AnnAssign):
                    members.add(item.target.id)
            top[node.name] = members
        elif isinstance(node, ast.FunctionDef):
            top[node.name] = [a.arg for a in node.args.args + node.args.kwonlyargs]
        elif isinstance(node, ast.AnnAssign) and node.target.id in ("__version__", "CLASSES", "SCENE_COLOURS"):
            top[node.target.id] = None
    return top


def test_every_name_has_a_stub_and_every_stub_a_name():
    stubs = stub_tree()
    module = {n for n in dir(core) if not n.startswith("_")} | {"__version__"}
    assert module == set(stubs)
    assert set(surfgrasp.__all__) == module


def test_classes_and_their_members():
    stubs = stub_tree()
    for name, members in stubs.items():
        obj = getattr(core, name)
        if not inspect.isclass(obj):
            continue
        have = {n for n in vars(obj) if not n.startswith("_")} | ({"__len__"} if "__len__" in vars(obj) else set())
        stubbed = {m for m in members if m != "__init__"}
        assert have == stubbed, name


def test_function_arguments():
    for name, args in stub_tree().items():
        obj = getattr(core, name)
        if inspect.isclass(obj) or args is None:
            continue
        sig = obj.__doc__.splitlines()[0]
        got = re.findall(r"(\w+): ", sig[sig.index("(") + 1:sig.rindex(")")])
        assert got == args, name
