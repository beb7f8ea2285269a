"""Imports belong at a module's top: a function imports late only with its reason beside it.

A late import is allowed for a heavy optional dependency (Dask, DEAP, matplotlib, Gymnasium,
sympy) or a true import cycle, and says so in a comment on the line before the import (or before
the run of consecutive imports it belongs to) or at the end of one of those lines.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("circuitc", "sim")
#: packages not yet held to the rule (none now)
EXEMPT: tuple[str, ...] = ()


def _modules() -> list[Path]:
    files = sorted(p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py"))
    return [p for p in files if not p.relative_to(ROOT).as_posix().startswith(EXEMPT)]


def _import_runs(body: list[ast.stmt]) -> list[list[ast.stmt]]:
    """The runs of consecutive import statements in one statement list."""
    runs: list[list[ast.stmt]] = []
    current: list[ast.stmt] = []
    for stmt in body:
        if isinstance(stmt, (ast.Import, ast.ImportFrom)):
            current.append(stmt)
        else:
            if current:
                runs.append(current)
            current = []
    if current:
        runs.append(current)
    return runs


def _late_import_runs(tree: ast.Module) -> list[list[ast.stmt]]:
    """Every run of imports inside a function (at any depth) of *tree*."""
    runs = []
    for func in ast.walk(tree):
        if not isinstance(func, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        for node in ast.walk(func):
            for field in ("body", "orelse", "finalbody", "handlers"):
                block = getattr(node, field, None)
                if isinstance(block, list) and block and isinstance(block[0], ast.stmt):
                    runs.extend(_import_runs(block))
    return runs


def unexplained_late_imports(source: str) -> list[int]:
    """The line numbers of function-level imports in *source* that carry no comment."""
    lines = source.splitlines()
    bad = set()
    for run in _late_import_runs(ast.parse(source)):
        first = run[0].lineno
        before = lines[first - 2].strip() if first >= 2 else ""
        own = [lines[i - 1] for stmt in run for i in range(stmt.lineno, (stmt.end_lineno or stmt.lineno) + 1)]
        if not before.startswith("#") and not any("#" in line for line in own):
            bad.update(stmt.lineno for stmt in run)
    return sorted(bad)


def test_the_checker_sees_a_bare_late_import_and_accepts_a_reasoned_one():
    bare = "def f():\n    x = 1\n    import json\n    return json\n"
    reasoned = "def f():\n    # late: a true cycle\n    import json\n    import os\n    return json, os\n"
    same_line = "def f():\n    import json  # late: a cycle\n    return json\n"
    nested = "class A:\n    def f(self):\n        if True:\n            import json\n        return json\n"
    assert unexplained_late_imports(bare) == [3]
    assert unexplained_late_imports(reasoned) == []
    assert unexplained_late_imports(same_line) == []
    assert unexplained_late_imports(nested) == [4]
    assert unexplained_late_imports("import json\n\ndef f():\n    return json\n") == []


@pytest.mark.parametrize("path", _modules(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_function_level_imports_say_why(path):
    lines = unexplained_late_imports(path.read_text(encoding="utf-8"))
    assert not lines, (f"{path.relative_to(ROOT)}: function-level import at line(s) {lines} without a reason; "
                       "move it to the module's top, or say why on the line before (heavy optional "
                       "dependency, or which import cycle)")
