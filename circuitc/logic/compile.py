"""The compiler's one entry point: :func:`compile_tree`.

``compile_tree(tree)`` lowers the tree to Boolean functions over canonical comparator atoms
(:mod:`~circuitc.logic.atoms`), optimizes them under the theory of sensor readings
(:mod:`~circuitc.logic.passes`), builds the shared-gate netlist
(:mod:`~circuitc.logic.netlist`) and proves it equal to the tree's own netlist over every raw
reading and state (:mod:`~circuitc.logic.prove`). The result, a :class:`CompiledCircuit`,
is what the firmware generator, the exporters, evolution and the build sheet read.

State layout: state bit k is the k-th DELAY occurrence of the tree in pre-order, as in the
reference interpreter; every delay of the tree is kept (the combinational core is optimized
and proven with the state bits as free inputs, which covers the sequential behaviour).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from circuitc.logic.atoms import lower
from circuitc.logic.netlist import Netlist, expression_strings
from circuitc.logic.passes import Options, PassLog, optimize
from circuitc.logic.prove import Proof, prove_equivalent
from circuitc.tree.ast import Node, Sensor
from circuitc.tree.interpret import SensorLayout, flatten, sensor_layout
from circuitc.tree.printer import to_text
from circuitc.tree.validate import distinct_sensors

METRIC_KEYS = ("gates", "aig_ands", "depth", "atoms", "sensors")


@dataclass(frozen=True)
class StateBit:
    """State bit ``slot``: the ``slot``-th DELAY of the tree (pre-order) and its gates."""

    slot: int
    delay: str          # the DELAY subtree, printed
    gate: int           # the netlist's delay gate (its value: the stored bit)
    next_state: int     # the netlist gate whose value is stored at the end of a step


@dataclass(frozen=True)
class CompiledCircuit:
    """A compiled tree (see :func:`compile_tree`)."""

    tree: Node
    layout: SensorLayout
    netlist: Netlist                  # simplified (the original when simplify=False)
    original: Netlist                 # the tree's own netlist, unsimplified
    outputs: list[str]                # readable expression per PROG output
    metrics_before: dict
    metrics_after: dict
    sensors_read: list[Sensor]        # layout order
    sensors_dropped: list[Sensor]     # read by the tree, never by the simplified circuit
    proof: Proof
    state_bits: list[StateBit]
    passes: PassLog = field(default_factory=PassLog)
    seconds: float = 0.0

    def sympy_outputs(self) -> list:
        """The outputs as sympy Boolean expressions over atom symbols (``IR2 > 531``)."""
        # late: sympy adds about 0.35 s to start-up and only this view needs it
        from circuitc.logic.sympy_view import netlist_exprs

        return netlist_exprs(self.netlist)

    def latex_outputs(self) -> list[str]:
        """The outputs in LaTeX."""
        # late: sympy adds about 0.35 s to start-up and only this view needs it
        from circuitc.logic.sympy_view import latex_outputs

        return latex_outputs(self.netlist)

    def as_dict(self) -> dict:
        """A JSON-ready summary (what ``circuitc simplify --json`` prints)."""
        return {
            "outputs": list(self.outputs),
            "before": {k: self.metrics_before[k] for k in METRIC_KEYS},
            "after": {k: self.metrics_after[k] for k in METRIC_KEYS},
            "sensors_read": [s.name for s in self.sensors_read],
            "sensors_dropped": [s.name for s in self.sensors_dropped],
            "equivalent": self.proof.equivalent,
            "proof": self.proof.as_dict(self.layout),
            "state_bits": [{"slot": b.slot, "delay": b.delay} for b in self.state_bits],
            "inputs": self.layout.names,
            "seconds": round(self.seconds, 4),
        }


def _state_bits(tree: Node, net: Netlist) -> list[StateBit]:
    order, _ = flatten(tree)
    nexts = net.next_state()
    bits = []
    for node, slot in order:
        if slot is not None:
            bits.append(StateBit(slot, to_text(node), net.delay(slot), nexts[slot]))
    return sorted(bits, key=lambda b: b.slot)


def compile_tree(tree: Node, *, layout: SensorLayout | None = None, simplify: bool = True,
                 prove: bool = True, options: Options | None = None) -> CompiledCircuit:
    """Compile a circuit tree into a minimized, proven netlist.

    Takes a tree (a ``Prog``), optionally the sensor layout (default: the tree's own,
    :func:`~circuitc.tree.interpret.sensor_layout`), whether to simplify, whether to prove
    the result equal to the tree, and optimizer limits. Returns a :class:`CompiledCircuit`;
    with ``simplify=False`` its netlist is the unsimplified one.
    """
    start = time.perf_counter()
    layout = layout or sensor_layout(tree)
    original = Netlist.from_tree(tree, layout)
    log = PassLog()
    if simplify:
        aig, n_outputs, _ = lower(tree, layout)
        best = optimize(aig, options or Options(), log)
        netlist = Netlist.from_aig(best, layout, n_outputs)
        if netlist.metrics()["aig_ands"] > original.metrics()["aig_ands"]:
            netlist = original   # never worse than the tree itself
            log.notes.append("kept the unsimplified netlist (no smaller form found)")
        if prove:
            proof = prove_equivalent(original, netlist)
        else:
            proof = Proof(True, None, "not proven", 0.0)
    else:
        netlist = original
        proof = Proof(True, None, "identity", 0.0)
    read_cols = set(netlist.sensors_read())
    sensors_read = [s for i, s in enumerate(layout.sensors) if i in read_cols]
    used = {layout.index(s) for s in distinct_sensors(tree)}
    dropped = [layout.sensors[i] for i in sorted(used - read_cols)]
    return CompiledCircuit(
        tree=tree, layout=layout, netlist=netlist, original=original,
        outputs=expression_strings(netlist), metrics_before=original.metrics(),
        metrics_after=netlist.metrics(), sensors_read=sensors_read, sensors_dropped=dropped,
        proof=proof, state_bits=_state_bits(tree, netlist), passes=log,
        seconds=time.perf_counter() - start)
