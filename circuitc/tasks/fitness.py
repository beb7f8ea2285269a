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
a wall or an obstacle (for exploration: times the fraction of such steps).
"""

from __future__ import annotations

import numba
import numpy as np

from circuitc.tasks.config import FitnessSpec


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

    def _parts(self, rec: dict, light: np.ndarray | None):
        """The summed term of the task as ``(alpha, x, complement, y)``: the term is
        ``alpha * x' + beta * (1 - v) + gamma * y``, x' = 1 - x when *complement*, else x
        (None for a task scored after the trial)."""
        f = self.spec
        if f.function == "obstacle-avoidance":
            return rec["max_virtual_ir"] if f.response == "virtual-ir" else rec["max_ir"], False, rec["w"]
        if f.function == "box-pushing":
            return rec["front"], True, rec["wheel_diff"]
        if f.function == "phototaxis":
            return light, True, rec["w"]
        return None

    def _add_terms(self, parts, v) -> None:
        """Add the summed term of every step of *parts* (:meth:`_parts`, arrays ``[steps, n]``)."""
        f = self.spec
        x, complement, y = parts
        self.sum = _sum_terms(np.array(self.sum, dtype=np.float64), f.alpha, np.asarray(x, dtype=np.float64),
                              complement, f.beta, np.asarray(v, dtype=np.float64), f.gamma,
                              np.asarray(y, dtype=np.float64))

    def add(self, rec: dict, light: np.ndarray | None = None) -> None:
        """Add one step's records (and, for phototaxis, the brightest light reading in [0, 1])."""
        parts = self._parts(rec, light)
        if parts is not None:
            x, complement, y = parts
            self._add_terms((np.asarray(x)[None], complement, np.asarray(y)[None]), np.asarray(rec["v"])[None])
        if self.spec.bump:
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
        parts = self._parts(recs, None)
        if parts is not None:
            self._add_terms(parts, v)
        if self.spec.bump:
            self.contact = _running_sum(self.contact, recs["bump"].astype(np.float64))
        self.speed = _running_sum(self.speed, v)
        self.coverage = recs["coverage"][-1].copy()
        self.steps += len(v)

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
            return out + f.bump * self.contact / steps if f.bump else out
        return self.sum + f.bump * self.contact if f.bump else self.sum.copy()


def _running_sum(start: np.ndarray, terms: np.ndarray) -> np.ndarray:
    """``start + terms[0] + terms[1] + ...`` element-wise, added left to right (never numpy's
    pairwise summation), so the result is the step-by-step loop's to the last bit."""
    return _accumulate(np.array(start, dtype=np.float64), np.asarray(terms, dtype=np.float64))


@numba.njit(cache=True, nogil=True)
def _sum_terms(out, alpha, x, complement, beta, v, gamma, y):
    """Add ``alpha * x' + beta * (1 - v) + gamma * y`` of every step (rows of the [steps, n]
    arrays) to *out*, step after step (x' = 1 - x when *complement*): the one place the summed
    term of :class:`Penalty` is computed, for a single step and for a whole trial alike."""
    for s in range(x.shape[0]):
        for i in range(x.shape[1]):
            xs = 1.0 - x[s, i] if complement else x[s, i]
            out[i] += alpha * xs + beta * (1.0 - v[s, i]) + gamma * y[s, i]
    return out


@numba.njit(cache=True, nogil=True)
def _accumulate(out, terms):
    for s in range(terms.shape[0]):
        for i in range(terms.shape[1]):
            out[i] += terms[s, i]
    return out
