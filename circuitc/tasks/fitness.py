"""The fitness functions of the paper's tasks (SPEC.md section 5), as penalties: lower is better.

Each is computed from the simulator's per-step records (:meth:`sim.core.Batch.step`), element
by element per robot, so a robot's penalty depends on its own trial only:

* ``obstacle-avoidance``: ``f = sum_t alpha*max_response(t) + beta*(1 - v(t)) + gamma*w(t)``,
  with max_response the largest normalized IR reading (``response = "ir"``) or the largest of
  eight virtual IR sensors around the body (``response = "virtual-ir"``, the co-evolution
  task), v the normalized forward speed in [-1, 1] and w the absolute normalized rotation
  speed in [0, 1];
* ``box-pushing``: ``f = sum_t alpha*(1 - s(t)) + beta*(1 - v(t)) + gamma*w(t)``, s the mean
  normalized reading of the front sensors IR2 and IR3, w the normalized difference of the
  two wheel speeds;
* ``exploration`` (after the whole trial): ``f = alpha*(1 - P) + beta*(1 - Avg)``, P the
  fraction of grid squares visited, Avg the mean normalized forward speed;
* ``phototaxis``: ``f = sum_t alpha*(1 - light(t)) + beta*(1 - v(t)) + gamma*w(t)``, light the
  brightest normalized light reading.

``bump`` (our addition, 0 in the paper's form) adds ``bump`` per step spent in contact with
a wall or an obstacle (for exploration: times the fraction of such steps); ``bump_trial`` (also
ours, 0 by default) adds ``bump_trial`` once to a trial in which the robot touched anything at
all, so that a robot which bumps briefly in one trial of many pays for that trial as a whole.
"""

from __future__ import annotations

import numba
import numpy as np

from circuitc.tasks.config import FitnessSpec
from sim.kernels import add_sums


class Penalty:
    """Accumulates the penalty of n robots over a trial; :meth:`value` returns it ``[n]``."""

    def __init__(self, spec: FitnessSpec, n: int):
        self.spec = spec
        self.sum = np.zeros(n)
        self.speed = np.zeros(n)
        self.contact = np.zeros(n)
        self.coverage = np.zeros(n)
        self.steps = 0

    @property
    def needs_light(self) -> bool:
        """True when :meth:`add` needs the brightest light reading."""
        return self.spec.function == "phototaxis"

    def terms(self) -> list[tuple[str, float, bool]] | None:
        """Return the task's summed term as ``(record, weight, complement)`` triples, added left
        to right: ``alpha * x' + beta * (1 - v) + gamma * y`` (x' = 1 - x for a complement). The
        records are rows of :meth:`sim.core.Batch.step`'s records, or ``light`` (the brightest
        light reading, phototaxis). None for a task scored after the trial."""
        f = self.spec
        if f.function == "obstacle-avoidance":
            x, complement, y = ("max_virtual_ir" if f.response == "virtual-ir" else "max_ir"), False, "w"
        elif f.function == "box-pushing":
            x, complement, y = "front", True, "wheel_diff"
        elif f.function == "phototaxis":
            x, complement, y = "light", True, "w"
        else:
            return None
        return [(x, f.alpha, complement), ("v", f.beta, True), (y, f.gamma, False)]

    def _add_terms(self, rows: list) -> None:
        """Add the summed term of every step of *rows* (one array ``[steps, n]`` per term)."""
        terms = self.terms()
        assert terms is not None  # rows are summed for a function with terms only
        self.sum = _sum_terms(np.array(self.sum, dtype=np.float64), np.array([t[1] for t in terms], dtype=np.float64),
                              np.array([t[2] for t in terms]), np.stack([np.asarray(r, dtype=np.float64) for r in rows]))

    def add(self, rec: dict, light: np.ndarray | None = None) -> None:
        """Add one step's records (and, for phototaxis, the brightest light reading in [0, 1])."""
        terms = self.terms()
        if terms is not None:
            self._add_terms([np.asarray(light if name == "light" else rec[name])[None] for name, _, _ in terms])
        if self.spec.counts_contact:
            self.contact += rec["bump"]
        self.speed += rec["v"]
        self.coverage = rec["coverage"]
        self.steps += 1

    def add_steps(self, recs: dict) -> None:
        """Add the records of several steps at once (arrays ``[steps, n]``, no light): the same
        sums, added in the same order, as :meth:`add` step after step."""
        v = recs["v"]
        if len(v) == 0:
            return
        if self.needs_light:
            raise ValueError("phototaxis needs the light readings of each step: use add()")
        terms = self.terms()
        if terms is not None:
            self._add_terms([recs[name] for name, _, _ in terms])
        if self.spec.counts_contact:
            self.contact = _running_sum(self.contact, recs["bump"].astype(np.float64))
        self.speed = _running_sum(self.speed, v)
        self.coverage = recs["coverage"][-1].copy()
        self.steps += len(v)

    def start_sums(self) -> dict[str, np.ndarray]:
        """Return the running sums so far, as :meth:`sim.core.Batch.rollout_sums` takes them to
        start from (``term``, ``v``, ``bump``)."""
        return {"term": self.sum, "v": self.speed, "bump": self.contact}

    def set_sums(self, sums: dict, steps: int) -> None:
        """Take the sums of :meth:`sim.core.Batch.rollout_sums` over *steps* more steps, started
        from :meth:`start_sums` with this task's :meth:`terms` (no light): the same state, to the
        last bit, as :meth:`add_steps` of those steps' records."""
        if self.needs_light:
            raise ValueError("phototaxis needs the light readings of each step: use add()")
        if steps <= 0:
            return
        if self.terms() is not None:
            self.sum = np.array(sums["term"], dtype=np.float64)
        if self.spec.counts_contact:
            self.contact = np.array(sums["bump"], dtype=np.float64)
        self.speed = np.array(sums["v"], dtype=np.float64)
        self.coverage = np.array(sums["coverage"], dtype=np.float64)
        self.steps += steps

    def reorder(self, index: np.ndarray) -> None:
        """Reorder the robots: robot k becomes the robot at ``index[k]``."""
        self.sum, self.speed, self.contact = self.sum[index], self.speed[index], self.contact[index]
        self.coverage = np.asarray(self.coverage)[index] if np.ndim(self.coverage) else self.coverage

    def value(self) -> np.ndarray:
        """Return the penalty of each robot's trial so far ``[n]``."""
        f = self.spec
        if f.function == "exploration":
            steps = max(self.steps, 1)
            out = f.alpha * (1.0 - self.coverage) + f.beta * (1.0 - self.speed / steps)
            out = out + f.bump * self.contact / steps if f.bump else out
        else:
            out = self.sum + f.bump * self.contact if f.bump else self.sum.copy()
        return out + f.bump_trial * (self.contact > 0.0) if f.bump_trial else out


def _running_sum(start: np.ndarray, terms: np.ndarray) -> np.ndarray:
    """``start + terms[0] + terms[1] + ...`` element-wise, added left to right (never numpy's
    pairwise summation), so the result is the step-by-step loop's to the last bit."""
    return _accumulate(np.array(start, dtype=np.float64), np.asarray(terms, dtype=np.float64))


@numba.njit(cache=True, nogil=True)
def _sum_terms(out, weight, complement, x):
    """Add ``weight[0] * x0 + weight[1] * x1 + ...`` of every step to *out*, step after step: x
    [terms, steps, n] holds each term's values (``xj = 1 - x[j]`` where ``complement[j]``).
    Each step is added by :func:`sim.kernels.add_sums`, the compiled rollout's own sum, with
    the terms as its record rows (its other two sums go to scratch)."""
    k, n = x.shape[0], x.shape[2]
    sums = np.zeros((n, 3))
    sums[:, 0] = out
    rows = np.arange(k)
    no_bump = np.zeros(n, dtype=np.bool_)
    for s in range(x.shape[1]):
        add_sums(0, n, x[:, s, :], no_bump, k, rows, weight, complement, 0, sums)
    out[:] = sums[:, 0]
    return out


@numba.njit(cache=True, nogil=True)
def _accumulate(out, terms):
    for s in range(terms.shape[0]):
        for i in range(terms.shape[1]):
            out[i] += terms[s, i]
    return out
