"""``circuitc run`` compiles its brain once: every stage takes the run's one CompiledCircuit."""

from __future__ import annotations

import sys

from circuitc.cli.main import main
from circuitc.errors import CircuitcError
from circuitc.logic import compile as logic_compile
from circuitc.pipeline import run as pipeline
from tests.pipeline.test_run import TINY
from tests.toolchain import require_tool


def count_compilations(monkeypatch) -> list[str]:
    """Wrap ``compile_tree`` wherever a module holds it; return the list each compilation appends to."""
    original = logic_compile.compile_tree
    calls: list[str] = []

    def counted(tree, *args, **kwargs):
        calls.append("compile_tree")
        return original(tree, *args, **kwargs)

    # every module that imported the function holds its own name for it: patch each one
    holders = [m for m in list(sys.modules.values())
               if getattr(m, "__name__", "").startswith("circuitc") and getattr(m, "compile_tree", None) is original]
    assert logic_compile in holders
    for module in holders:
        monkeypatch.setattr(module, "compile_tree", counted)
    return calls


def test_a_run_and_its_resume_each_compile_the_brain_once(tmp_path, monkeypatch, capsys):
    require_tool("gcc")
    # the stages that compile lazily import from these; load them before patching
    import circuitc.codegen.netlist  # noqa: F401
    import circuitc.lego.sensors  # noqa: F401

    calls = count_compilations(monkeypatch)
    out = tmp_path / "run"
    stages = list(pipeline.STAGES)

    def broken(ctx):
        raise CircuitcError("firmware", "disk on fire")

    # circuit, verify and transfer run, then the run stops at firmware
    monkeypatch.setattr(pipeline, "STAGES", [(n, f, broken if n == "firmware" else fn) for n, f, fn in stages])
    assert main(["run", "coevolve-obstacle-avoidance", "--out", str(out), *TINY]) == 2
    assert (out / "verify" / "stage.json").exists() and (out / "transfer" / "stage.json").exists()
    assert calls == ["compile_tree"]

    # the resumed run compiles once more for firmware and build, not once for each
    calls.clear()
    monkeypatch.setattr(pipeline, "STAGES", stages)
    assert main(["run", "coevolve-obstacle-avoidance", "--out", str(out), *TINY, "--resume"]) == 0
    assert (out / "firmware" / "stage.json").exists() and (out / "build" / "stage.json").exists()
    assert calls == ["compile_tree"]
    capsys.readouterr()
