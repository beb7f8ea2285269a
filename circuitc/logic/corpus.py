"""Evolved-like circuit trees for benchmarks and tests, drawn from a seed.

GP trees after many generations of crossover are deep, uneven and redundant: the same
comparison appears in several places, thresholds on one sensor crowd around a few values (so
one comparison often implies another), near-equal thresholds spell the same raw comparison
(``IR2 > 0.52`` and ``IR2 > 0.5199``), comparisons are written both ways round (``(> 0.4 IR3)``)
and subtrees are copied whole. :func:`evolved_like` draws such a tree with a given depth and a
given number of distinct canonical atoms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from circuitc.tree.ast import Boolean, Compare, Const, Gate, Op, Prog, Sensor, SensorKind
from circuitc.tree.interpret import RAW_MAX


@dataclass(frozen=True)
class CorpusCase:
    """One generated tree with the parameters it was drawn with."""

    name: str
    tree: Prog
    depth: int
    atoms: int
    seed: int


def _const_text_in(lo: Fraction, hi: Fraction, rng: np.random.Generator, closed_low: bool) -> str | None:
    """A decimal literal t (at most 4 decimals) in [lo, hi) when *closed_low*, else in (lo, hi]."""
    for digits in (2, 3, 4):
        scale = 10**digits
        if closed_low:
            first, last = math.ceil(lo * scale), math.ceil(hi * scale) - 1
        else:
            first, last = math.floor(lo * scale) + 1, math.floor(hi * scale)
        first, last = max(first, 0), min(last, scale)
        if first <= last:
            k = int(rng.integers(first, last + 1))
            return f"{k // scale}.{str(k % scale).rjust(digits, '0')}"
    return None


def _above_compare(sensor: Sensor, threshold: int, rng: np.random.Generator) -> Compare:
    """A comparator equivalent to raw > threshold (0..1022), spelled as a GP tree would."""
    # raw/1023 > t <=> raw > floor(1023 t): t in [T/1023, (T+1)/1023)
    lo, hi = Fraction(threshold, RAW_MAX), Fraction(threshold + 1, RAW_MAX)
    text = _const_text_in(lo, hi, rng, closed_low=True)
    if text is None:  # no 4-decimal literal in the interval: spell the fraction's decimal out
        text = f"{float(lo):.12f}"
        while math.floor(Fraction(text) * RAW_MAX) != threshold:
            text = f"{float(Fraction(text) + Fraction(1, 10**12)):.12f}"
    return Compare(sensor, Const(Fraction(text), text))


def _below_compare(sensor: Sensor, threshold: int, rng: np.random.Generator) -> Compare | None:
    """``(> t sensor)`` equivalent to NOT (raw > threshold), or None when no short literal fits."""
    # t > raw/1023 <=> raw < ceil(1023 t) = threshold + 1: t in (T/1023, (T+1)/1023]
    lo, hi = Fraction(threshold, RAW_MAX), Fraction(threshold + 1, RAW_MAX)
    text = _const_text_in(lo, hi, rng, closed_low=False)
    if text is None or math.ceil(Fraction(text) * RAW_MAX) != threshold + 1:
        return None
    return Compare(Const(Fraction(text), text), sensor)


def evolved_like(seed: int, depth: int, atoms: int, outputs: int | None = None,
                 positioned: bool | None = None, sensor_vs_sensor: float = 0.15,
                 delays: float = 0.0, clustered: bool = True, independent: bool = False) -> Prog:
    """Draw an evolved-like tree of exactly *depth* with exactly *atoms* distinct canonical atoms.

    Takes a seed, the tree depth (edges, root to deepest operand), the number of distinct
    atoms, the number of outputs (default 1..4 at random), the sensor style (default random),
    the share of sensor-vs-sensor comparisons, the chance of a DELAY above a gate, and whether
    thresholds crowd around a few values per sensor (as after many generations) or spread
    evenly over the scale (so that fewer comparisons imply one another). With *independent*
    every atom reads a sensor of its own (positioned sensors, no sensor-vs-sensor atoms), so no
    combination of atoms is infeasible and the theory has nothing to say.
    """
    rng = np.random.default_rng(seed)
    if outputs is None:
        outputs = int(rng.integers(1, 5))
    if positioned is None:
        positioned = bool(rng.random() < 0.5)
    sensors = _draw_sensors(rng, atoms, positioned, independent)
    if independent:
        sensor_vs_sensor = 0.0
    pool = _draw_pool(rng, sensors, atoms, sensor_vs_sensor, clustered, independent)
    order = rng.permutation(len(pool)).tolist()
    n_leaves = max(len(pool), int(len(pool) * rng.uniform(1.3, 2.4)))
    leaf_keys = [pool[i] for i in order]
    while len(leaf_keys) < n_leaves:
        leaf_keys.append(pool[int(rng.integers(len(pool)))])
    rng.shuffle(leaf_keys)
    builder = _TreeBuilder(rng, sensors, delays)
    outs = []
    for g, keys in enumerate(_output_groups(rng, leaf_keys, outputs)):
        levels = depth - 1 if g == 0 else int(rng.integers(min(depth - 1, 2), depth))
        sub, _ = builder.build(keys, levels, g == 0)
        outs.append(sub)
    return Prog(tuple(outs))


def _draw_sensors(rng: np.random.Generator, atoms: int, positioned: bool, independent: bool) -> list[Sensor]:
    """The sensors a tree reads: one per atom when *independent*, else 3..8 (positioned or fixed)."""
    if independent:
        if atoms > 100:
            raise ValueError("at most 100 independent atoms (one sensor each, positions 0.00..0.99)")
        positions = sorted(rng.choice(100, size=atoms, replace=False).tolist())
        return [Sensor.at(SensorKind.IR, f"0.{p:02d}") for p in positions]
    n_sensors = int(rng.integers(3, 9))
    if positioned:
        positions = sorted(set(int(p) for p in rng.integers(0, 100, size=n_sensors)))
        return [Sensor.at(SensorKind.IR, f"0.{p:02d}") for p in positions]
    idx = sorted(rng.choice(8, size=n_sensors, replace=False).tolist())
    return [Sensor.fixed(SensorKind.IR, k) for k in idx]


#: an atom of the pool: ("sc", sensor, raw threshold) or ("ss", sensor, other sensor)
AtomKey = tuple[str, int, int]


def _draw_pool(rng: np.random.Generator, sensors: list[Sensor], atoms: int, sensor_vs_sensor: float,
               clustered: bool, independent: bool) -> list[AtomKey]:
    """*atoms* distinct atoms; thresholds crowd around a few centres per sensor when *clustered*."""
    n_sensors = len(sensors)
    pool: list[AtomKey] = []
    seen: set[AtomKey] = set()
    centres = {s.key: rng.integers(60, 960, size=int(rng.integers(1, 4))) for s in sensors}
    ss_pairs = [(a, b) for a in range(n_sensors) for b in range(n_sensors) if a != b]
    guard = 0
    while len(pool) < atoms and guard < 100000:
        guard += 1
        key: AtomKey
        if independent:
            key = ("sc", len(pool), int(rng.integers(0, RAW_MAX)))
        elif rng.random() < sensor_vs_sensor and sum(1 for p in pool if p[0] == "ss") < len(ss_pairs):
            a, b = ss_pairs[int(rng.integers(len(ss_pairs)))]
            key = ("ss", a, b)
        else:
            s = int(rng.integers(n_sensors))
            key = ("sc", s, _draw_threshold(rng, centres[sensors[s].key], clustered))
        if key not in seen:
            seen.add(key)
            pool.append(key)
    return pool


def _draw_threshold(rng: np.random.Generator, centres: np.ndarray, clustered: bool) -> int:
    """A raw threshold 0..1022: near one of *centres* when *clustered*, else uniform."""
    if clustered:
        centre = int(centres[int(rng.integers(len(centres)))])
        return int(np.clip(round(rng.normal(centre, 40)), 0, RAW_MAX - 1))
    return int(rng.integers(0, RAW_MAX))


def _output_groups(rng: np.random.Generator, leaf_keys: list[AtomKey], outputs: int) -> list[list[AtomKey]]:
    """Split the leaves among the outputs at random cuts (the first output carries the depth)."""
    n_leaves = len(leaf_keys)
    cuts = sorted(rng.choice(range(1, n_leaves), size=min(outputs - 1, n_leaves - 1), replace=False).tolist()) \
        if outputs > 1 and n_leaves > 1 else []
    return [leaf_keys[i:j] for i, j in zip([0] + cuts, cuts + [n_leaves])]


class _TreeBuilder:
    """Builds Boolean subtrees over atom keys, drawing every choice from one generator."""

    def __init__(self, rng: np.random.Generator, sensors: list[Sensor], delays: float):
        self.rng = rng
        self.sensors = sensors
        self.delays = delays
        self.built: list[tuple[Boolean, int]] = []   # (subtree, its depth) for GP-style copies

    def leaf(self, key: AtomKey) -> Boolean:
        """The comparator of *key*; a sensor-threshold atom is sometimes spelled NOT (> t s)."""
        if key[0] == "ss":
            return Compare(self.sensors[key[1]], self.sensors[key[2]])
        s, t = self.sensors[key[1]], key[2]
        if self.rng.random() < 0.25:
            below = _below_compare(s, t, self.rng)
            if below is not None:
                return Gate(Op.NOT, (below,))
        return _above_compare(s, t, self.rng)

    def build(self, keys: list[AtomKey], maxd: int, exact: bool) -> tuple[Boolean, int]:
        """A Boolean subtree over *keys* of depth <= maxd (== maxd when *exact*), and its depth.

        Recursion is bounded by the requested depth (at most 13 here).
        """
        rng = self.rng
        if len(keys) == 1:
            return self._leaf_of_depth(keys[0], maxd, exact)
        if maxd > 2 and rng.random() < 0.1 and len(keys) <= 2 ** (maxd - 2):
            child, d = self.build(keys, maxd - 1, exact)
            op = Op.DELAY if self.delays and rng.random() < self.delays else Op.NOT
            return self._keep(Gate(op, (child,)), d + 1)
        kids, depths = self._children(keys, maxd, exact)
        order = rng.permutation(len(kids)).tolist()
        node: Boolean = Gate(Op.AND if rng.random() < 0.5 else Op.OR, tuple(kids[i] for i in order))
        d = 1 + max(depths)
        if self.delays and rng.random() < self.delays and d < maxd:
            node, d = Gate(Op.DELAY, (node,)), d + 1
        return self._keep(node, d)

    def _keep(self, node: Boolean, d: int) -> tuple[Boolean, int]:
        self.built.append((node, d))
        return node, d

    def _leaf_of_depth(self, key: AtomKey, maxd: int, exact: bool) -> tuple[Boolean, int]:
        """The leaf of *key*, padded with NOTs to depth *maxd* when *exact*."""
        node = self.leaf(key)
        d = 2 if isinstance(node, Gate) else 1
        if d > maxd:
            node, d = _above_compare(self.sensors[key[1]], key[2], self.rng), 1
        while exact and d < maxd:
            node, d = Gate(Op.NOT, (node,)), d + 1
        return self._keep(node, d)

    def _children(self, keys: list[AtomKey], maxd: int, exact: bool) -> tuple[list[Boolean], list[int]]:
        """The children of a gate over *keys* (the first carries the depth when *exact*), and
        sometimes a copy of an earlier subtree as GP crossover leaves them."""
        rng = self.rng
        need = 2
        while need ** (maxd - 1) < len(keys):
            need += 1
        arity = max(need, 3 if len(keys) >= 3 and rng.random() < 0.2 else 2)
        arity = min(arity, len(keys))
        if exact:
            spine = max(1, min(len(keys) - (arity - 1), int(round(len(keys) * rng.uniform(0.3, 0.8)))))
            parts = [keys[:spine]] + _split(keys[spine:], arity - 1, rng)
        else:
            parts = _split(keys, arity, rng)
        cap = need ** (maxd - 2) if maxd >= 2 else 1
        if any(len(p) > cap for p in parts):
            parts = _split(keys, arity, rng, balanced=True)
        kids, depths = [], []
        for k, part in enumerate(parts):
            node, d = self.build(part, maxd - 1, exact and k == 0)
            kids.append(node)
            depths.append(d)
        if not exact and self.built and maxd >= 3 and rng.random() < 0.1:
            fits = [(n, d) for n, d in self.built if d <= maxd - 1]
            if fits:
                n, d = fits[int(rng.integers(len(fits)))]
                kids.append(n)
                depths.append(d)
        return kids, depths


def _split(keys: list, parts: int, rng: np.random.Generator, balanced: bool = False) -> list[list]:
    parts = max(1, min(parts, len(keys)))
    if parts == 1:
        return [keys]
    if balanced:
        size = len(keys) / parts
        bounds = [round(size * i) for i in range(parts + 1)]
    else:
        bounds = [0] + sorted(rng.choice(range(1, len(keys)), size=parts - 1, replace=False).tolist()) + [len(keys)]
    return [keys[a:b] for a, b in zip(bounds, bounds[1:])]


def corpus(seed: int = 2000, count: int = 60, depths=(6, 13), atom_range=(5, 80),
           delays: float = 0.0, clustered: bool = True, independent: bool = False) -> list[CorpusCase]:
    """Return *count* evolved-like trees with depths and atom counts spread over the ranges
    (atom counts log-uniform), each drawn by :func:`evolved_like` with its own seed."""
    rng = np.random.default_rng(seed)
    cases = []
    for k in range(count):
        d = int(rng.integers(depths[0], depths[1] + 1))
        a = int(round(np.exp(rng.uniform(np.log(atom_range[0]), np.log(atom_range[1])))))
        s = int(rng.integers(1 << 30))
        tree = evolved_like(s, d, a, delays=delays, clustered=clustered, independent=independent)
        cases.append(CorpusCase(f"c{k:03d}-d{d}-a{a}", tree, d, a, s))
    return cases
