"""``--help`` on every entry point prints its usage and exits 0 at once, starting no job."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from circuitc.cli.main import build_parser, main

ROOT = Path(__file__).resolve().parents[2]


def _commands() -> list[str]:
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    return sorted(sub.choices)


def _module_entry_points() -> list[str]:
    """Every ``python -m`` module of circuitc and sim: ``__main__.py`` and the files with a ``__main__`` guard."""
    found = []
    for package in ("circuitc", "sim"):
        for path in sorted((ROOT / package).rglob("*.py")):
            if path.name == "__main__.py" or re.search(r'^if __name__ == "__main__":', path.read_text(encoding="utf-8"), re.M):
                module = ".".join(path.relative_to(ROOT).with_suffix("").parts)
                found.append(module.removesuffix(".__main__"))
    return found


@pytest.mark.parametrize("command", _commands())
def test_every_command_has_help(command, capsys):
    with pytest.raises(SystemExit) as done:
        main([command, "--help"])
    assert done.value.code == 0
    assert capsys.readouterr().out.startswith(f"usage: circuitc {command}")


def test_the_module_entry_points_are_found():
    assert {"circuitc", "circuitc.logic.abc_compare", "sim.bench", "sim.regenerate_lut"} <= set(_module_entry_points())


@pytest.mark.parametrize("module", _module_entry_points())
def test_every_python_m_module_has_help(module, tmp_path):
    done = subprocess.run([sys.executable, "-m", module, "--help"], cwd=tmp_path, capture_output=True, text=True,
                          timeout=60, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.startswith("usage: "), done.stdout[:500]
    assert list(tmp_path.iterdir()) == []  # nothing written: the job did not start
