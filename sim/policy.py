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

This is the form a Boolean circuit over threshold comparisons takes once each of its outputs is
tabulated over its inputs; the simulator needs nothing else to know about it.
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

    @property
    def n(self) -> int:
        """How many robots the policy drives."""
        return len(self.pair_start) - 1
