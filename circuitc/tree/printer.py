"""Printing circuit trees in the paper's S-expression notation.

``to_text`` writes the canonical one-line form: single spaces, numbers exactly as they were
written. Parsing that text gives back an equal tree, and the paper's brain prints back
character for character. ``to_json`` gives a plain-data view of the AST for tools.
"""

from __future__ import annotations

import json

from circuitc.tree.ast import Compare, Const, Interior, Node, Sensor, postorder


def _head(node: Interior) -> str:
    return node.op.value


def to_text(node: Node) -> str:
    """Return the canonical one-line text of *node* (any node, not only a whole tree)."""
    parts: list[str] = []
    # stack items are nodes to print or literal strings to emit
    stack: list[Node | str] = [node]
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            parts.append(item)
            continue
        if isinstance(item, Sensor):
            parts.append(item.name)
        elif isinstance(item, Const):
            parts.append(item.text)
        else:
            parts.append("(" + _head(item))
            stack.append(")")
            for child in reversed(item.children):
                stack.append(child)
                stack.append(" ")
    return "".join(parts)


def to_pretty(node: Node, indent: int = 2, width: int = 80) -> str:
    """Return *node* as indented text: a subtree that fits in *width* stays on one line."""
    lines: list[str] = []
    stack: list[tuple[Node | str, int]] = [(node, 0)]
    while stack:
        item, level = stack.pop()
        if isinstance(item, str):
            lines[-1] += item
            continue
        flat = to_text(item)
        if len(flat) + level * indent <= width or isinstance(item, (Sensor, Const, Compare)):
            lines.append(" " * (level * indent) + flat)
            continue
        lines.append(" " * (level * indent) + "(" + _head(item))
        stack.append((")", level))
        for child in reversed(item.children):
            stack.append((child, level + 1))
    return "\n".join(lines)


def to_json(node: Node) -> dict:
    """Return a JSON-ready dict of *node*.

    Shapes: ``{"op": "PROG"|"AND"|"OR"|"NOT"|"DELAY"|">", "children": [...]}`` for interior
    nodes, ``{"sensor": "IR", "index": 3}`` or ``{"sensor": "IR", "position": "0.97"}`` for
    sensors and ``{"const": "0.52"}`` for thresholds (numbers as their exact literal text).
    """
    results: dict[int, dict] = {}
    for current in postorder(node):
        out: dict[str, object]
        if isinstance(current, Sensor):
            out = {"sensor": current.kind.value}
            if current.positioned:
                out["position"] = current.text
            else:
                out["index"] = current.index
        elif isinstance(current, Const):
            out = {"const": current.text}
        else:
            out = {"op": current.op.value, "children": [results[id(c)] for c in current.children]}
        results[id(current)] = out
    return results[id(node)]


def to_json_text(node: Node) -> str:
    """Return :func:`to_json` of *node* as JSON text (``json.dumps``'s default form), written
    with an explicit stack, so a tree of any depth prints (json's encoder recurses, two levels
    per node)."""
    parts: list[str] = []
    # stack items are nodes to write or literal text to emit
    stack: list[Node | str] = [node]
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            parts.append(item)
        elif isinstance(item, (Sensor, Const)):
            parts.append(json.dumps(to_json(item)))
        else:
            parts.append(f'{{"op": {json.dumps(item.op.value)}, "children": [')
            stack.append("]}")
            for k, child in enumerate(reversed(item.children)):
                stack.append(child)
                if k < len(item.children) - 1:
                    stack.append(", ")
    return "".join(parts)


__all__ = ["to_text", "to_pretty", "to_json", "to_json_text"]
