"""Measuring the compiler against Berkeley ABC, at the atom level and at the bit level.

Atom level: ABC gets the tree's own atom-level function (the unsimplified netlist as an AIG
over the canonical atoms, delays cut: state bits as inputs, next states as outputs) and runs
``strash; dc2; resyn2; dc2`` (resyn2 spelled out, see :mod:`circuitc.logic.external`); its
AND count is compared with ``aig_ands`` of our simplified netlist. ABC sees the same atoms
(``IR2 > 0.52`` and ``IR2 > 0.5199`` are one input for it too) but not the theory, so it
cannot know that ``s > 0.9`` implies ``s > 0.5``.

Bit level: Yosys synthesizes the exported Verilog of the simplified netlist and of the
unsimplified one (10-bit sensors, the comparators inside written bit by bit, see
:mod:`circuitc.logic.export.verilog`), ABC runs the same script on both, and the AND counts
are compared.

"The theory applies" to a case when some don't-care cube of the theory lies within the atoms
of an output (the tree reads atoms that constrain one another); "the theory helped" when our
own optimizer, run without the theory, ends with more AND nodes.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import asdict, dataclass
import json
import sys
from typing import Any, Sequence

from circuitc.logic.atoms import lower
from circuitc.logic.compile import compile_tree
from circuitc.logic.corpus import corpus, evolved_like
from circuitc.logic.export.blif import aig_blif
from circuitc.logic.export.verilog import netlist_verilog
from circuitc.logic.external import ABC_SCRIPT, abc_stats, yosys_blif
from circuitc.logic.passes import Options, optimize, theory_of

#: the verdicts of a row against its baseline
VERDICTS = ("win", "tie", "loss")


@dataclass(frozen=True)
class AtomRow:
    """One case of the atom-level comparison."""

    name: str
    atoms: int
    depth: int
    before: int           # AND nodes of the tree's own netlist
    abc: int              # after ABC's script
    mine: int             # aig_ands of compile_tree's netlist
    mine_no_theory: int   # our optimizer without the theory
    theory_applies: bool
    seconds: float        # compile_tree
    abc_seconds: float

    @property
    def verdict(self) -> str:
        """``win``, ``tie`` or ``loss`` for us against ABC."""
        return "win" if self.mine < self.abc else ("tie" if self.mine == self.abc else "loss")


def _theory_applies(tree) -> bool:
    aig, n_out, _ = lower(tree)
    theory = theory_of(aig)
    sup = aig.supports()
    for lit in aig.outputs:
        variables = [i for i in range(len(theory.atoms)) if sup[lit >> 1] >> i & 1]
        if theory.dc_cubes(variables, limit=1).cubes:
            return True
    return False


def atom_level(name: str, tree, depth: int = 0) -> AtomRow:
    """Compare one tree at the atom level (see the module docstring)."""
    start = time.perf_counter()
    compiled = compile_tree(tree)
    seconds = time.perf_counter() - start
    aig, keys = compiled.original.to_aig()
    blif = aig_blif(aig, [f"x{i}" for i in range(len(keys))], [f"z{i}" for i in range(len(aig.outputs))])
    start = time.perf_counter()
    _, after = abc_stats(blif, ABC_SCRIPT)
    abc_seconds = time.perf_counter() - start
    plain, _, _ = lower(tree)
    no_theory = optimize(plain, Options(use_theory=False)).num_ands()
    return AtomRow(name, compiled.metrics_before["atoms"], depth, compiled.metrics_before["aig_ands"], after.ands,
                   compiled.metrics_after["aig_ands"], no_theory, _theory_applies(tree), seconds, abc_seconds)


@dataclass(frozen=True)
class BitRow:
    """One case of the bit-level comparison (Yosys, then ABC's script)."""

    name: str
    original: int            # the unsimplified tree's Verilog, comparators bit by bit
    mine: int                # the simplified netlist's Verilog, the same form
    original_operators: int  # the unsimplified tree's Verilog with Verilog's > comparators

    @property
    def verdict(self) -> str:
        """``win``, ``tie`` or ``loss`` for the simplified netlist's Verilog."""
        return "win" if self.mine < self.original else ("tie" if self.mine == self.original else "loss")


def _bit_ands(net, comparators: str) -> int:
    return abc_stats(yosys_blif(netlist_verilog(net, comparators=comparators)), ABC_SCRIPT)[1].ands


def bit_level(name: str, tree) -> BitRow:
    """Compare the bit-level AND counts of the simplified and unsimplified Verilog (and of the
    unsimplified tree written with Verilog's comparison operators)."""
    compiled = compile_tree(tree)
    return BitRow(name, _bit_ands(compiled.original, "bits"), _bit_ands(compiled.netlist, "bits"),
                  _bit_ands(compiled.original, "operators"))


def _verdicts(rows: Sequence[AtomRow | BitRow]) -> dict[str, int]:
    """How many rows are wins, ties and losses."""
    return {v: sum(1 for r in rows if r.verdict == v) for v in VERDICTS}


def _atom_figures(rows: Sequence[AtomRow]) -> dict[str, object]:
    """The atom-level figures of :func:`summary`: split by whether the theory applies, what
    it helped, our optimizer without it against ABC, and the AND totals."""
    applies = [r for r in rows if r.theory_applies]
    helped = [r for r in rows if r.mine < r.mine_no_theory]
    return {
        "theory_applies": {**_verdicts(applies), "cases": len(applies)},
        "theory_helped": len(helped),
        "theory_helped_wins": sum(1 for r in helped if r.verdict == "win"),
        # our optimizer without the theory, against ABC (both purely Boolean)
        "boolean_only": {
            "win": sum(1 for r in rows if r.mine_no_theory < r.abc),
            "tie": sum(1 for r in rows if r.mine_no_theory == r.abc),
            "loss": sum(1 for r in rows if r.mine_no_theory > r.abc),
        },
        "ands": {"before": sum(r.before for r in rows), "abc": sum(r.abc for r in rows),
                 "mine": sum(r.mine for r in rows), "mine_no_theory": sum(r.mine_no_theory for r in rows)},
    }


def summary(rows: Sequence[AtomRow] | Sequence[BitRow]) -> dict:
    """Counts of wins, ties and losses (and, for atom rows, split by whether the theory applies)."""
    out: dict[str, object] = {"cases": len(rows), **_verdicts(rows)}
    if rows and isinstance(rows[0], AtomRow):
        out.update(_atom_figures([r for r in rows if isinstance(r, AtomRow)]))
    return out


#: the corpora quoted in docs/compiler.md: name -> corpus keyword arguments
CORPORA: dict[str, dict[str, Any]] = {
    "clustered": dict(count=60, clustered=True),
    "spread": dict(count=60, clustered=False),
    "independent": dict(count=60, independent=True),
}


def report(bit_cases: int = 30, deep: int = 60) -> dict:
    """Run every comparison of docs/compiler.md; return summaries and the non-win rows.

    Atom level on the three 60-tree corpora (depth 6-13, 5-80 atoms) and on *deep* pairs of
    depth-13 trees with 80 atoms (clustered and spread thresholds); bit level on the first
    *bit_cases* trees of the clustered and spread corpora.
    """
    out: dict = {"atom": {}, "bit": {}, "not_won": []}
    for name, kwargs in CORPORA.items():
        rows = [atom_level(c.name, c.tree, c.depth) for c in corpus(**kwargs)]
        out["atom"][name] = summary(rows)
        out["atom"][name]["max_seconds"] = round(max(r.seconds for r in rows), 3)
        out["not_won"] += [dict(asdict(r), corpus=name, verdict=r.verdict) for r in rows if r.verdict != "win"]
    rows = []
    for seed in range(deep):
        for clustered in (True, False):
            tree = evolved_like(seed, 13, 80, delays=0.05, clustered=clustered)
            rows.append(atom_level(f"d13-a80-{seed}{'c' if clustered else 's'}", tree, 13))
    out["atom"]["depth13_80atoms"] = summary(rows)
    out["atom"]["depth13_80atoms"]["max_seconds"] = round(max(r.seconds for r in rows), 3)
    out["not_won"] += [dict(asdict(r), corpus="depth13_80atoms", verdict=r.verdict) for r in rows if r.verdict != "win"]
    for name in ("clustered", "spread"):
        cases = corpus(**CORPORA[name])[:bit_cases]
        brow = [bit_level(c.name, c.tree) for c in cases]
        out["bit"][name] = summary(brow)
        out["bit"][name]["ands"] = {"original": sum(r.original for r in brow), "mine": sum(r.mine for r in brow),
                                    "original_operators": sum(r.original_operators for r in brow)}
        out["bit"][name]["losses"] = [asdict(r) for r in brow if r.verdict == "loss"]
    return out


def main(argv=None) -> int:
    """``python -m circuitc.logic.abc_compare [--bit-cases N] [--deep N]``: print :func:`report` as JSON; return 0."""
    parser = argparse.ArgumentParser(
        prog="python -m circuitc.logic.abc_compare",
        description="Compare the compiler with Berkeley ABC (and Yosys at the bit level) on the corpora of "
                    "docs/compiler.md and print the summaries as JSON. Needs berkeley-abc and yosys; the full "
                    "run takes minutes.")
    parser.add_argument("--bit-cases", type=int, default=30, metavar="N",
                        help="bit-level trees of each corpus (default 30)")
    parser.add_argument("--deep", type=int, default=60, metavar="N",
                        help="pairs of depth-13, 80-atom trees (default 60)")
    args = parser.parse_args(argv)
    json.dump(report(bit_cases=args.bit_cases, deep=args.deep), sys.stdout, indent=1)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
