"""Every target's firmware cross-compiles, warnings as errors, against the stand-in SDK headers.

The core is compiled as strict C89 (``-std=c89 -pedantic -Wall -Wextra -Werror``), the glue
with ``-Wall -Wextra -Werror`` (plus ``-ffreestanding`` on bare-metal targets), compile only.
A missing cross compiler skips, except in CI (``CIRCUITC_REQUIRE_TOOLS=1``) where it fails.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

from circuitc.codegen.firmware import build_firmware
from circuitc.codegen.netlist import compile_for_firmware
from circuitc.codegen.targets import TARGETS
from circuitc.codegen.toolchains import check_target
from circuitc.errors import CircuitcError
from circuitc.tree import PAPER_BRAIN, parse
from tests.codegen.tree_ir import ir_from_tree
from tests.strategies import trees
from tests.toolchain import require_tool

STUBS = Path(__file__).resolve().parent.parent / "sdk_stubs"

#: a set of trees covering the glue's cases: fixed and positioned sensors, delays, light
#: sensors, sensor-sensor comparators, a constant circuit, many outputs
TREES = [
    "(PROG (> IR2 0.3) (OR (> IR3 IR0) (DELAY (> 0.6 IR5))))",
    "(PROG (> IR 0.1 0.5) (OR (> IR 0.5 IR 0.9) (DELAY (> 0.3 IR 0.5))))",
    "(PROG (> LIGHT 0.1 0.5) (NOT (> IR 0.5 0.2)))",
    "(PROG (> 0.3 0.2))",
    "(PROG (> IR1 0.1) (> IR1 0.2) (> IR1 0.3) (> IR1 0.4) (> IR1 0.5) (DELAY (DELAY (> IR6 0.7))))",
    PAPER_BRAIN,
]


def firmware_cases(target):
    """The firmware of every tree of TREES that the target can wire, through the shipped path
    (logic netlist -> IR -> C)."""
    out = []
    for text in TREES:
        ir = compile_for_firmware(parse(text)).ir
        try:
            out.append((text, build_firmware(ir, target, title=text)))
        except CircuitcError as err:
            assert "sensor ports" in err.what or "wires no LIGHT" in err.what, err
    return out


@pytest.mark.parametrize("name", list(TARGETS))
def test_target_cross_compiles_with_warnings_as_errors(name):
    target = TARGETS[name]
    require_tool(target.cc)
    require_tool(target.size_tool)
    cases = firmware_cases(target)
    assert len(cases) >= 3
    for text, fw in cases:
        report = check_target(target, fw.files, STUBS / name if name != "host" else None)
        assert report.status == "ok", (text, report.reason, [o.stderr for o in report.objects if not o.ok])
        assert {o.source for o in report.objects} == {"circuit.c", *target.glue_files}
        core = report.object("circuit.c")
        assert "-std=c89" in core.command and "-pedantic" in core.command and "-Werror" in core.command
        assert core.text and core.text > 0


def test_paper_brain_rcx_core_is_under_512_bytes():
    target = TARGETS["rcx"]
    require_tool(target.cc)
    require_tool(target.size_tool)
    from circuitc.codegen.cemit import emit_core

    core = emit_core(compile_for_firmware(parse(PAPER_BRAIN)).ir)
    report = check_target(target, core.files(), glue=False)
    assert report.ok
    assert report.object("circuit.c").text < 512


@pytest.mark.slow
@settings(max_examples=40, suppress_health_check=[HealthCheck.too_slow])
@given(tree=trees(sequential=True, max_leaves=16))
def test_random_trees_cross_compile_for_every_target(tree):
    """Random trees, gate for gate (tree_ir) and through the netlist, on every target."""
    for name, target in TARGETS.items():
        require_tool(target.cc)
        for ir in (ir_from_tree(tree), compile_for_firmware(tree).ir):
            check_one(name, target, ir)


def check_one(name, target, ir):
    """Build *ir*'s firmware for *target* (unless it cannot be wired) and cross-compile it."""
    try:
        fw = build_firmware(ir, target)
    except CircuitcError as err:
        assert "sensor ports" in err.what or "wires no LIGHT" in err.what
        return
    report = check_target(target, fw.files, STUBS / name if name != "host" else None)
    assert report.status == "ok", [o.stderr for o in report.objects if not o.ok]


def _wide_tree(n_outputs):
    """A tree of *n_outputs* comparators over three sensors (a circuit of that many outputs)."""
    return "(PROG " + " ".join(f"(> IR{k % 3} 0.{5 * k + 3:02d})" for k in range(n_outputs)) + ")"


@pytest.mark.parametrize("name", ["rcx", "nxt"])
def test_motor_tables_that_cannot_fit_the_robots_memory_are_refused(name):
    target = TARGETS[name]
    c_type, size = target.motors.c_type
    most = max(k for k in range(1, 17) if 2 * 2 ** k * size <= target.program_memory)
    assert most == {"rcx": 11, "nxt": 14}[name]
    with pytest.raises(CircuitcError) as err:
        build_firmware(compile_for_firmware(parse(_wide_tree(most + 1))).ir, target)
    assert err.value.where == f"--target {name}" and f"at most {most} outputs fit" in err.value.what
    fw = build_firmware(compile_for_firmware(parse(_wide_tree(most))).ir, target)
    require_tool(target.cc)
    require_tool(target.size_tool)
    report = check_target(target, fw.files, STUBS / name)
    assert report.status == "ok", report.reason
    assert report.object("main.c").sections[".rodata"] >= 2 * 2 ** most * size      # the tables, as narrow as said


@pytest.mark.parametrize("name", list(TARGETS))
def test_motor_tables_are_the_narrowest_type_that_holds_the_commands(name):
    target = TARGETS[name]
    c_type, _ = target.motors.c_type
    assert (c_type == "signed char") == (target.motors.limit <= 127)
    main = build_firmware(compile_for_firmware(parse(_wide_tree(3))).ir, target).files["main.c"]
    assert f"static const {c_type} motor_left[8]" in main and f"static const {c_type} motor_right[8]" in main
