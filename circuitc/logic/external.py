"""Running Berkeley ABC and Yosys (Debian's ``berkeley-abc`` and ``yosys``) on our circuits.

Used by the benchmarks and the tests to compare against ABC and to check exports; the compiler
itself never needs either tool. ABC reads BLIF here (it reads binary AIGER only). Debian's ABC
ships no ``abc.rc``, so the ``resyn2`` script is spelled out.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

#: ABC's resyn2 script (b; rw; rf; b; rw; rwz; b; rfz; rwz; b) with its aliases spelled out,
#: since Debian's berkeley-abc ships no abc.rc
RESYN2 = "balance; rewrite; refactor; balance; rewrite; rewrite -z; balance; refactor -z; rewrite -z; balance"
#: the optimisation script we compare against
ABC_SCRIPT = f"strash; dc2; {RESYN2}; dc2"

ABC = "berkeley-abc"
YOSYS = "yosys"


class ToolError(RuntimeError):
    """An external tool failed or printed something we could not read."""


@dataclass(frozen=True)
class AbcStats:
    """What ABC's ``print_stats`` reports: inputs, outputs, latches, AND nodes and levels."""

    inputs: int
    outputs: int
    latches: int
    ands: int
    levels: int


def have(tool: str) -> bool:
    """True when the executable *tool* is on PATH."""
    return shutil.which(tool) is not None


_STATS = re.compile(r"i/o\s*=\s*(\d+)/\s*(\d+)\s+lat\s*=\s*(\d+)\s+and\s*=\s*(\d+)\s+lev\s*=\s*(\d+)")


def _run(cmd: list[str], timeout: float) -> str:
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    out = proc.stdout + proc.stderr
    if proc.returncode != 0:
        raise ToolError(f"{cmd[0]} failed ({proc.returncode}): {out[-2000:]}")
    return out


def abc_stats(blif: str, script: str = ABC_SCRIPT, timeout: float = 120) -> tuple[AbcStats, AbcStats]:
    """Run ABC on *blif* text: return the stats after ``strash`` and after *script*."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "in.blif"
        path.write_text(blif)
        out = _run([ABC, "-c", f"read_blif {path}; strash; print_stats; {script}; print_stats"], timeout)
    found = [AbcStats(*map(int, m.groups())) for m in _STATS.finditer(_strip_ansi(out))]
    if len(found) < 2:
        raise ToolError(f"could not read ABC's statistics: {out[-2000:]}")
    return found[0], found[-1]


def abc_cec(blif_a: str, blif_b: str, timeout: float = 120) -> bool:
    """Return True when ABC proves two BLIF networks equivalent (it exits 0 either way).

    ``cec`` pairs the networks' latches by name; when their latches differ (Yosys drops a
    register it finds constant in one of them and not in the other), the sequential check
    ``dsec`` decides instead.
    """
    with tempfile.TemporaryDirectory() as tmp:
        a, b = Path(tmp) / "a.blif", Path(tmp) / "b.blif"
        a.write_text(blif_a)
        b.write_text(blif_b)
        out = _strip_ansi(_run([ABC, "-c", f"cec {a} {b}"], timeout))
        if "Miter computation has failed" in out:
            out = _strip_ansi(_run([ABC, "-c", f"dsec {a} {b}"], timeout))
    if "Networks are equivalent" in out:
        return True
    if "NOT EQUIVALENT" in out.upper() or "are not equivalent" in out:
        return False
    raise ToolError(f"could not read ABC's cec verdict: {out[-2000:]}")


def yosys_blif(verilog: str, top: str = "circuit", timeout: float = 120, keep_state: bool = False) -> str:
    """Synthesize Verilog text with Yosys to a bit-level BLIF of gates and flip-flops.

    *keep_state* keeps the state register ``q`` of circuitc's Verilog whole (Yosys would drop a
    flop it finds unused or constant in one circuit and not in an equivalent one), so that two
    versions of a circuit have matching latches for ABC's ``cec``.
    """
    keep = f"hierarchy -top {top}; proc; setattr -set keep 1 w:q; " if keep_state else ""
    with tempfile.TemporaryDirectory() as tmp:
        src, out = Path(tmp) / "in.v", Path(tmp) / "out.blif"
        src.write_text(verilog)
        _run([YOSYS, "-q", "-p", f"read_verilog {src}; {keep}synth -flatten -top {top}; "
              f"dffunmap; async2sync; dffunmap; opt_clean; write_blif -gates {out}"], timeout)
        return out.read_text()


def _strip_ansi(text: str) -> str:
    return re.sub(r"\x1b\[[0-9;]*m", "", text)
