"""Which sensors a built robot must carry: those its simplified brain actually reads."""

from __future__ import annotations

from circuitc.logic import CompiledCircuit, compile_tree
from circuitc.tree.ast import Prog, Sensor


def sensors_to_mount(tree: Prog, compiled: CompiledCircuit | None = None) -> list[Sensor]:
    """Return the sensors the simplified circuit of *tree* reads, in input order (by position).

    A sensor that appears in the tree but that no output depends on (the logic compiler's
    sensor pruning, proven equivalent to the tree) is left off the robot. *compiled* is the
    tree's :class:`CompiledCircuit` where the caller has it already (otherwise it is compiled).
    """
    if compiled is None:
        compiled = compile_tree(tree)
    return list(compiled.sensors_read)
