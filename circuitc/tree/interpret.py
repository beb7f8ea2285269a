"""The reference meaning of a circuit tree, against which every later stage is checked.

A tree maps one sensor vector (plus its delay state) to an output word: bit i is the value of
PROG output i. Readings are either normalized responses (floats, 1.0 = strongest) or 10-bit
raw readings (integers 0..1023, standing for raw/1023). Comparisons are exact: a threshold is
the Fraction of its literal, so ``(> IR2 0.52)`` on raw readings is ``raw > 531`` exactly.

Delay state holds one bit per DELAY node, in pre-order of the tree; it starts at 0. In a step,
a DELAY node outputs its stored bit and stores its input's current value for the next step.

Two implementations share this meaning: :func:`evaluate` walks the tree with Fractions (the
plain reference) and :class:`BatchInterpreter` evaluates n sensor vectors at once with numpy
(the fast form). Tests check that they agree.
"""

from __future__ import annotations

import enum
import math
import operator
import sys
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Callable, Sequence

import numpy as np

from circuitc.errors import CircuitcError
from circuitc.tree.ast import Compare, Const, Gate, Node, Op, Operand, Prog, Sensor, SensorKind, walk
from circuitc.tree.validate import distinct_sensors

RAW_MAX = 1023
#: numbered sensors of each kind on the fixed (Khepera) body
FIXED_SENSOR_COUNT = 8


@dataclass(frozen=True)
class SensorLayout:
    """The order of the sensor inputs of a tree: ``sensors[i]`` is input column i.

    For fixed-body trees the layout is IR0..IR7, followed by LIGHT0..LIGHT7 when the tree reads
    a light sensor (so ``IR<k>`` is input k). For positioned sensors it is the distinct sensors
    sorted by position (then IR before LIGHT).
    """

    sensors: tuple[Sensor, ...]
    _index: dict[tuple, int] = field(init=False, repr=False, compare=False)
    _hash: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_index", {s.key: i for i, s in enumerate(self.sensors)})
        object.__setattr__(self, "_hash", hash(self.sensors))

    def __hash__(self) -> int:
        return self._hash

    def __len__(self) -> int:
        return len(self.sensors)

    def index(self, sensor: Sensor) -> int:
        """Return the input column of *sensor*; KeyError when the layout lacks it."""
        return self._index[sensor.key]

    @property
    def names(self) -> list[str]:
        """Printed names of the inputs, in column order."""
        return [s.name for s in self.sensors]


def _fixed_layout(light: bool) -> SensorLayout:
    sensors = [Sensor.fixed(SensorKind.IR, k) for k in range(FIXED_SENSOR_COUNT)]
    if light:
        sensors += [Sensor.fixed(SensorKind.LIGHT, k) for k in range(FIXED_SENSOR_COUNT)]
    return SensorLayout(tuple(sensors))


#: the two fixed-body layouts (IR only; IR then LIGHT), built once: layouts are immutable
_FIXED_LAYOUTS = {False: _fixed_layout(False), True: _fixed_layout(True)}


def sensor_layout(tree: Node) -> SensorLayout:
    """Return the input layout of *tree* (see :class:`SensorLayout`)."""
    return layout_of_sensors(distinct_sensors(tree))


def layout_of_sensors(used: Sequence[Sensor]) -> SensorLayout:
    """Return the input layout of a tree whose distinct sensors, in input order
    (:func:`~circuitc.tree.validate.distinct_sensors`), are *used*."""
    if any(s.positioned for s in used):
        return SensorLayout(tuple(used))
    return _FIXED_LAYOUTS[any(s.kind is SensorKind.LIGHT for s in used)]


def delay_count(tree: Node) -> int:
    """Return the number of DELAY nodes in *tree* (the length of its state vector)."""
    return sum(1 for n in walk(tree) if isinstance(n, Gate) and n.op is Op.DELAY)


def _outputs(tree: Node) -> tuple[Node, ...]:
    return tree.outputs if isinstance(tree, Prog) else (tree,)


def check_raw(readings: np.ndarray, where: str = "raw readings") -> None:
    """Raise :class:`CircuitcError` unless every reading is an integer in 0..1023."""
    arr = np.asarray(readings)
    if arr.size == 0:
        return
    if not np.issubdtype(arr.dtype, np.integer):
        if not np.all(np.isfinite(arr)) or not np.all(arr == np.round(arr)):
            raise CircuitcError(where, "raw readings must be whole numbers 0..1023")
    lo, hi = arr.min(), arr.max()
    if lo < 0 or hi > RAW_MAX:
        bad = lo if lo < 0 else hi
        raise CircuitcError(where, f"raw reading {bad} is outside 0..{RAW_MAX}")


def flatten(tree: Node) -> tuple[list[tuple[Node, int | None]], list[list[int]]]:
    """List every node occurrence of *tree* in pre-order, with its children's positions.

    Returns ``(order, children)``: ``order[i]`` is ``(node, delay_slot)`` where delay_slot
    numbers DELAY occurrences 0, 1, ... in pre-order (None for other nodes), and
    ``children[i]`` lists the positions of node i's children. Every child comes after its
    parent, so walking the list backwards computes children first. A subtree object shared
    by two parents is listed once per occurrence, so each occurrence keeps its own state.
    """
    order: list[tuple[Node, int | None]] = []
    children: list[list[int]] = []
    slots = 0
    stack: list[tuple[Node, int]] = [(tree, -1)]
    while stack:
        node, parent = stack.pop()
        index = len(order)
        slot = None
        if isinstance(node, Gate) and node.op is Op.DELAY:
            slot, slots = slots, slots + 1
        order.append((node, slot))
        children.append([])
        if parent >= 0:
            children[parent].append(index)
        if not isinstance(node, (Sensor, Const)):
            stack.extend((child, index) for child in reversed(node.children))
    return order, children


def _reading_values(readings: Sequence[float | Fraction], raw: bool, layout: SensorLayout) -> list[Fraction]:
    """The exact value of each reading (raw/1023 for raw readings), after checking them."""
    if len(readings) != len(layout):
        raise CircuitcError("readings",
                            f"expected {len(layout)} sensor readings ({', '.join(layout.names)}), got {len(readings)}")
    if raw:
        check_raw(np.asarray(readings))
        return [Fraction(int(r), RAW_MAX) for r in readings]
    if not all(math.isfinite(float(r)) for r in readings):
        raise CircuitcError("readings", "normalized readings must be finite numbers")
    return [r if isinstance(r, Fraction) else Fraction(float(r)) for r in readings]


def _start_state(state: Sequence[bool] | None, n_delays: int) -> tuple[bool, ...]:
    """The delay bits a step starts from (default all 0), checked against the tree's count."""
    old = tuple(bool(b) for b in state) if state is not None else (False,) * n_delays
    if len(old) != n_delays:
        raise CircuitcError("state", f"expected {n_delays} delay bits, got {len(old)}")
    return old


#: the combinational gates' truth functions over their children's values (DELAY is stateful)
_GATE_TRUTH: dict[Op, Callable[[list[bool]], bool]] = {
    Op.AND: all,
    Op.OR: any,
    Op.NOT: lambda kids: not kids[0],
}


def evaluate(tree: Node, readings: Sequence[float | Fraction], state: Sequence[bool] | None = None,
             raw: bool = False, layout: SensorLayout | None = None) -> tuple[int, tuple[bool, ...]]:
    """Evaluate *tree* once, exactly; return ``(word, next_state)``.

    Takes the tree, one sensor vector in the layout's order (normalized floats, taken at their
    exact binary value, or Fractions, taken as they are; or raw integers 0..1023 when *raw*), the
    delay state (default: all 0) and the layout (default: :func:`sensor_layout` of the tree). Bit
    i of ``word`` is PROG output i.
    """
    layout = layout or sensor_layout(tree)
    values = _reading_values(readings, raw, layout)
    order, child_index = flatten(tree)
    old = _start_state(state, sum(slot is not None for _, slot in order))
    new = list(old)

    def operand(node: Operand) -> Fraction:
        return node.value if isinstance(node, Const) else values[layout.index(node)]

    truth = [False] * len(order)
    for i in range(len(order) - 1, -1, -1):
        node, slot = order[i]
        if isinstance(node, Compare):
            truth[i] = operand(node.left) > operand(node.right)
        elif isinstance(node, Gate):
            kids = [truth[j] for j in child_index[i]]
            if slot is None:
                truth[i] = _GATE_TRUTH[node.op](kids)
            else:  # a DELAY: its stored bit now, its input's value next step
                truth[i] = old[slot]
                new[slot] = kids[0]
    if isinstance(tree, Prog):
        outs = [truth[j] for j in child_index[0]]
    elif isinstance(tree, (Sensor, Const)):
        outs = [operand(tree) != 0]
    else:
        outs = [truth[0]]
    word = sum(1 << i for i, bit in enumerate(outs) if bit)
    return word, tuple(new)


def evaluate_sequence(tree: Node, sequence: Sequence[Sequence[float]], raw: bool = False,
                      layout: SensorLayout | None = None) -> list[int]:
    """Run *tree* over a sequence of sensor vectors from the zero state; return the words."""
    state = None
    words = []
    for readings in sequence:
        word, state = evaluate(tree, readings, state, raw=raw, layout=layout)
        words.append(word)
    return words


_DBL_MAX = Fraction(sys.float_info.max)
_DBL_MAX_FLOAT = sys.float_info.max


def _float_below_or_at(t: Fraction) -> float:
    """Largest double <= t, so that for a double x: x > t  <=>  x > result."""
    if abs(t) > _DBL_MAX:
        return _DBL_MAX_FLOAT if t > 0 else -math.inf
    f = float(t)
    if Fraction(f) > t:
        f = math.nextafter(f, -math.inf)
    return f


def _float_above_or_at(t: Fraction) -> float:
    """Smallest double >= t, so that for a double x: x < t  <=>  x < result."""
    if abs(t) > _DBL_MAX:
        return math.inf if t > 0 else -_DBL_MAX_FLOAT
    f = float(t)
    if Fraction(f) < t:
        f = math.nextafter(f, math.inf)
    return f


def raw_threshold_above(t: Fraction) -> int:
    """Return T with: raw/1023 > t  <=>  raw > T, for every integer raw (T clamped to -1..1023)."""
    return max(-1, min(RAW_MAX, math.floor(t * RAW_MAX)))


def raw_threshold_below(t: Fraction) -> int:
    """Return C with: t > raw/1023  <=>  raw < C, for every integer raw (C clamped to 0..1024)."""
    return max(0, min(RAW_MAX + 1, math.ceil(t * RAW_MAX)))


class _Step(enum.Enum):
    """The instructions of :class:`BatchInterpreter`: (step, operands...) tuples."""

    GT_SC = "sensor > threshold"     # (step, column, raw threshold, float threshold)
    LT_SC = "threshold > sensor"     # (step, column, raw bound, float bound): sensor < bound
    GT_SS = "sensor > sensor"        # (step, column, column)
    CONST = "constant"               # (step, value)
    AND = "and"                      # (step, input slots)
    OR = "or"                        # (step, input slots)
    NOT = "not"                      # (step, (input slot,))
    DELAY = "delay"                  # (step, state slot, input slot)


_GATE_STEP = {Op.AND: _Step.AND, Op.OR: _Step.OR, Op.NOT: _Step.NOT}


def _delay_step(ins: tuple, old: np.ndarray, new: np.ndarray, vals: list[np.ndarray]) -> np.ndarray:
    """A DELAY: its stored bits now; its input's values stored for the next step."""
    out = old[:, ins[1]].copy()
    new[:, ins[1]] = vals[ins[2]]
    return out


def _fold(vals: list[np.ndarray], slots: tuple[int, ...], op: Callable) -> np.ndarray:
    acc = vals[slots[0]]
    for j in slots[1:]:
        acc = op(acc, vals[j])
    return acc


#: per instruction, its values on a batch: (instruction, readings [n, m], the values so far,
#: the state [n, d] and the next state, raw readings?) -> bool[n]
_STEP: dict[_Step, Callable[[tuple, np.ndarray, list[np.ndarray], np.ndarray, np.ndarray, bool], np.ndarray]] = {
    _Step.GT_SC: lambda ins, x, vals, old, new, raw: x[:, ins[1]] > (ins[2] if raw else ins[3]),
    _Step.LT_SC: lambda ins, x, vals, old, new, raw: x[:, ins[1]] < (ins[2] if raw else ins[3]),
    _Step.GT_SS: lambda ins, x, vals, old, new, raw: x[:, ins[1]] > x[:, ins[2]],
    _Step.CONST: lambda ins, x, vals, old, new, raw: np.full(x.shape[0], ins[1], dtype=bool),
    _Step.AND: lambda ins, x, vals, old, new, raw: _fold(vals, ins[1], operator.and_),
    _Step.OR: lambda ins, x, vals, old, new, raw: _fold(vals, ins[1], operator.or_),
    _Step.NOT: lambda ins, x, vals, old, new, raw: ~vals[ins[1][0]],
    _Step.DELAY: lambda ins, x, vals, old, new, raw: _delay_step(ins, old, new, vals),
}


class BatchInterpreter:
    """Evaluate one tree on n sensor vectors at once with numpy.

    Build once per tree (``BatchInterpreter(tree)``), then call :meth:`step` with readings of
    shape ``[n, m]`` (m = ``len(self.layout)``) and a state of shape ``[n, d]`` (d = number of
    delay nodes). Each node costs one numpy operation per step, whatever n is.
    """

    def __init__(self, tree: Node, layout: SensorLayout | None = None):
        self.tree = tree
        self.layout = layout or sensor_layout(tree)
        self.n_outputs = len(_outputs(tree))
        self.n_delays = delay_count(tree)
        self._program = self._compile(tree)
        # each instruction's function, looked up once (an Enum member hashes in Python code)
        self._steps = [_STEP[ins[0]] for ins in self._program]

    def _compile(self, tree: Node) -> list[tuple]:
        """Flatten the tree into instructions; each writes one slot from earlier slots."""
        order, children = flatten(tree)
        program: list[tuple] = []
        slot_of = [-1] * len(order)
        for i in range(len(order) - 1, -1, -1):
            node, delay = order[i]
            if isinstance(node, (Sensor, Const, Prog)):
                continue
            kids = [slot_of[j] for j in children[i]]
            if isinstance(node, Compare):
                program.append(self._compare(node))
            elif node.op is Op.DELAY:
                program.append((_Step.DELAY, delay, kids[0]))
            else:
                program.append((_GATE_STEP[node.op], tuple(kids)))
            slot_of[i] = len(program) - 1
        if isinstance(tree, Prog):
            self._outputs = [slot_of[j] for j in children[0]]
        else:
            self._outputs = [slot_of[0]]
        return program

    def _compare(self, node: Compare) -> tuple:
        a, b = node.left, node.right
        if isinstance(a, Const) and isinstance(b, Const):
            return (_Step.CONST, a.value > b.value)
        if isinstance(a, Sensor) and isinstance(b, Sensor):
            return (_Step.GT_SS, self.layout.index(a), self.layout.index(b))
        if isinstance(a, Sensor) and isinstance(b, Const):
            t = b.value
            return (_Step.GT_SC, self.layout.index(a), raw_threshold_above(t), _float_below_or_at(t))
        assert isinstance(a, Const) and isinstance(b, Sensor)
        t = a.value
        return (_Step.LT_SC, self.layout.index(b), raw_threshold_below(t), _float_above_or_at(t))

    def step(self, readings: np.ndarray, state: np.ndarray | None = None, raw: bool = False
             ) -> tuple[np.ndarray, np.ndarray]:
        """Evaluate one step for n robots; return ``(words[n] int64, next_state[n, d] bool)``."""
        x = np.asarray(readings)
        if x.ndim != 2 or x.shape[1] != len(self.layout):
            raise CircuitcError("readings", f"expected an array of shape [n, {len(self.layout)}], got {list(x.shape)}")
        n = x.shape[0]
        if raw:
            check_raw(x)
            x = x.astype(np.int64, copy=False)
        else:
            x = x.astype(np.float64, copy=False)
            if not np.all(np.isfinite(x)):
                raise CircuitcError("readings", "normalized readings must be finite numbers")
        old = np.zeros((n, self.n_delays), dtype=bool) if state is None else np.asarray(state, dtype=bool)
        new = old.copy()
        vals: list[np.ndarray] = []
        for run, ins in zip(self._steps, self._program):
            vals.append(run(ins, x, vals, old, new, raw))
        word = np.zeros(n, dtype=np.int64)
        for i, slot in enumerate(self._outputs):
            word |= vals[slot].astype(np.int64) << i
        return word, new

    def run(self, sequence: np.ndarray, raw: bool = False) -> np.ndarray:
        """Run ``sequence[T, n, m]`` from the zero state; return the words ``[T, n]``."""
        seq = np.asarray(sequence)
        state = None
        words = np.zeros(seq.shape[:2], dtype=np.int64)
        for t in range(seq.shape[0]):
            words[t], state = self.step(seq[t], state, raw=raw)
        return words
