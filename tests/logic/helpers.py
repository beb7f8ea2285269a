"""Shared helpers of the logic tests: reference checks against the tree interpreter."""

from __future__ import annotations

import numpy as np

from circuitc.logic.prove import boundary_readings
from circuitc.tree.interpret import BatchInterpreter


def assert_agrees(tree, net, seed: int = 0, n_random: int = 256) -> None:
    """Check a netlist against the reference interpreter on random and boundary readings,
    with random states (one step), and over a short sequence from the zero state."""
    bi = BatchInterpreter(tree, net.layout)
    raw = boundary_readings([net], n_random=n_random, seed=seed)
    rng = np.random.default_rng(seed)
    state = rng.integers(0, 2, size=(len(raw), bi.n_delays)).astype(bool)
    want_w, want_s = bi.step(raw, state, raw=True)
    got_w, got_s = net.evaluate_batch(raw, state)
    bad = np.nonzero((want_w != got_w) | np.any(want_s != got_s, axis=1))[0]
    assert len(bad) == 0, f"differs on raw {raw[bad[0]].tolist()} state {state[bad[0]].tolist()}"
    # a run from the zero state: the same readings as a sequence of 8 robots
    seq = raw[: (len(raw) // 8) * 8].reshape(-1, 8, raw.shape[1])
    want = bi.run(seq, raw=True)
    s = np.zeros((8, bi.n_delays), dtype=bool)
    for t in range(seq.shape[0]):
        w, s = net.evaluate_batch(seq[t], s)
        assert (w == want[t]).all(), f"sequence differs at step {t}"


def parse_blif(text: str):
    """A small BLIF reader for tests: return (inputs, outputs, latches, tables)."""
    lines = []
    for raw in text.splitlines():
        raw = raw.split("#", 1)[0].rstrip()
        if raw:
            lines.append(raw)
    inputs, outputs, latches, tables = [], [], [], []
    i = 0
    while i < len(lines):
        words = lines[i].split()
        if words[0] == ".inputs":
            inputs = words[1:]
        elif words[0] == ".outputs":
            outputs = words[1:]
        elif words[0] == ".latch":
            latches.append((words[1], words[2], words[3] if len(words) > 3 else "0"))
        elif words[0] == ".names":
            rows = []
            while i + 1 < len(lines) and not lines[i + 1].startswith("."):
                i += 1
                rows.append(lines[i].split())
            tables.append((words[1:-1], words[-1], rows))
        i += 1
    return inputs, outputs, latches, tables


def eval_blif(text: str, values: dict) -> dict:
    """Evaluate a combinational BLIF on a dict of input values; return every signal."""
    _, _, latches, tables = parse_blif(text)
    val = dict(values)
    for _, q, init in latches:
        val.setdefault(q, init == "1")
    pending = list(tables)
    while pending:
        rest = []
        for ins, out, rows in pending:
            if not all(x in val for x in ins):
                rest.append((ins, out, rows))
                continue
            on = False
            for row in rows:
                cube, bit = (row[0], row[1]) if ins else ("", row[0])
                if all(c == "-" or (c == "1") == val[x] for c, x in zip(cube, ins)):
                    on = bit == "1"
                    break
            val[out] = on
        assert len(rest) < len(pending), "BLIF has a cycle or an undriven signal"
        pending = rest
    return val


def eval_aag(text: str, inputs: list[bool], latches: list[bool]) -> tuple[list[bool], list[bool]]:
    """Evaluate ASCII AIGER: return (outputs, next latch values)."""
    lines = text.splitlines()
    _, m, i, l, o, a = lines[0].split()
    i, l, o, a = int(i), int(l), int(o), int(a)
    val = {0: False}
    pos = 1
    for k in range(i):
        val[int(lines[pos]) >> 1] = inputs[k]
        pos += 1
    latch_next = []
    for k in range(l):
        cur, nxt = map(int, lines[pos].split()[:2])
        val[cur >> 1] = latches[k]
        latch_next.append(nxt)
        pos += 1
    outs = [int(lines[pos + k]) for k in range(o)]
    pos += o

    def lit(x: int) -> bool:
        return val[x >> 1] ^ bool(x & 1)

    for k in range(a):
        lhs, r0, r1 = map(int, lines[pos + k].split())
        assert lhs > r0 >= r1 and lhs % 2 == 0
        val[lhs >> 1] = lit(r0) and lit(r1)
    return [lit(x) for x in outs], [lit(x) for x in latch_next]


def verilog_testbench(n_inputs: int, n_outputs: int, vectors_file: str, steps: int) -> str:
    """A testbench reading ``steps`` lines of n_inputs hex readings, printing y after each."""
    decl = "\n".join(f"  reg [9:0] s{i};" for i in range(n_inputs))
    ports = ", ".join([".clk(clk)", ".rst(rst)"] + [f".s{i}(s{i})" for i in range(n_inputs)] + [".y(y)"])
    assign = "\n".join(f"      s{i} = mem[t * {n_inputs} + {i}];" for i in range(n_inputs))
    return f"""`timescale 1ns/1ns
module tb;
  reg clk = 0, rst = 1;
{decl}
  wire [{n_outputs - 1}:0] y;
  reg [9:0] mem [0:{steps * n_inputs - 1}];
  integer t;
  circuit dut({ports});
  initial begin
    $readmemh("{vectors_file}", mem);
    #1 clk = 1; #1 clk = 0; rst = 0;
    for (t = 0; t < {steps}; t = t + 1) begin
{assign}
      #1 $display("%0d", y);
      clk = 1; #1 clk = 0;
    end
    $finish;
  end
endmodule
"""


def eval_bit_verilog(text: str, raw: np.ndarray) -> np.ndarray:
    """Evaluate the combinational wires of netlist_verilog's bit-level form (no delays) on raw
    readings (rows: readings, columns: sensors); return the outputs, one column each."""
    import re

    val: dict[str, np.ndarray] = {}
    n = len(raw)

    def lit(s: str) -> np.ndarray:
        s = s.strip()
        if s.startswith("~"):
            return ~lit(s[1:])
        if s in ("1'b0", "1'b1"):
            return np.full(n, s == "1'b1")
        m = re.fullmatch(r"s(\d+)\[(\d)\]", s)
        if m:
            return (raw[:, int(m.group(1))] >> int(m.group(2)) & 1).astype(bool)
        return val[s]

    outs = {}
    for line in text.splitlines():
        m = re.match(r"\s*(?:wire (\w+)|assign y\[(\d+)\]) = ([^;]*);", line)
        if not m:
            continue
        expr = m.group(3)
        if " & " in expr:
            v = np.logical_and.reduce([lit(p) for p in expr.split(" & ")])
        elif " | " in expr:
            v = np.logical_or.reduce([lit(p) for p in expr.split(" | ")])
        else:
            v = lit(expr)
        if m.group(1):
            val[m.group(1)] = v
        else:
            outs[int(m.group(2))] = v
    return np.stack([outs[i] for i in sorted(outs)], axis=1)
