"""Selection: tournaments on penalties (lower is better).

The paper does not give its selection scheme (SPEC.md section 2); circuitc uses tournament
selection: draw ``size`` members uniformly with replacement, keep the one with the lowest
penalty (a tie goes to the lower index, so the result is a pure function of the draws).
"""

from __future__ import annotations

import numpy as np


def tournament(rng: np.random.Generator, fitness, size: int) -> int:
    """Return the index of the winner of one tournament of *size* over *fitness* (penalties, a
    sequence or an array)."""
    entrants = rng.integers(len(fitness), size=size).tolist()
    best = entrants[0]
    for e in entrants[1:]:
        if fitness[e] < fitness[best] or (fitness[e] == fitness[best] and e < best):
            best = e
    return best


def ranking(fitness: np.ndarray) -> np.ndarray:
    """Return member indices from best (lowest penalty) to worst; ties keep index order."""
    return np.argsort(np.asarray(fitness), kind="stable")
