"""The code generator's input: a flat list of gates, the boundary between logic and C.

Every target is emitted from one small IR, whatever produced it. One table says it all (a
:class:`IRGate` is ``(op, args, value)``; gate *i* may only use gates ``< i``, so the list is in
topological order)::

    op      args              value       meaning of the gate's bit
    -----   ---------------   ---------   ---------------------------------------------
    CONST   ()                0 or 1      a constant
    GT      (i,)              T           raw[i] > T, T an integer in -1 .. 1023
    GT2     (i, j)            -           raw[i] > raw[j]
    AND     (g1, g2, ...)     -           every gate g_k is 1 (one or more arguments)
    OR      (g1, g2, ...)     -           some gate g_k is 1 (one or more arguments)
    NOT     (g,)              -           gate g is 0
    STATE   ()                b           the stored value of state bit b (a delay's output)

A :class:`CircuitIR` adds the sensor names (input column i is ``sensors[i]``), the gate of each
PROG output (bit k of the output word is ``outputs[k]``) and, for each state bit b, the gate
whose value is stored into b for the next step (``next_state[b]``). State bits start at 0.
Thresholds are already exact integers on raw readings 0..1023 (raw r stands for r/1023), so no
number in the IR is a float.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence, cast

import numpy as np

RAW_MAX = 1023

CONST, GT, GT2, AND, OR, NOT, STATE = "CONST", "GT", "GT2", "AND", "OR", "NOT", "STATE"
OPS = (CONST, GT, GT2, AND, OR, NOT, STATE)


@dataclass(frozen=True)
class IRGate:
    """One gate of the IR (see the module docstring for the meaning of each op)."""

    op: str
    args: tuple[int, ...] = ()
    value: int | None = None

    @staticmethod
    def const(bit: int | bool) -> "IRGate":
        """Return a constant gate (0 or 1)."""
        return IRGate(CONST, (), int(bool(bit)))

    @staticmethod
    def gt(sensor: int, threshold: int) -> "IRGate":
        """Return the comparator ``raw[sensor] > threshold``."""
        return IRGate(GT, (int(sensor),), int(threshold))

    @staticmethod
    def gt2(left: int, right: int) -> "IRGate":
        """Return the comparator ``raw[left] > raw[right]``."""
        return IRGate(GT2, (int(left), int(right)))

    @staticmethod
    def and_(*gates: int) -> "IRGate":
        """Return the AND of earlier gates."""
        return IRGate(AND, tuple(int(g) for g in gates))

    @staticmethod
    def or_(*gates: int) -> "IRGate":
        """Return the OR of earlier gates."""
        return IRGate(OR, tuple(int(g) for g in gates))

    @staticmethod
    def not_(gate: int) -> "IRGate":
        """Return the negation of an earlier gate."""
        return IRGate(NOT, (int(gate),))

    @staticmethod
    def state(bit: int) -> "IRGate":
        """Return the stored value of state bit *bit*."""
        return IRGate(STATE, (), int(bit))


@dataclass(frozen=True)
class CircuitIR:
    """A whole circuit: sensors, gates in topological order, outputs and state updates.

    ``sensors`` are the printed names of the inputs in column order (the tree's sensor
    layout); ``source`` is free text naming where the circuit came from (for comments).
    """

    sensors: tuple[str, ...]
    gates: tuple[IRGate, ...]
    outputs: tuple[int, ...]
    next_state: tuple[int, ...] = ()
    source: str = ""
    def __post_init__(self) -> None:
        for name in ("sensors", "gates", "outputs", "next_state"):
            object.__setattr__(self, name, tuple(getattr(self, name)))

    @property
    def n_sensors(self) -> int:
        """Number of raw inputs (``CIRCUIT_NUM_SENSORS``)."""
        return len(self.sensors)

    @property
    def n_outputs(self) -> int:
        """Number of output bits (``CIRCUIT_NUM_OUTPUTS``)."""
        return len(self.outputs)

    @property
    def n_state(self) -> int:
        """Number of state bits (one per delay)."""
        return len(self.next_state)

    @property
    def sensors_read(self) -> tuple[int, ...]:
        """Input columns that a live comparator depends on, ascending: the only ones to wire.

        A comparator counts when an output or a state update depends on it and its value
        depends on the reading (``raw > -1`` and ``raw[i] > raw[i]`` do not).
        """
        live = used_gates(self)
        read: set[int] = set()
        for i, g in enumerate(self.gates):
            if not live[i] or not is_reading(g):
                continue
            read.update(g.args)
        return tuple(sorted(read))

    def comparators(self) -> list[tuple[int, IRGate]]:
        """Return ``(index, gate)`` for every comparator gate (GT and GT2)."""
        return [(i, g) for i, g in enumerate(self.gates) if g.op in (GT, GT2)]

    def validate(self) -> "CircuitIR":
        """Check every structural rule of the IR; return self or raise ValueError.

        The rules: known ops; arguments of logic gates point to earlier gates; comparator
        arguments are sensor columns; thresholds in -1..1023; state bits in range; outputs
        and next-state entries point to gates. Problems here are bugs of whoever built the
        IR, so they raise ValueError, not a user error.
        """
        n, m, d = len(self.gates), self.n_sensors, self.n_state
        if not self.outputs:
            raise ValueError("a circuit needs at least one output")
        for i, g in enumerate(self.gates):
            if g.op not in OPS:
                raise ValueError(f"gate {i}: unknown op {g.op!r}")
            problem = _GATE_RULES.get(g.op, _logic_gate_problem)(i, g, m, d)
            if problem is not None:
                raise ValueError(f"gate {i}: {problem}")
        for k, o in enumerate(self.outputs):
            if not 0 <= o < n:
                raise ValueError(f"output {k}: no gate {o}")
        for b, s in enumerate(self.next_state):
            if not 0 <= s < n:
                raise ValueError(f"state bit {b}: no gate {s}")
        return self

    def evaluate_batch(self, raw: np.ndarray, state: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Evaluate one step for n input vectors; return ``(words[n] int64, next_state[n, d] bool)``.

        *raw* has shape ``[n, n_sensors]`` (integers 0..1023); *state* ``[n, n_state]``
        (default all 0). This is the IR's own meaning, used to check emitted code against.
        """
        x = np.asarray(raw, dtype=np.int64)
        n = x.shape[0]
        old = np.zeros((n, self.n_state), dtype=bool) if state is None else np.asarray(state, dtype=bool)
        vals: list[np.ndarray] = []
        for g in self.gates:
            if g.op == CONST:
                vals.append(np.full(n, bool(g.value)))
            elif g.op == GT:
                vals.append(x[:, g.args[0]] > cast(int, g.value))
            elif g.op == GT2:
                vals.append(x[:, g.args[0]] > x[:, g.args[1]])
            elif g.op == AND:
                vals.append(np.logical_and.reduce([vals[a] for a in g.args]))
            elif g.op == OR:
                vals.append(np.logical_or.reduce([vals[a] for a in g.args]))
            elif g.op == NOT:
                vals.append(~vals[g.args[0]])
            else:
                vals.append(old[:, g.value].copy())
        words = np.zeros(n, dtype=np.int64)
        for k, o in enumerate(self.outputs):
            words |= vals[o].astype(np.int64) << k
        new = np.stack([vals[s] for s in self.next_state], axis=1) if self.next_state else np.zeros((n, 0), bool)
        return words, new


def is_reading(g: IRGate) -> bool:
    """True when comparator *g* depends on its reading (not ``raw > -1`` or ``raw[i] > raw[i]``)."""
    if g.op == GT:
        return cast(int, g.value) >= 0
    if g.op == GT2:
        return g.args[0] != g.args[1]
    return False


def gate_counts(ir: CircuitIR) -> dict[str, int]:
    """Return how many gates of each op *ir* has (for reports)."""
    counts = {op: 0 for op in OPS}
    for g in ir.gates:
        counts[g.op] += 1
    return counts


def used_gates(ir: CircuitIR) -> list[bool]:
    """Return, for each gate, whether an output or a state update depends on it."""
    live = [False] * len(ir.gates)
    stack = list(ir.outputs) + list(ir.next_state)
    while stack:
        i = stack.pop()
        if live[i]:
            continue
        live[i] = True
        if ir.gates[i].op in (AND, OR, NOT):
            stack.extend(ir.gates[i].args)
    return live


def relabel(ir: CircuitIR, sensors: Sequence[str]) -> CircuitIR:
    """Return *ir* with new sensor names (same count), for tests and adapters."""
    if len(sensors) != ir.n_sensors:
        raise ValueError("relabel needs one name per sensor column")
    return CircuitIR(tuple(sensors), ir.gates, ir.outputs, ir.next_state, ir.source)


# ----------------------------------------------------------------------------- gate rules
# each takes (index, gate, sensor columns, state bits) and returns what is wrong, or None

def _const_problem(i: int, g: IRGate, m: int, d: int) -> str | None:
    if g.args or g.value not in (0, 1):
        return "CONST takes no arguments and a value 0 or 1"
    return None


def _gt_problem(i: int, g: IRGate, m: int, d: int) -> str | None:
    if len(g.args) != 1 or not 0 <= g.args[0] < m:
        return f"GT reads one sensor column in 0..{m - 1}"
    if not isinstance(g.value, int) or not -1 <= g.value <= RAW_MAX:
        return f"GT threshold must be an integer in -1..{RAW_MAX}, got {g.value!r}"
    return None


def _gt2_problem(i: int, g: IRGate, m: int, d: int) -> str | None:
    if len(g.args) != 2 or not all(0 <= a < m for a in g.args):
        return f"GT2 reads two sensor columns in 0..{m - 1}"
    return None


def _state_problem(i: int, g: IRGate, m: int, d: int) -> str | None:
    if g.args or not isinstance(g.value, int) or not 0 <= g.value < d:
        return f"STATE reads one state bit in 0..{d - 1}"
    return None


def _logic_gate_problem(i: int, g: IRGate, m: int, d: int) -> str | None:
    """AND, OR (one or more earlier gates) and NOT (exactly one)."""
    arity_ok = len(g.args) == 1 if g.op == NOT else len(g.args) >= 1
    if not arity_ok:
        return f"wrong number of arguments for {g.op}"
    if not all(0 <= a < i for a in g.args):
        return f"{g.op} may only use earlier gates"
    return None


_GATE_RULES: dict[str, Callable[[int, IRGate, int, int], str | None]] = {
    CONST: _const_problem, GT: _gt_problem, GT2: _gt2_problem, STATE: _state_problem,
}
