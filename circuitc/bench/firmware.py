"""``circuitc bench firmware``: the compiled circuit on the host, and its size on every target.

Rows, all for the paper's brain (SPEC 1.1) compiled through the logic netlist:

* nanoseconds per ``circuit_step`` of the host C build (a C loop over 4096 recorded input
  vectors, so no Python in the timed part), against the reference interpreter stepping one
  robot (``BatchInterpreter.step`` with n = 1) and the exact scalar reference (``evaluate``);
* nanoseconds per robot-step for 1024 robots at once: the host C through ctypes against the
  batched interpreter;
* bytes of code (``.text``) of ``circuit.o`` for each target whose cross compiler is installed,
  built with the target's flags (``-Os``); the RCX row is measured against the 512-byte goal.
"""

from __future__ import annotations

import time
from typing import cast

import numpy as np

from circuitc.bench import BenchRow, best_time
from circuitc.codegen.cemit import emit_core
from circuitc.codegen.host import HostCircuit
from circuitc.codegen.netlist import compile_for_firmware
from circuitc.codegen.targets import TARGETS
from circuitc.codegen.toolchains import check_target, tool_available
from circuitc.tree import PAPER_BRAIN, BatchInterpreter, evaluate, parse

RCX_CODE_GOAL = 512


def _c_ns_per_step(host: HostCircuit, raw: np.ndarray, quick: bool) -> float:
    iterations = 200_000 if quick else 5_000_000
    host.bench(1000, raw)  # warm up
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        host.bench(iterations, raw)
        best = min(best, (time.perf_counter() - start) / iterations)
    return best * 1e9


def run(quick: bool = False) -> list[BenchRow]:
    """Measure the host C against the interpreters and the code size per target; return the rows."""
    tree = parse(PAPER_BRAIN)
    result = compile_for_firmware(tree)
    ir = result.ir
    ref = BatchInterpreter(tree)
    rng = np.random.default_rng(2000)
    m = len(ref.layout)
    raw = rng.integers(0, 1024, (4096, m))
    core = emit_core(ir, title=PAPER_BRAIN)
    host = HostCircuit.build(core, layout=ref.layout)
    min_time = 0.05 if quick else 0.3
    rows = []

    c_ns = _c_ns_per_step(host, raw, quick)
    one = raw[:1]
    interp_ns = best_time(lambda: ref.step(one, raw=True), min_time=min_time) * 1e9
    vec = [int(v) for v in raw[0]]
    exact_ns = best_time(lambda: evaluate(tree, vec, raw=True), min_time=min_time) * 1e9
    rows.append(BenchRow("firmware", "paper brain: ns per circuit_step (host C) vs BatchInterpreter, 1 robot",
                         c_ns, "ns", interp_ns, "BatchInterpreter.step n=1", higher_is_better=False))
    rows.append(BenchRow("firmware", "paper brain: ns per circuit_step (host C) vs evaluate (exact)",
                         c_ns, "ns", exact_ns, "evaluate", higher_is_better=False))

    n = 256 if quick else 1024
    batch = raw[:n]
    c_batch = best_time(lambda: host.step(batch), min_time=min_time) / n * 1e9
    i_batch = best_time(lambda: ref.step(batch, raw=True), min_time=min_time) / n * 1e9
    rows.append(BenchRow("firmware", f"paper brain: ns per robot-step, {n} robots, host C via ctypes",
                         c_batch, "ns", i_batch, f"BatchInterpreter.step n={n}", higher_is_better=False))

    for name, target in TARGETS.items():
        if not (tool_available(target.cc) and tool_available(target.size_tool)):
            continue
        report = check_target(target, core.files(), glue=False)
        obj = report.object("circuit.c")
        if obj is None or not obj.ok:
            continue
        goal = RCX_CODE_GOAL if name == "rcx" else None
        note = f"{target.cc} {' '.join(target.core_flags)}; sections " + ", ".join(
            f"{k} {v}" for k, v in obj.sections.items())
        rows.append(BenchRow("firmware", f"paper brain: circuit.o code bytes, {name}", float(cast(int, obj.text)), "B",
                             float(goal) if goal else None, "512 B goal" if goal else "", higher_is_better=False,
                             note=note))
    return rows
