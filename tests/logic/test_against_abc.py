"""Measured against Berkeley ABC (strash; dc2; resyn2; dc2) on evolved-like trees.

Atom level: never more AND nodes than ABC, and strictly fewer where the theory helps. The quick
test runs a small corpus; the slow one the corpora quoted in docs/compiler.md. At the bit level
(Yosys, then ABC, on the exported Verilog, comparators written bit by bit) the simplified
circuit never takes more AND nodes than the unsimplified one, tree by tree.
"""

import pytest

from circuitc.logic.abc_compare import atom_level, bit_level, summary
from circuitc.logic.corpus import corpus
from tests.toolchain import require_tool


def check_atom_rows(rows):
    for r in rows:
        assert r.mine <= r.abc, r
        if r.mine < r.mine_no_theory:   # the theory helped: ABC cannot know it
            assert r.mine < r.abc, r


def test_small_corpus_never_more_than_abc():
    require_tool("berkeley-abc")
    cases = corpus(seed=7, count=8, depths=(6, 10), atom_range=(5, 30))
    rows = [atom_level(c.name, c.tree, c.depth) for c in cases]
    check_atom_rows(rows)
    assert summary(rows)["win"] >= 4


@pytest.mark.slow
@pytest.mark.parametrize("clustered", [True, False])
def test_corpus_never_more_than_abc(clustered):
    require_tool("berkeley-abc")
    rows = [atom_level(c.name, c.tree, c.depth) for c in corpus(count=60, clustered=clustered)]
    check_atom_rows(rows)


@pytest.mark.slow
@pytest.mark.parametrize("clustered", [True, False])
def test_bit_level_never_larger(clustered):
    require_tool("yosys")
    require_tool("berkeley-abc")
    rows = [bit_level(c.name, c.tree) for c in corpus(count=60, clustered=clustered)[:30]]
    for r in rows:
        assert r.mine <= r.original and r.mine <= r.original_operators, r
    assert sum(r.mine for r in rows) < sum(r.original for r in rows)
