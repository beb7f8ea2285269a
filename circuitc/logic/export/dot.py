"""Graphviz drawings of a tree and of its netlist, and rendering through Debian's ``dot``.

Both drawings flow upwards (``rankdir=BT``): comparators at the bottom, outputs on top. In the
tree every occurrence is its own node; in the netlist each gate is drawn once, so a shared
gate has several fan-out edges. Delay inputs (the next state) are dashed edges.
:func:`side_by_side` puts both in one picture (two clusters), as ``circuitc show`` draws it.
"""

from __future__ import annotations

import shutil
import subprocess

from circuitc.errors import CircuitcError
from circuitc.logic.netlist import GateKind
from circuitc.tree.ast import Compare, Const, Node, Op, Operand, Prog, Sensor
from circuitc.tree.interpret import flatten

_STYLE = {
    "cmp": 'shape=box, style="rounded,filled", fillcolor="#e8f0fe"',
    "and": 'shape=ellipse, style=filled, fillcolor="#fff3cd"',
    "or": 'shape=ellipse, style=filled, fillcolor="#d4edda"',
    "not": 'shape=circle, width=0.3, fixedsize=false, style=filled, fillcolor="#f8d7da"',
    "delay": 'shape=box, peripheries=2, style=filled, fillcolor="#e2e3e5"',
    "const": "shape=plaintext",
    "out": 'shape=invhouse, style=filled, fillcolor="#cfe2ff"',
}


def _q(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _operand(node: Operand) -> str:
    if isinstance(node, Sensor):
        return node.name
    return node.text


def tree_lines(tree: Node, prefix: str = "t") -> list[str]:
    """DOT statements drawing *tree* (node names start with *prefix*)."""
    order, children = flatten(tree)
    lines = []
    kind_of = {Op.AND: "and", Op.OR: "or", Op.NOT: "not", Op.DELAY: "delay"}
    for i, (node, slot) in enumerate(order):
        if isinstance(node, (Sensor, Const)):
            continue
        name = f"{prefix}{i}"
        if isinstance(node, Prog):
            lines.append(f"  {name} [label=PROG, {_STYLE['out']}];")
        elif isinstance(node, Compare):
            lines.append(f"  {name} [label={_q(_operand(node.left) + ' > ' + _operand(node.right))}, {_STYLE['cmp']}];")
        else:
            kind = kind_of[node.op]
            label = f"DELAY q{slot}" if node.op is Op.DELAY else node.op.value
            lines.append(f"  {name} [label={_q(label)}, {_STYLE[kind]}];")
        if not isinstance(node, Compare):
            for pos, j in enumerate(children[i]):
                tail = "" if not isinstance(node, Prog) else f" [label=y{pos}]"
                lines.append(f"  {prefix}{j} -> {name}{tail};")
    return lines


def netlist_lines(net, prefix: str = "n") -> list[str]:
    """DOT statements drawing a :class:`~circuitc.logic.netlist.Netlist`, each gate once."""
    lines = []
    for g in net.topological():
        name = f"{prefix}{g.id}"
        lines.append(f"  {name} [label={_q(net.label(g.id))}, {_STYLE[g.kind]}];")
        if g.kind is not GateKind.DELAY:
            for f in g.fanins:
                lines.append(f"  {prefix}{f} -> {name};")
    for slot, drv in enumerate(net.next_state()):
        lines.append(f"  {prefix}{drv} -> {prefix}{net.delay(slot)} [style=dashed, label=next];")
    for i, o in enumerate(net.outputs):
        lines.append(f"  {prefix}y{i} [label=y{i}, {_STYLE['out']}];")
        lines.append(f"  {prefix}{o} -> {prefix}y{i};")
    return lines


def _graph(body: list[str], title: str = "") -> str:
    head = ["digraph circuit {", "  rankdir=BT;", '  node [fontname="Helvetica", fontsize=11];',
            '  edge [arrowsize=0.6, fontname="Helvetica", fontsize=10];']
    if title:
        head.append(f"  label={_q(title)}; labelloc=t;")
    return "\n".join(head + body + ["}"]) + "\n"


def tree_dot(tree: Node, title: str = "") -> str:
    """A DOT graph of the tree."""
    return _graph(tree_lines(tree), title)


def netlist_dot(net, title: str = "") -> str:
    """A DOT graph of the netlist (shared gates drawn once)."""
    return _graph(netlist_lines(net), title)


def side_by_side(tree: Node, net, title: str = "") -> str:
    """One DOT graph with the tree (left) and the netlist (right) as two clusters."""
    m = net.metrics()
    caption = f"netlist: {m['gates']} gates, {m['aig_ands']} AIG ANDs, depth {m['depth']}"
    body = ["  subgraph cluster_tree {", '    label="tree"; style=rounded; color=gray;']
    body += ["  " + l for l in tree_lines(tree, "t")]
    body += ["  }", "  subgraph cluster_netlist {", f"    label={_q(caption)}; style=rounded; color=gray;"]
    body += ["  " + l for l in netlist_lines(net, "n")]
    body += ["  }"]
    return _graph(body, title)


#: how long Graphviz may take to lay out one picture (a tree 1000 deep takes longer)
DOT_TIMEOUT_S = 120.0


def render(dot_text: str, fmt: str, where: str = "dot") -> bytes:
    """Render DOT text with Graphviz ``dot`` to *fmt* (``svg`` or ``png``); return the bytes.

    Raises :class:`CircuitcError` when ``dot`` is missing, fails or takes more than :data:`DOT_TIMEOUT_S`.
    """
    exe = shutil.which("dot")
    if exe is None:
        raise CircuitcError(where, "Graphviz 'dot' is not installed (Debian: apt install graphviz); "
                                   "use --format dot to write the graph source instead")
    try:
        proc = subprocess.run([exe, f"-T{fmt}"], input=dot_text.encode(), capture_output=True, timeout=DOT_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        raise CircuitcError(where, f"Graphviz 'dot' took more than {DOT_TIMEOUT_S:g} s to lay out the graph "
                                   f"({dot_text.count(chr(10))} lines of DOT); use --format dot to write the graph "
                                   "source instead") from None
    if proc.returncode != 0:
        message = proc.stderr.decode(errors="replace").strip().splitlines()
        raise CircuitcError(where, f"dot failed: {message[-1] if message else 'exit ' + str(proc.returncode)}")
    return proc.stdout
