"""The GP part: random circuit trees and the operators that breed them (Lee 2000, section 3.2).

Every function takes a :class:`numpy.random.Generator` and returns new trees; the AST is
immutable, so parents are never changed. The rules (SPEC.md section 2):

* **initial trees**: ramped half-and-half, depth 2..6 (depth counts edges from the root, so
  the smallest tree ``(PROG (> IR0 0.5))`` is 2 deep);
* **crossover** keeps the syntax: a Boolean subtree (a gate or a comparator) only replaces a
  Boolean subtree, a comparator operand (a sensor or a threshold) only an operand. A Boolean
  point is chosen with probability :data:`BOOLEAN_POINT_RATE` (Koza's 90 % internal-node rule,
  applied to the two syntactic classes), an operand point otherwise;
* **averaging** pairs a threshold of one parent with a threshold of the other (or a positioned
  sensor with a positioned sensor) and gives the child the mean, rounded to the terminal
  grid; sensor positions are averaged on the circle (0.95 and 0.05 average to 0), so sensors
  shift gradually;
* **mutation** replaces a random point by a new random subtree of the same class, grown to at
  most :data:`MUTATION_DEPTH`;
* **depth limit**: no operator returns a tree deeper than ``max_depth`` (13); an operator that
  would exceed it retries with new points and, failing that, returns the first parent.

Each operator returns one child (crossover's child is the first parent with the second
parent's subtree in it), so an offspring slot is filled by exactly one operator call.
"""

from __future__ import annotations

from fractions import Fraction
from typing import NamedTuple, Sequence

import numpy as np

from circuitc.evolve import caches
from circuitc.tree.ast import Boolean, Compare, Const, Gate, Node, Op, Prog, Sensor, children_of, walk
from circuitc.tree.rules import Terminals, TreeRules
from circuitc.tree.validate import depth

#: probability that crossover or mutation picks a Boolean point rather than an operand
BOOLEAN_POINT_RATE = 0.9
#: deepest subtree (below its point) that mutation grows
MUTATION_DEPTH = 4
#: probability that a grown (not full) tree node is a gate rather than a comparator
GROW_GATE_RATE = 0.5
#: attempts an operator makes to stay within the depth limit before returning the parent
RETRIES = 8

# ----------------------------------------------------------------------------- terminals

def random_threshold(rng: np.random.Generator, terms: Terminals) -> Const:
    """Return a threshold drawn uniformly from the grid of ``threshold_digits`` decimals."""
    scale = 10 ** terms.threshold_digits
    lo = int(terms.threshold_range[0] * scale)
    hi = int(terms.threshold_range[1] * scale)
    return Const.of(Fraction(int(rng.integers(lo, hi + 1)), scale))


def random_sensor(rng: np.random.Generator, terms: Terminals) -> Sensor:
    """Return a random sensor terminal: a numbered one, or one at a grid position in [0, 1)."""
    kind = terms.kinds[int(rng.integers(len(terms.kinds)))]
    if terms.positioned:
        scale = 10 ** terms.position_digits
        return Sensor.at(kind, Fraction(int(rng.integers(scale)), scale))
    return Sensor.fixed(kind, int(rng.integers(terms.fixed_count)))


def random_operand(rng: np.random.Generator, terms: Terminals) -> Sensor | Const:
    """Return a sensor (probability ``sensor_rate``) or a threshold."""
    if rng.random() < terms.sensor_rate:
        return random_sensor(rng, terms)
    return random_threshold(rng, terms)


def random_compare(rng: np.random.Generator, terms: Terminals) -> Compare:
    """Return a comparator ``(> a b)`` reading at least one sensor (a random side)."""
    a, b = random_operand(rng, terms), random_operand(rng, terms)
    if isinstance(a, Const) and isinstance(b, Const):
        if rng.random() < 0.5:
            a = random_sensor(rng, terms)
        else:
            b = random_sensor(rng, terms)
    return Compare(a, b)


# ----------------------------------------------------------------------------- growing trees

def random_boolean(rng: np.random.Generator, rules: TreeRules, max_depth: int, full: bool) -> Boolean:
    """Return a random Boolean subtree at most *max_depth* deep (a comparator is 1 deep).

    ``full``: every branch reaches *max_depth*; otherwise (grow) a node is a gate with
    probability :data:`GROW_GATE_RATE`. Built bottom-up from an explicit plan, no recursion.
    """
    if max_depth < 1:
        raise ValueError("a Boolean subtree is at least 1 deep")
    ops = rules.gate_ops
    root: list = [None]
    # a frame is (depth budget, the list holding the slot to fill, the slot's index)
    stack: list[tuple[int, list, int]] = [(max_depth, root, 0)]
    # gates in pre-order, built children-first once every comparator is drawn
    pending: list[tuple[Op, list, list, int]] = []
    while stack:
        budget, slots, index = stack.pop()
        gate = budget >= 2 and (full or rng.random() < GROW_GATE_RATE)
        if not gate:
            slots[index] = random_compare(rng, rules.terminals)
            continue
        op = ops[int(rng.integers(len(ops)))]
        arity = 2 if op in (Op.AND, Op.OR) else 1
        kids: list = [None] * arity
        pending.append((op, kids, slots, index))
        for k in range(arity):
            stack.append((budget - 1, kids, k))
    for op, kids, slots, index in reversed(pending):
        slots[index] = Gate(op, tuple(kids))
    return root[0]


def random_tree(rng: np.random.Generator, rules: TreeRules, depth: int, full: bool) -> Prog:
    """Return ``(PROG b1 .. bK)`` with K = ``rules.outputs`` and the tree at most *depth* deep."""
    outs = tuple(random_boolean(rng, rules, depth - 1, full) for _ in range(rules.outputs))
    return Prog(outs)


def ramped_half_and_half(rngs: Sequence[np.random.Generator], rules: TreeRules) -> list[Prog]:
    """Return one initial tree per generator, ramped over depths ``init_depth`` and both methods.

    Individual i gets depth ``lo + (i // 2) % (hi - lo + 1)`` and the full method when i is
    even, the grow method when odd; so the depths and methods are spread evenly and each tree
    depends only on its own generator.
    """
    lo, hi = rules.init_depth
    out = []
    for i, rng in enumerate(rngs):
        d = lo + (i // 2) % (hi - lo + 1)
        out.append(random_tree(rng, rules, d, full=(i % 2 == 0)))
    return out


# ----------------------------------------------------------------------------- points

class Point(NamedTuple):
    """A place in a tree: the path of child indices from the root, the node there, the number
    of edges from the root to it, and the depth of the subtree under it."""

    path: tuple[int, ...]
    node: Node
    depth: int
    height: int = 0

    @property
    def boolean(self) -> bool:
        return isinstance(self.node, (Gate, Compare))


class _Places:
    """The non-root points of one tree in pre-order, as flat lists (a :class:`Point` is built
    only for a point that is drawn): ``nodes[i]``, ``parent[i]`` (an index, -1 for a child of
    the root), ``child[i]`` (its place among its parent's children), ``height[i]``, and the
    indices of the Boolean and of the operand points."""

    __slots__ = ("tree", "nodes", "parent", "child", "height", "boolean", "operand")

    def __init__(self, tree: Node):
        nodes: list[Node] = []
        parent: list[int] = []
        child: list[int] = []
        height: list[int] = []
        boolean: list[int] = []
        operand: list[int] = []

        # recursive (bred trees are at most rules.max_depth <= 64 deep): about twice as fast as
        # an explicit stack of tuples
        def visit(node: Node, up: int, k: int) -> None:
            index = len(nodes)
            nodes.append(node)
            parent.append(up)
            child.append(k)
            if isinstance(node, (Sensor, Const)):
                height.append(0)
                operand.append(index)
                return
            height.append(node.depth)
            boolean.append(index)
            for j, kid in enumerate(node.children):
                visit(kid, index, j)

        for j, kid in enumerate(children_of(tree)):
            visit(kid, -1, j)
        self.tree, self.nodes, self.parent, self.child, self.height = tree, nodes, parent, child, height
        self.boolean, self.operand = boolean, operand

    def point(self, i: int) -> Point:
        """Return point i (its path found through the parents)."""
        path = []
        j = i
        while j >= 0:
            path.append(self.child[j])
            j = self.parent[j]
        path.reverse()
        return Point(tuple(path), self.nodes[i], len(path), self.height[i])


def _points_of(tree: Node) -> _Places:
    """Return the non-root points of *tree*, computed once per tree object (a parent is picked
    by many tournaments)."""
    # the points of recently bred trees, by id (each entry keeps its tree, so an id is never stale)
    points = caches.active().points
    hit = points.get(id(tree))
    if hit is not None and hit.tree is tree:
        return hit
    if len(points) >= caches.POINTS_SIZE:
        points.clear()
    entry = points[id(tree)] = _Places(tree)
    return entry


def size_and_depth(tree: Node) -> tuple[int, int]:
    """Return the size (every node) and depth (edges) of *tree*, as
    :func:`circuitc.tree.validate.size` and :func:`~circuitc.tree.validate.depth` count them
    (an interior node keeps both from when it was built)."""
    if isinstance(tree, (Sensor, Const)):
        return 1, 0
    return tree.size, tree.depth


def points(tree: Node) -> list[Point]:
    """Return every non-root point of *tree* in pre-order."""
    places = _points_of(tree)
    return [places.point(i) for i in range(len(places.nodes))]


def heights(node: Node) -> int:
    """Return the depth of the subtree under *node* (a terminal is 0)."""
    return depth(node)


def _rebuild(node: Node, kids: tuple) -> Node:
    if isinstance(node, Prog):
        return Prog(kids)
    if isinstance(node, Compare):
        return Compare(kids[0], kids[1])
    if isinstance(node, Gate):
        return Gate(node.op, kids)
    raise ValueError(f"{node!r} is a terminal: it has no children to replace")


def _as_prog(node: Node) -> Prog:
    """*node*, the result of an edit below the root of a whole tree (which keeps it a Prog)."""
    assert isinstance(node, Prog), f"an edit of a tree returned {type(node).__name__}"
    return node


def replace_at(tree: Node, path: tuple[int, ...], new: Node) -> Node:
    """Return *tree* with the subtree at *path* replaced by *new* (other subtrees shared)."""
    chain = [tree]
    for k in path[:-1]:
        chain.append(children_of(chain[-1])[k])
    current = new
    for node, k in zip(reversed(chain), reversed(path)):
        kids = list(children_of(node))
        kids[k] = current
        current = _rebuild(node, tuple(kids))
    return current


def _pick(rng: np.random.Generator, tree: Node, boolean: bool) -> Point | None:
    """Return a uniformly drawn point of *tree* of the given class (None, drawing nothing, when
    it has none)."""
    places = _points_of(tree)
    same = places.boolean if boolean else places.operand
    if not same:
        return None
    return places.point(same[int(rng.integers(len(same)))])


# ----------------------------------------------------------------------------- operators

def crossover(rng: np.random.Generator, a: Prog, b: Prog, max_depth: int = 13) -> Prog:
    """Return *a* with one of its subtrees replaced by a subtree of *b* of the same class.

    The class (Boolean or operand) is Boolean with probability :data:`BOOLEAN_POINT_RATE`.
    The child is at most *max_depth* deep; after :data:`RETRIES` failed draws, *a* itself.
    """
    for _ in range(RETRIES):
        boolean = rng.random() < BOOLEAN_POINT_RATE
        x = _pick(rng, a, boolean)
        y = _pick(rng, b, boolean)
        if x is None or y is None:
            continue
        if x.depth + y.height > max_depth:
            continue
        return _as_prog(replace_at(a, x.path, y.node))
    return a


def _grid_round(value: Fraction, digits: int) -> Fraction:
    scale = 10**digits
    return Fraction(round(value * scale), scale)


def average_positions(p: Fraction, q: Fraction, digits: int) -> Fraction:
    """Return the midpoint of positions *p* and *q* on the circle [0, 1), on the grid.

    The midpoint lies on the shorter arc between them (0.95 and 0.05 give 0); a tie (opposite
    positions) takes the arc counter-clockwise from *p*.
    """
    d = (q - p) % 1
    if d > Fraction(1, 2):
        d -= 1
    mid = _grid_round((p + d / 2) % 1, digits) % 1
    return mid


def averaging(rng: np.random.Generator, a: Prog, b: Prog, terms: Terminals) -> Prog:
    """Return *a* with one terminal value replaced by its mean with a paired terminal of *b*.

    The pair is a threshold of each parent, or (on an evolved body) a positioned sensor of each
    parent of the same kind; which of the two is drawn at random among the kinds both parents
    have. Thresholds are averaged arithmetically, positions on the circle, both rounded to the
    terminal grid. With nothing to pair, returns *a*.
    """
    def classes(tree: Prog) -> tuple[_Places, dict[str, list[int]]]:
        places = _points_of(tree)
        out: dict[str, list[int]] = {}
        for i in places.operand:
            node = places.nodes[i]
            if isinstance(node, Const):
                out.setdefault("threshold", []).append(i)
            elif isinstance(node, Sensor) and node.positioned:
                out.setdefault(f"position:{node.kind.value}", []).append(i)
        return places, out

    (pa, ca), (pb, cb) = classes(a), classes(b)
    common = sorted(set(ca) & set(cb))
    if not common:
        return a
    cls = common[int(rng.integers(len(common)))]
    x = pa.point(ca[cls][int(rng.integers(len(ca[cls])))])
    y = pb.point(cb[cls][int(rng.integers(len(cb[cls])))])
    xn, yn = x.node, y.node
    new: Node
    if isinstance(xn, Const) and isinstance(yn, Const):   # the class "threshold"
        mean = _grid_round((xn.value + yn.value) / 2, terms.threshold_digits)
        lo, hi = terms.threshold_range
        mean = min(max(mean, lo), hi)
        new = Const.of(mean)
        if mean == xn.value:
            return a
    else:   # a class "position:<kind>": positioned sensors of one kind
        assert isinstance(xn, Sensor) and isinstance(yn, Sensor)
        assert xn.position is not None and yn.position is not None
        mean = average_positions(xn.position, yn.position, terms.position_digits)
        if mean == xn.position:
            return a
        new = Sensor.at(xn.kind, mean)
    return _as_prog(replace_at(a, x.path, new))


def mutate(rng: np.random.Generator, tree: Prog, rules: TreeRules) -> Prog:
    """Return *tree* with one point replaced by a freshly grown subtree of the same class.

    A Boolean point (probability :data:`BOOLEAN_POINT_RATE`) gets a grown Boolean subtree at
    most :data:`MUTATION_DEPTH` deep and within ``rules.max_depth`` overall; an operand point
    gets a random operand.
    """
    boolean = rng.random() < BOOLEAN_POINT_RATE
    x = _pick(rng, tree, boolean) or _pick(rng, tree, not boolean)
    if x is None:   # a tree with no point below its root (a PROG always has one)
        return tree
    if x.boolean:
        room = min(MUTATION_DEPTH, rules.max_depth - x.depth)
        if room < 1:
            return tree
        new: Node = random_boolean(rng, rules, room, full=False)
    else:
        new = random_operand(rng, rules.terminals)
    return _as_prog(replace_at(tree, x.path, new))


# ----------------------------------------------------------------------------- sensor budget

def _circular_distance(p: Fraction, q: Fraction) -> Fraction:
    d = (p - q) % 1
    return min(d, 1 - d)


def replace_sensor(tree: Node, old_key: tuple, new: Sensor) -> Node:
    """Return *tree* with every sensor terminal whose key is *old_key* replaced by *new*."""
    done: dict[int, Node] = {}
    stack: list[tuple[Node, bool]] = [(tree, False)]
    while stack:
        node, expanded = stack.pop()
        if isinstance(node, Sensor):
            done[id(node)] = new if node.key == old_key else node
            continue
        if isinstance(node, Const):
            done[id(node)] = node
            continue
        if not expanded:
            stack.append((node, True))
            stack.extend((c, False) for c in node.children)
            continue
        kids = tuple(done[id(c)] for c in node.children)
        done[id(node)] = node if all(k is c for k, c in zip(kids, node.children)) else _rebuild(node, kids)
    return done[id(tree)]


def limit_sensors(tree: Prog, max_sensors: int | None) -> Prog:
    """Return *tree* reading at most *max_sensors* distinct positioned sensors.

    While the tree reads too many, the two closest sensors of one kind (on the circle) are
    merged: every terminal of the one the tree mentions less often (the later position on a
    tie) is moved to the other. A real robot brick has few sensor ports (3 on the RCX, 4 on the
    NXT and EV3); this keeps evolved robots buildable and their firmware wireable. Deterministic;
    with no limit, or within it, returns *tree* itself.
    """
    if not max_sensors:
        return tree
    while True:
        used = [n for n in walk(tree) if isinstance(n, Sensor)]
        counts: dict[tuple, int] = {}
        first: dict[tuple, Sensor] = {}
        for s in used:
            counts[s.key] = counts.get(s.key, 0) + 1
            first.setdefault(s.key, s)
        if len(counts) <= max_sensors:
            return tree
        sensors = sorted(first.values(), key=lambda s: (s.kind.value, s.position))
        best = None
        for i, a in enumerate(sensors):
            for b in sensors[i + 1:]:
                if a.kind is not b.kind:
                    continue
                # a sensor budget applies to positioned sensors only
                assert a.position is not None and b.position is not None
                d = _circular_distance(a.position, b.position)
                # drop the less used one; on a tie the later position
                keep, drop = (a, b) if counts[a.key] >= counts[b.key] else (b, a)
                cand = (d, a.position, b.position, keep, drop)
                if best is None or cand[:3] < best[:3]:
                    best = cand
        if best is None:
            raise ValueError(f"cannot merge {len(counts)} sensors of different kinds down to {max_sensors}")
        tree = _as_prog(replace_sensor(tree, best[4].key, best[3]))
