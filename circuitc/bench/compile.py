"""``circuitc bench compile``: compile time and circuit size against ABC, side by side.

For evolved-like trees of depth 6, 10 and 13 with 20, 40 and 80 distinct atoms (two outputs,
a few delays; five trees per case), each case gives two rows:

* compile time of :func:`~circuitc.logic.compile_tree` (lowering, theory, minimization,
  netlist, bit-level proof), the slowest of the five trees, against the baseline: Berkeley ABC running
  ``strash; dc2; resyn2; dc2`` on the same atom-level function (a subprocess, so its time
  includes starting ABC), or, without ABC, building the unsimplified netlist;
* AND nodes of the simplified netlists (summed over the five trees) against ABC's results on
  the same functions (without ABC: against the unsimplified netlists).

Goals: under 1 s for a depth-13 tree with 20 atoms, under 10 s with 80. The
numbers are reported, never asserted. ``quick`` runs two small cases once.
"""

from __future__ import annotations

import functools
import time
from typing import Callable, TypeVar

from circuitc.bench import BenchRow
from circuitc.logic.compile import compile_tree
from circuitc.logic.corpus import evolved_like
from circuitc.logic.export.blif import aig_blif
from circuitc.logic.external import ABC, ABC_SCRIPT, abc_stats, have
from circuitc.logic.netlist import Netlist

FULL = [(d, a) for a in (20, 40, 80) for d in (6, 10, 13)]
QUICK = [(6, 20), (13, 20)]
#: trees drawn per case (the time row reports the slowest)
TREES = 5


_T = TypeVar("_T")


def _best(fn: Callable[[], _T], repeat: int) -> tuple[float, _T]:
    """The fastest of *repeat* (>= 1) calls of *fn*, seconds, and the last call's result."""
    best = None
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        elapsed = time.perf_counter() - start
        best = elapsed if best is None else min(best, elapsed)
    assert best is not None, "repeat must be at least 1"
    return best, result


def run(quick: bool = False) -> list[BenchRow]:
    """Run the compile benchmark; return its rows (see the module docstring)."""
    rows: list[BenchRow] = []
    use_abc = have(ABC)
    trees_per_case = 1 if quick else TREES
    for k, (depth, atoms) in enumerate(QUICK if quick else FULL):
        times, base_times, mine, base, before = [], [], 0, 0, 0
        for j in range(trees_per_case):
            tree = evolved_like(1000 * k + j, depth, atoms, outputs=2, delays=0.05)
            seconds, compiled = _best(functools.partial(compile_tree, tree), 1)
            times.append(seconds)
            mine += compiled.metrics_after["aig_ands"]
            before += compiled.metrics_before["aig_ands"]
            if use_abc:
                aig, keys = compiled.original.to_aig()
                blif = aig_blif(aig, [f"x{i}" for i in range(len(keys))], [f"z{i}" for i in range(len(aig.outputs))])
                base_s, (_, stats) = _best(functools.partial(abc_stats, blif, ABC_SCRIPT), 1)
                base += stats.ands
            else:
                base_s, _ = _best(functools.partial(Netlist.from_tree, tree), 3)
                base += compiled.metrics_before["aig_ands"]
            base_times.append(base_s)
        goal = {20: "; goal < 1 s", 80: "; goal < 10 s"}.get(atoms, "") if depth == 13 else ""
        case = f"depth {depth}, {atoms} atoms"
        spread = f"worst of {len(times)} trees (median {sorted(times)[len(times) // 2]:.3f} s){goal}"
        if use_abc:
            rows.append(BenchRow("compile", f"{case}: compile time", max(times), "s", max(base_times),
                                 "ABC strash; dc2; resyn2; dc2 (subprocess)", higher_is_better=False, note=spread))
            rows.append(BenchRow("compile", f"{case}: AND nodes", mine, "AND nodes", base,
                                 "ABC on the same atom-level function", higher_is_better=False,
                                 note=f"total over {len(times)} trees; unsimplified {before}"))
        else:
            rows.append(BenchRow("compile", f"{case}: compile time", max(times), "s", max(base_times),
                                 "building the unsimplified netlist", higher_is_better=False, note=spread))
            rows.append(BenchRow("compile", f"{case}: AND nodes", mine, "AND nodes", base, "unsimplified netlist",
                                 higher_is_better=False, note=f"total over {len(times)} trees; ABC not installed"))
    return rows
