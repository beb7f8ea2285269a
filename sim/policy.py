"""Table policies: controllers made of comparisons and look-up tables, run inside the compiled
rollout (:meth:`sim.core.Batch.rollout_tables`).

A robot's policy is a set of *pairs*, one per bit of its command index. Pair p belongs to unit
``unit[p]`` and writes bit ``bit[p]`` of the index. Unit u compares ``n_atoms[u]`` pairs of
operands, atom k being ``L > R`` with L the robot's raw reading ``lcol[u, k]`` or, where that is
-1, the constant ``lval[u, k]`` (R likewise, from ``rcol``, ``rval``). The atom bits (bit k) and
the pair's delay state shifted left by ``shift[u]`` index the unit's table, which starts at
``offset[u]`` of *table*; an entry is the output bit | the next state << 1. ``state[p]`` holds
the pair's delay state and is updated in place. Robot r's pairs are ``pair_start[r]`` ...
``pair_start[r + 1] - 1``.

Index bits can also come from *gate blocks*, for circuits too large to tabulate. Robot r's
blocks are ``block_start[r]`` ... ``block_start[r + 1] - 1``; block k evaluates nodes
``block_nodes[k, 0]`` ... ``block_nodes[k, 1] - 1`` in that (topological) order and writes the
value of node ``block_root[k]`` to bit ``block_bit[k]``. Node j is, by ``node_kind[j]``: 0 an
atom ``L > R`` (``node_lcol``/``node_lval``, ``node_rcol``/``node_rval`` as above), 1 the
constant ``node_a[j]``, 2 the delay ``gate_state[node_slot[j]]``, 3 a gate of nodes a =
``node_a[j]`` and b = ``node_b[j]``: ``((a & b) | (orf & (a | b))) ^ inv`` (``node_orf``,
``node_inv``). After its nodes, the block's delays ``block_delays[k, 0]`` ...
``block_delays[k, 1] - 1`` store ``gate_state[d] = value of node delay_src[d]``.

This is the form a Boolean circuit over threshold comparisons takes once each of its outputs is
tabulated over its inputs (or laid out as gates); the simulator needs nothing else to know
about it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TablePolicy:
    """Table policies for the n robots of a batch (module docstring); arrays are int64."""

    pair_start: np.ndarray  # [n + 1]
    unit: np.ndarray        # [pairs]
    bit: np.ndarray         # [pairs]
    state: np.ndarray       # [pairs], updated in place
    n_atoms: np.ndarray     # [units]
    lcol: np.ndarray        # [units, atoms]
    lval: np.ndarray
    rcol: np.ndarray
    rval: np.ndarray
    shift: np.ndarray       # [units]
    offset: np.ndarray      # [units]
    table: np.ndarray       # [entries]
    # gate blocks (module docstring); none by default
    block_start: np.ndarray | None = None   # [n + 1]
    block_nodes: np.ndarray | None = None   # [blocks, 2]
    block_delays: np.ndarray | None = None  # [blocks, 2]
    block_root: np.ndarray | None = None    # [blocks]
    block_bit: np.ndarray | None = None
    node_kind: np.ndarray | None = None     # [nodes]
    node_a: np.ndarray | None = None
    node_b: np.ndarray | None = None
    node_orf: np.ndarray | None = None
    node_inv: np.ndarray | None = None
    node_lcol: np.ndarray | None = None
    node_lval: np.ndarray | None = None
    node_rcol: np.ndarray | None = None
    node_rval: np.ndarray | None = None
    node_slot: np.ndarray | None = None
    delay_src: np.ndarray | None = None     # [delays]
    gate_state: np.ndarray | None = None    # [delays], updated in place

    def __post_init__(self):
        if self.block_start is None:  # no gate blocks: empty arrays of the right kinds
            empty, pairs = np.zeros(0, np.int64), np.zeros((0, 2), np.int64)
            object.__setattr__(self, "block_start", np.zeros(len(self.pair_start), np.int64))
            for name in ("block_nodes", "block_delays"):
                object.__setattr__(self, name, pairs)
            for name in ("block_root", "block_bit", "node_kind", "node_a", "node_b", "node_orf", "node_inv",
                         "node_lcol", "node_lval", "node_rcol", "node_rval", "node_slot", "delay_src",
                         "gate_state"):
                object.__setattr__(self, name, empty.copy())

    @property
    def n(self) -> int:
        """How many robots the policy drives."""
        return len(self.pair_start) - 1
