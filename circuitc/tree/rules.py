"""The rules a circuit tree is grown and bred under: which leaves it may have (:class:`Terminals`)
and how large it may grow (:class:`TreeRules`).

Task files (circuitc.tasks) set them and the GP operators (circuitc.evolve.gp) follow them, so
they live below both.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

from circuitc.tree.ast import Op, SensorKind
from circuitc.tree.interpret import FIXED_SENSOR_COUNT

#: the gates a grown tree may use, in the order task files name them
FUNCTIONS = ("AND", "OR", "NOT", "DELAY")


@dataclass(frozen=True)
class Terminals:
    """What the leaves of a tree may be.

    ``kinds``: sensor kinds offered (IR, LIGHT); ``positioned``: sensors are placed on an
    evolved body (``IR 0.97``) rather than numbered on the Khepera (``IR3``);
    ``position_digits`` / ``threshold_digits``: decimals of positions and thresholds (the grid
    on which they are drawn and averaged); ``threshold_range``: thresholds lie in it;
    ``sensor_rate``: probability that a random operand is a sensor rather than a threshold.
    """

    kinds: tuple[SensorKind, ...] = (SensorKind.IR,)
    positioned: bool = False
    position_digits: int = 2
    threshold_digits: int = 2
    threshold_range: tuple[Fraction, Fraction] = (Fraction(0), Fraction(1))
    sensor_rate: float = 0.5
    fixed_count: int = FIXED_SENSOR_COUNT


@dataclass(frozen=True)
class TreeRules:
    """How trees are grown and bounded: outputs of PROG, gates, depth limits and the most
    distinct sensors a tree may read (None: no limit; see :func:`limit_sensors`)."""

    terminals: Terminals = field(default_factory=Terminals)
    outputs: int = 3
    functions: tuple[str, ...] = FUNCTIONS
    init_depth: tuple[int, int] = (2, 6)
    max_depth: int = 13
    max_sensors: int | None = None

    @property
    def gate_ops(self) -> tuple[Op, ...]:
        return tuple(Op(f) for f in self.functions)
