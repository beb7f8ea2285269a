"""Benchmarks: each one measures circuitc against a baseline run side by side, in one process.

A benchmark module (``circuitc.bench.<name>``) exposes ``run(quick: bool) -> list[BenchRow]`` and, when a
row needs a tool that may be missing, ``missing_rows() -> dict[str, str]`` (case -> why).
Speed is reported as ratios against the baseline measured in the same run, never as an absolute
time checked in a test. ``quick`` shrinks the problem so a smoke test finishes in seconds.
"""

from __future__ import annotations

import importlib
import importlib.util
import time
from dataclasses import asdict, dataclass
from typing import Callable

#: benchmark name -> module implementing it (imported only when run)
BENCHMARKS: dict[str, str] = {
    "sim": "circuitc.bench.sim",
    "compile": "circuitc.bench.compile",
    "firmware": "circuitc.bench.firmware",
    "evolve": "circuitc.bench.evolve",
    "enki": "circuitc.bench.enki",
}


#: benchmark name -> (module its baseline needs, the extra that installs it)
REQUIRES: dict[str, tuple[str, str]] = {
    "evolve": ("deap", "bench"),
}


def missing_requirement(name: str) -> str | None:
    """Return why benchmark *name* cannot run here (a one-line how-to-install), or None when it can."""
    need = REQUIRES.get(name)
    if need is None or importlib.util.find_spec(need[0]) is not None:
        return None
    module, extra = need
    return (f"its baseline needs {module}, which is not installed: pip install 'circuitc[{extra}]' "
            f"(in a checkout: .venv/bin/pip install '.[{extra}]')")


@dataclass(frozen=True)
class BenchRow:
    """One measured case: circuitc's figure, the baseline's figure, and their ratio.

    ``value`` and ``baseline`` share ``unit``. ``higher_is_better`` says which way the ratio
    reads; ``ratio`` is always "how many times better than the baseline" (> 1 means faster or
    larger-is-better wins). ``baseline`` may be None for a figure with no baseline (a size).
    """

    benchmark: str
    case: str
    value: float
    unit: str
    baseline: float | None = None
    baseline_name: str = ""
    higher_is_better: bool = True
    note: str = ""

    @property
    def ratio(self) -> float | None:
        """Return value/baseline (or baseline/value when lower is better); None without baseline."""
        if self.baseline is None or self.baseline == 0 or self.value == 0:
            return None
        return self.value / self.baseline if self.higher_is_better else self.baseline / self.value

    def as_dict(self) -> dict:
        """Return the row as a JSON-ready dict, ratio included."""
        out = asdict(self)
        out["ratio"] = self.ratio
        return out


def available() -> list[str]:
    """Return the names of the benchmarks whose module is present."""
    names = []
    for name, module in BENCHMARKS.items():
        if importlib.util.find_spec(module) is not None:
            names.append(name)
    return names


def missing_rows(name: str) -> dict[str, str]:
    """Return the rows benchmark *name* leaves out here (case -> why, one line naming what to
    install): what its module's optional ``missing_rows()`` says; empty when it has none."""
    module = importlib.import_module(BENCHMARKS[name])
    return module.missing_rows() if hasattr(module, "missing_rows") else {}


def run_benchmark(name: str, quick: bool = False) -> list[BenchRow]:
    """Run the benchmark *name* and return its rows."""
    module = importlib.import_module(BENCHMARKS[name])
    return module.run(quick=quick)


def best_time(fn: Callable[[], object], repeat: int = 3, min_time: float = 0.2) -> float:
    """Return the best per-call wall time of *fn* in seconds over *repeat* rounds.

    Each round calls *fn* enough times to last at least *min_time* seconds, so short calls are
    timed over many repetitions.
    """
    calls = 1
    while True:
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        elapsed = time.perf_counter() - start
        if elapsed >= min_time or calls >= 1 << 20:
            break
        calls *= 2
    best = elapsed / calls
    for _ in range(repeat - 1):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - start) / calls)
    return best
