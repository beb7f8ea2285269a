"""Parsing the circuit-tree notation, with ``line:column`` in every error.

Grammar (whitespace and line breaks are free; ``;`` starts a comment to the end of the line)::

    tree     := "(" "PROG" boolean+ ")"
    boolean  := "(" ("AND" | "OR") boolean boolean+ ")"
              | "(" ("NOT" | "DELAY") boolean ")"
              | "(" ">" operand operand ")"
    operand  := SENSOR_INDEX            IR3, LIGHT0          (fixed body)
              | ("IR" | "LIGHT") NUMBER  IR 0.97             (position in [0, 1))
              | NUMBER                   0.52, 1, .5, 2e-1   (threshold)

The parser keeps an explicit stack, so nesting depth is bounded only by :data:`MAX_NESTING`,
never by Python's recursion limit. Structural rules (arity, what may nest in what, position
range, one sensor style per tree) are checked here; rules that need a body (the sensor index
range) are in :mod:`circuitc.tree.validate`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
import stat
import sys

from circuitc.errors import CircuitcError
from circuitc.tree.ast import Compare, Const, Gate, Node, Op, Pos, Prog, Sensor, SensorKind, is_boolean, walk

#: deepest nesting of parentheses accepted (evolved trees are at most 13 deep)
MAX_NESTING = 1000

#: a number literal: at most this many characters, and an exponent of at most this size
MAX_NUMBER_CHARS = 40
MAX_EXPONENT = 40
_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?\Z")
_FIXED_SENSOR = re.compile(r"(IR|LIGHT)(0|[1-9]\d*)\Z")
_ATOM_CHARS = frozenset("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._+-><=")
_OPERATORS = {op.value: op for op in Op}
_GATE_ARITY = {Op.AND: (2, None), Op.OR: (2, None), Op.NOT: (1, 1), Op.DELAY: (1, 1), Op.PROG: (1, None)}


@dataclass
class _Token:
    kind: str  # "(" ")" "atom" "eof"
    text: str
    pos: Pos


@dataclass
class _Frame:
    op: Op
    pos: Pos
    items: list = field(default_factory=list)


def _describe(node: Node) -> str:
    """Name a node for an error message."""
    if isinstance(node, Sensor):
        return f"the sensor {node.name}"
    if isinstance(node, Const):
        return f"the number {node.text}"
    return f"a ({node.op.value} ...) expression"


class _Lexer:
    def __init__(self, text: str, where: str):
        self.text = text
        self.where = where
        self.i = 0
        self.line = 1
        self.col = 1

    def error(self, pos: Pos, what: str) -> CircuitcError:
        return CircuitcError(f"{self.where}{pos}", what)

    def _advance(self, ch: str) -> None:
        self.i += 1
        if ch == "\n":
            self.line += 1
            self.col = 1
        else:
            self.col += 1

    def next(self) -> _Token:
        text = self.text
        while self.i < len(text):
            ch = text[self.i]
            if ch in " \t\r\n\f\v":
                self._advance(ch)
            elif ch == ";":
                while self.i < len(text) and text[self.i] != "\n":
                    self._advance(text[self.i])
            else:
                break
        pos = Pos(self.line, self.col)
        if self.i >= len(text):
            return _Token("eof", "", pos)
        ch = text[self.i]
        if ch in "()":
            self._advance(ch)
            return _Token(ch, ch, pos)
        if ch not in _ATOM_CHARS:
            shown = repr(ch) if ch.isprintable() else f"U+{ord(ch):04X}"
            raise self.error(pos, f"unexpected character {shown}")
        start = self.i
        while self.i < len(text) and text[self.i] in _ATOM_CHARS:
            self._advance(text[self.i])
        end_ch = text[self.i] if self.i < len(text) else ""
        if end_ch and end_ch not in "() \t\r\n\f\v;":
            shown = repr(end_ch) if end_ch.isprintable() else f"U+{ord(end_ch):04X}"
            raise self.error(Pos(self.line, self.col), f"unexpected character {shown}")
        return _Token("atom", text[start:self.i], pos)


def _number(token: _Token, lexer: _Lexer) -> Const:
    text = token.text
    if len(text) > MAX_NUMBER_CHARS:
        raise lexer.error(token.pos, f"number {text[:12]}... is {len(text)} characters long "
                                     f"(at most {MAX_NUMBER_CHARS})")
    if not _NUMBER.match(text):
        raise lexer.error(token.pos, f"malformed number {text!r}")
    exponent = re.search(r"[eE]([+-]?\d+)\Z", text)
    if exponent and abs(int(exponent.group(1))) > MAX_EXPONENT:
        raise lexer.error(token.pos, f"number {text} is out of range (exponents up to +-{MAX_EXPONENT})")
    return Const(Fraction(text), text, token.pos)


def _operand(token: _Token, lexer: _Lexer) -> Node:
    """Turn an atom token (and, for ``IR <p>``, the token after it) into a terminal."""
    text = token.text
    m = _FIXED_SENSOR.match(text)
    if m:
        return Sensor(SensorKind(m.group(1)), index=int(m.group(2)), pos=token.pos)
    if text in ("IR", "LIGHT"):
        nxt = lexer.next()
        if nxt.kind != "atom" or not (nxt.text[:1].isdigit() or nxt.text[:1] in ".+-"):
            found = "the end of the input" if nxt.kind == "eof" else repr(nxt.text)
            raise lexer.error(nxt.pos, f"{text} must be followed by a sensor position in [0, 1) "
                                       f"(or written {text}<k> for a fixed sensor), found {found}")
        value = _number(nxt, lexer)
        if not (0 <= value.value < 1):
            raise lexer.error(nxt.pos, f"sensor position {nxt.text} is outside [0, 1)")
        return Sensor(SensorKind(text), position=value.value, text=nxt.text, pos=token.pos)
    if text[:1].isdigit() or text[:1] in ".+-":
        return _number(token, lexer)
    if text in _OPERATORS:
        raise lexer.error(token.pos, f"operator {text} must follow '(': write ({text} ...)")
    m = re.match(r"(IR|LIGHT)0\d+\Z", text)
    if m:
        raise lexer.error(token.pos, f"write sensor numbers without leading zeros, not {text!r}")
    raise lexer.error(token.pos, f"unknown terminal {text!r} (expected IR<k>, LIGHT<k>, IR <p>, LIGHT <p> or a number)")


def _check_child(parent: _Frame, child: Node, lexer: _Lexer) -> None:
    pos = child.pos or parent.pos
    if parent.op is Op.GT:
        if is_boolean(child):
            raise lexer.error(pos, f"a comparator's operands must be sensors or numbers, not {_describe(child)}")
    elif not is_boolean(child):
        raise lexer.error(pos, f"{parent.op.value} inputs must be Boolean (a gate or a comparison), not {_describe(child)}")


def _build(frame: _Frame, lexer: _Lexer) -> Node:
    n = len(frame.items)
    if frame.op is Op.GT:
        if n != 2:
            raise lexer.error(frame.pos, f"the comparator > takes 2 operands, got {n}")
        return Compare(frame.items[0], frame.items[1], pos=frame.pos)
    low, high = _GATE_ARITY[frame.op]
    if n < low or (high is not None and n > high):
        want = f"exactly {low}" if low == high else f"at least {low}"
        noun = "output" if frame.op is Op.PROG else "input"
        raise lexer.error(frame.pos, f"{frame.op.value} takes {want} {noun}{'s' if low != 1 else ''}, got {n}")
    if frame.op is Op.PROG:
        return Prog(tuple(frame.items), pos=frame.pos)
    return Gate(frame.op, tuple(frame.items), pos=frame.pos)


def _check_one_sensor_style(root: Node, where: str) -> None:
    first: Sensor | None = None
    for node in walk(root):
        if isinstance(node, Sensor):
            if first is None:
                first = node
            elif node.positioned != first.positioned:
                fixed, placed = (first, node) if not first.positioned else (node, first)
                raise CircuitcError(
                    f"{where}{node.pos}" if node.pos else where.rstrip(":"),
                    f"a tree uses either fixed-body sensors (like {fixed.name}) or positioned sensors "
                    f"(like {placed.name}), not both",
                )


def parse_node(text: str, source: str | None = None) -> Node:
    """Parse *text* holding exactly one expression of the notation; return its node.

    *source* names the input in errors (``brain.txt`` gives ``brain.txt:3:14: ...``). Raises
    :class:`CircuitcError` for any malformed input.
    """
    where = f"{source}:" if source else ""
    lexer = _Lexer(text, where)
    frames: list[_Frame] = []
    top: list[Node] = []
    while True:
        token = lexer.next()
        if token.kind == "eof":
            break
        if token.kind == ")" and not frames:
            raise lexer.error(token.pos, "unexpected ')' with no '(' open")
        if top and not frames:
            raise lexer.error(token.pos, "unexpected text after the end of the tree")
        if token.kind == "(":
            frames.append(_open(token, lexer, frames))
        elif token.kind == ")":
            node = _build(frames.pop(), lexer)
            if frames:
                _check_child(frames[-1], node, lexer)
                frames[-1].items.append(node)
            else:
                top.append(node)
        else:
            node = _operand(token, lexer)
            if not frames:
                raise lexer.error(token.pos, f"expected '(' to start an expression, found {_describe(node)}")
            _check_child(frames[-1], node, lexer)
            frames[-1].items.append(node)
    if frames:
        raise lexer.error(frames[-1].pos, f"'(' of ({frames[-1].op.value} ...) is never closed")
    if not top:
        raise lexer.error(Pos(1, 1), "empty input: expected a tree such as (PROG (> IR0 0.5))")
    _check_one_sensor_style(top[0], where)
    return top[0]


def _open(token: _Token, lexer: _Lexer, frames: list[_Frame]) -> _Frame:
    """The frame of the expression the '(' *token* opens: reads its operator and checks that it
    may stand inside the open *frames*."""
    head = lexer.next()
    if head.kind == ")":
        raise lexer.error(token.pos, "empty parentheses: expected an operator such as (AND ...)")
    if head.kind == "eof":
        raise lexer.error(token.pos, "'(' is never closed")
    if head.kind == "(" or head.text not in _OPERATORS:
        found = "'('" if head.kind == "(" else repr(head.text)
        raise lexer.error(head.pos, f"unknown operator {found} (expected PROG, AND, OR, NOT, DELAY or >)")
    op = _OPERATORS[head.text]
    if frames and frames[-1].op is Op.GT:
        raise lexer.error(token.pos, f"a comparator's operands must be sensors or numbers, not a ({op.value} ...) expression")
    if op is Op.PROG and frames:
        raise lexer.error(head.pos, "PROG may only appear at the root of a tree")
    if len(frames) >= MAX_NESTING:
        raise lexer.error(token.pos, f"nesting deeper than {MAX_NESTING} levels")
    return _Frame(op, token.pos)


def parse(text: str, source: str | None = None) -> Prog:
    """Parse a whole circuit tree ``(PROG ...)`` from *text*; return its :class:`Prog` root.

    *source* names the input in errors. Raises :class:`CircuitcError` when the text is not a
    well-formed tree, or is a well-formed expression whose root is not PROG.
    """
    node = parse_node(text, source)
    if not isinstance(node, Prog):
        where = f"{source}:" if source else ""
        raise CircuitcError(f"{where}{node.pos}", f"a tree must start with (PROG ...), found {_describe(node)}")
    return node


def decode_source(data: bytes, source: str) -> str:
    """Decode file bytes as UTF-8 text (a leading BOM is dropped); return the text.

    Raises :class:`CircuitcError` at the line and column of the first byte that is not UTF-8.
    """
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        before = data[: err.start].decode("utf-8", errors="replace")
        line = before.count("\n") + 1
        column = len(before) - (before.rfind("\n") + 1) + 1
        raise CircuitcError(f"{source}:{line}:{column}", f"not UTF-8 text (byte 0x{data[err.start]:02x})") from None


def read_text_file(path: str | Path) -> str:
    """Read a UTF-8 text file (``-`` is standard input); return its text.

    Raises :class:`CircuitcError` naming the file when it is missing, a folder, unreadable or
    not UTF-8.
    """
    name = str(path)
    if name == "-":
        if sys.stdin is None:  # started with standard input closed
            raise CircuitcError("<stdin>", "standard input is closed; give a file instead of -")
        return decode_source(sys.stdin.buffer.read(), "<stdin>")
    if not name.strip():
        raise CircuitcError("file", "the file name is empty (give a file, or - for standard input)")
    p = Path(path)
    try:
        mode = p.stat().st_mode
        if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):  # /dev/zero would never end
            raise CircuitcError(name, "is a device, not a file")
        data = p.read_bytes()
    except FileNotFoundError:
        raise CircuitcError(name, "no such file") from None
    except IsADirectoryError:
        raise CircuitcError(name, "is a folder, not a file") from None
    except PermissionError:
        raise CircuitcError(name, "permission denied") from None
    except OSError as err:
        raise CircuitcError(name, f"cannot read: {err.strerror or err}") from None
    return decode_source(data, name)
