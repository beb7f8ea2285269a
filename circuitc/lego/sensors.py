"""Which sensors a built robot must carry: those its simplified brain actually reads."""

from __future__ import annotations

from circuitc.logic import compile_tree
from circuitc.tree.ast import Prog, Sensor


def sensors_to_mount(tree: Prog) -> list[Sensor]:
    """Return the sensors the simplified circuit of *tree* reads, in input order (by position).

    A sensor that appears in the tree but that no output depends on (the logic compiler's
    sensor pruning, proven equivalent to the tree) is left off the robot.
    """
    return list(compile_tree(tree).sensors_read)
